//! Scenes that compose, resolved on the scene's RON tree (`ron_tree`) before it is read
//! as a scene:
//! - `base: "channel.ron"` in a scene: the scene is that one with the fields this one
//!   gives. A field given as a struct changes only the fields it names
//!   (`numerics: (cfl: 0.15)`) where the base's is a struct of the same name; any other
//!   value replaces the base's (a list whole).
//! - `Include("walls.ron")` in place of any value: the value that file holds.
//! - `--set path=value` from the command line, after both: `numerics.cfl=0.15`,
//!   `bed.manning=Uniform(0.02)`, `fluid[0].depth=0.2`.
//!
//! `base` and `Include` paths are relative to the file that names them. Every node keeps
//! the file it came from, so that an error names the file where the field sits.

use std::path::{Path, PathBuf};

use super::load::SceneError;
use super::ron_tree::{self, Node, Origin, Value};

/// A scene file's tree with its bases, includes and sets applied; `composed` is false
/// where the file used none of them, so that its own text can be read as it is.
pub struct Resolved {
    pub tree: Node,
    pub composed: bool,
}

/// Resolves the scene file at `path`, whose text is `text`, and applies `sets`.
pub fn resolve(path: &Path, text: &str, sets: &[String]) -> Result<Resolved, SceneError> {
    let mut stack = vec![path.to_path_buf()];
    let (mut tree, composed) = resolve_text(path, text, &mut stack)?;
    let folder = path.parent().unwrap_or(Path::new(""));
    for set in sets {
        apply_set(&mut tree, set, folder, &mut stack)?;
    }
    Ok(Resolved {
        tree,
        composed: composed || !sets.is_empty(),
    })
}

fn syntax(e: ron_tree::SyntaxError) -> SceneError {
    SceneError::Parse {
        file: e.origin.file,
        line: e.origin.line,
        col: e.origin.col,
        message: e.message,
    }
}

fn invalid(origin: &Origin, field: &str, message: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        file: origin.file.clone(),
        field: field.to_string(),
        message: message.into(),
    }
}

/// The tree of `text` (the file at `path`), its includes expanded and its base merged
/// under it; true where it had either. `stack` holds the files being read, against
/// cycles.
fn resolve_text(
    path: &Path,
    text: &str,
    stack: &mut Vec<PathBuf>,
) -> Result<(Node, bool), SceneError> {
    let mut tree = ron_tree::parse(text, &path.display().to_string()).map_err(syntax)?;
    let folder = path.parent().unwrap_or(Path::new(""));
    let mut composed = expand_includes(&mut tree, folder, stack)?;
    let base = match &mut tree.value {
        Value::Struct(_, fields) => {
            (fields.iter().position(|(k, _)| k == "base")).map(|k| fields.remove(k).1)
        }
        _ => None,
    };
    if let Some(base) = base {
        let name = (base.as_str())
            .ok_or_else(|| invalid(&base.origin, "base", "must be a file name in quotes"))?;
        let (mut under, _) = read_file(&folder.join(name), &base, "base", stack)?;
        merge(&mut under, tree);
        tree = under;
        composed = true;
    }
    Ok((tree, composed))
}

/// Reads and resolves the file a `base` or `Include` at `at` names.
fn read_file(
    path: &Path,
    at: &Node,
    field: &str,
    stack: &mut Vec<PathBuf>,
) -> Result<(Node, bool), SceneError> {
    if stack.iter().any(|p| p == path) {
        return Err(invalid(
            &at.origin,
            field,
            format!("{}: includes itself", path.display()),
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| {
        invalid(
            &at.origin,
            field,
            format!("{}: cannot read: {e}", path.display()),
        )
    })?;
    stack.push(path.to_path_buf());
    let resolved = resolve_text(path, &text, stack);
    stack.pop();
    resolved
}

/// Replaces every `Include("file")` under `node` by the tree of that file; true where
/// there was one.
fn expand_includes(
    node: &mut Node,
    folder: &Path,
    stack: &mut Vec<PathBuf>,
) -> Result<bool, SceneError> {
    if let Value::Tuple(Some(name), items) = &node.value
        && name == "Include"
    {
        let [file] = items.as_slice() else {
            return Err(invalid(&node.origin, "Include", "takes one file name"));
        };
        let name = (file.as_str())
            .ok_or_else(|| invalid(&file.origin, "Include", "must be a file name in quotes"))?;
        let (included, _) = read_file(&folder.join(name), node, "Include", stack)?;
        *node = included;
        return Ok(true);
    }
    let mut any = false;
    let mut visit = |n: &mut Node| -> Result<(), SceneError> {
        any |= expand_includes(n, folder, stack)?;
        Ok(())
    };
    match &mut node.value {
        Value::Atom(_) | Value::Str(_) => {}
        Value::Seq(items) | Value::Tuple(_, items) => items.iter_mut().try_for_each(&mut visit)?,
        Value::Struct(_, fields) => fields.iter_mut().try_for_each(|(_, n)| visit(n))?,
        Value::Map(entries) => entries.iter_mut().try_for_each(|(_, n)| visit(n))?,
    }
    Ok(any)
}

/// `over` laid on `base`: structs of the same name merge field by field, anything else
/// replaces.
fn merge(base: &mut Node, over: Node) {
    match (&mut base.value, over.value) {
        (Value::Struct(name, fields), Value::Struct(over_name, over_fields))
            if *name == over_name || over_name.is_none() =>
        {
            for (key, value) in over_fields {
                match fields.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, slot)) => merge(slot, value),
                    None => fields.push((key, value)),
                }
            }
        }
        (_, value) => {
            *base = Node {
                value,
                origin: over.origin,
            }
        }
    }
}

/// One step of a field path: a struct field, or an entry of a list.
enum Step<'a> {
    Field(&'a str),
    Entry(usize),
}

/// `a.b[2].c` as steps; none for a malformed path.
fn steps(path: &str) -> Option<Vec<Step<'_>>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return None;
        }
        out.push(Step::Field(name));
        while let Some(inner) = rest.strip_prefix('[') {
            let close = inner.find(']')?;
            out.push(Step::Entry(inner[..close].parse().ok()?));
            rest = &inner[close + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
    }
    Some(out)
}

/// Applies one `path=value`: the value (RON, whose includes are read from `folder`)
/// replaces the field, or is laid on it as a base's fields are; missing struct fields
/// on the way are made.
fn apply_set(
    tree: &mut Node,
    set: &str,
    folder: &Path,
    stack: &mut Vec<PathBuf>,
) -> Result<(), SceneError> {
    let here = Origin {
        file: "--set".into(),
        line: 1,
        col: 1,
    };
    let Some((path, text)) = set.split_once('=') else {
        return Err(invalid(
            &here,
            set,
            "expected PATH=VALUE, as numerics.cfl=0.15",
        ));
    };
    let path = path.trim();
    let steps = steps(path).ok_or_else(|| invalid(&here, path, "not a field path (a.b[0].c)"))?;
    let mut value = ron_tree::parse(text, "--set").map_err(syntax)?;
    expand_includes(&mut value, folder, stack)?;
    let mut node = tree;
    for (k, step) in steps.iter().enumerate() {
        let so_far = || path_of(&steps[..=k]);
        node = match (step, &mut node.value) {
            (Step::Field(name), Value::Struct(_, fields)) => {
                if !fields.iter().any(|(key, _)| key == name) {
                    let made = Node {
                        value: Value::Struct(None, Vec::new()),
                        origin: here.clone(),
                    };
                    fields.push((name.to_string(), made));
                }
                &mut fields
                    .iter_mut()
                    .find(|(key, _)| key == name)
                    .expect("present")
                    .1
            }
            (Step::Entry(i), Value::Seq(items)) => {
                let n = items.len();
                items
                    .get_mut(*i)
                    .ok_or_else(|| invalid(&here, &so_far(), format!("the list has {n} entries")))?
            }
            (Step::Field(_), _) => {
                return Err(invalid(
                    &here,
                    &so_far(),
                    "is inside a value without fields",
                ));
            }
            (Step::Entry(_), _) => return Err(invalid(&here, &so_far(), "is not in a list")),
        };
    }
    merge(node, value);
    Ok(())
}

fn path_of(steps: &[Step]) -> String {
    let mut out = String::new();
    for step in steps {
        match step {
            Step::Field(name) if out.is_empty() => out.push_str(name),
            Step::Field(name) => out = format!("{out}.{name}"),
            Step::Entry(i) => out = format!("{out}[{i}]"),
        }
    }
    out
}

/// Where the value at `field` (a validation error's path, `fluid[0].depth`) was
/// written: its deepest node on the path.
pub fn locate<'a>(tree: &'a Node, field: &str) -> &'a Origin {
    let mut node = tree;
    for step in steps(field).unwrap_or_default() {
        let next = match (step, &node.value) {
            (Step::Field(name), Value::Struct(_, fields)) => {
                fields.iter().find(|(k, _)| k == name).map(|(_, n)| n)
            }
            (Step::Entry(i), Value::Seq(items)) => items.get(i),
            _ => None,
        };
        match next {
            Some(n) => node = n,
            None => break,
        }
    }
    &node.origin
}
