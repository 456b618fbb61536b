//! RON text as a tree of values that remembers where each came from, for composing
//! scenes before they are read as one (`compose`). The `ron` crate's own `Value` drops
//! struct and enum names (`Box(min: .., max: ..)` would lose `Box`), so scenes are
//! parsed here into named tuples and structs, merged, and printed back to RON text,
//! which `ron` then reads as a `Scene`. Comments are dropped.

use std::fmt::Write as _;

/// Where a value was written: file, line and column (from 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Origin {
    pub file: String,
    pub line: usize,
    pub col: usize,
}

/// A RON value and where it was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub value: Value,
    pub origin: Origin,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number, `true`/`false`, a unit variant or `None`, a char: as written.
    Atom(String),
    /// A string literal as written (quotes and escapes included).
    Str(String),
    /// `[a, b]`.
    Seq(Vec<Node>),
    /// `Name(a, b)` or `(a, b)`.
    Tuple(Option<String>, Vec<Node>),
    /// `Name(key: value, ..)` or `(key: value, ..)`.
    Struct(Option<String>, Vec<(String, Node)>),
    /// `{key: value, ..}`.
    Map(Vec<(Node, Node)>),
}

impl Node {
    /// The text of a string literal, unescaped; none for any other value.
    pub fn as_str(&self) -> Option<String> {
        let Value::Str(literal) = &self.value else {
            return None;
        };
        let body = literal.trim_start_matches('r').trim_matches('#');
        let body = &body[1..body.len() - 1];
        if literal.starts_with('r') {
            return Some(body.to_string());
        }
        let mut out = String::new();
        let mut chars = body.chars();
        while let Some(c) = chars.next() {
            match (c, c == '\\') {
                (_, true) => match chars.next() {
                    Some('n') => out.push('\n'),
                    Some('t') => out.push('\t'),
                    Some(other) => out.push(other),
                    None => {}
                },
                (c, false) => out.push(c),
            }
        }
        Some(out)
    }
}

/// A syntax error: where and what.
#[derive(Debug, PartialEq)]
pub struct SyntaxError {
    pub origin: Origin,
    pub message: String,
}

/// Parses one RON value (the whole text) from `file`.
pub fn parse(text: &str, file: &str) -> Result<Node, SyntaxError> {
    let mut p = Parser {
        text: text.as_bytes(),
        at: 0,
        file,
    };
    let node = p.value()?;
    p.skip_blank()?;
    if p.at < p.text.len() {
        return Err(p.error("unexpected text after the value"));
    }
    Ok(node)
}

struct Parser<'a> {
    text: &'a [u8],
    at: usize,
    file: &'a str,
}

impl Parser<'_> {
    fn origin(&self) -> Origin {
        let before = &self.text[..self.at];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        let col = String::from_utf8_lossy(&before[start..]).chars().count() + 1;
        Origin {
            file: self.file.to_string(),
            line,
            col,
        }
    }

    fn error(&self, message: &str) -> SyntaxError {
        SyntaxError {
            origin: self.origin(),
            message: message.to_string(),
        }
    }

    fn peek(&self) -> Option<u8> {
        self.text.get(self.at).copied()
    }

    /// Skips white space and comments.
    fn skip_blank(&mut self) -> Result<(), SyntaxError> {
        loop {
            match (self.peek(), self.text.get(self.at + 1)) {
                (Some(c), _) if c.is_ascii_whitespace() => self.at += 1,
                (Some(b'/'), Some(b'/')) => {
                    while self.peek().is_some_and(|c| c != b'\n') {
                        self.at += 1;
                    }
                }
                (Some(b'/'), Some(b'*')) => {
                    let rest = &self.text[self.at + 2..];
                    let end = (rest.windows(2).position(|w| w == b"*/"))
                        .ok_or_else(|| self.error("unclosed comment"))?;
                    self.at += end + 4;
                }
                _ => return Ok(()),
            }
        }
    }

    fn expect(&mut self, c: u8) -> Result<(), SyntaxError> {
        self.skip_blank()?;
        if self.peek() != Some(c) {
            return Err(self.error(&format!("expected '{}'", c as char)));
        }
        self.at += 1;
        Ok(())
    }

    /// A run of characters that is not punctuation, space or a quote: a number, an
    /// identifier, a char literal.
    fn word(&mut self) -> String {
        let start = self.at;
        while self
            .peek()
            .is_some_and(|c| !c.is_ascii_whitespace() && !b"()[]{},:\"/".contains(&c))
        {
            self.at += 1;
        }
        String::from_utf8_lossy(&self.text[start..self.at]).into_owned()
    }

    fn string(&mut self) -> Result<String, SyntaxError> {
        let start = self.at;
        let hashes = if self.peek() == Some(b'r') {
            self.at += 1;
            let h = self.text[self.at..]
                .iter()
                .take_while(|&&c| c == b'#')
                .count();
            self.at += h;
            Some(h)
        } else {
            None
        };
        self.at += 1; // the opening quote
        loop {
            match self.peek() {
                None => return Err(self.error("unclosed string")),
                Some(b'\\') if hashes.is_none() => self.at += 2,
                Some(b'"') => {
                    let h = hashes.unwrap_or(0);
                    let closing = &self.text[self.at + 1..];
                    if closing.len() >= h && closing[..h].iter().all(|&c| c == b'#') {
                        self.at += 1 + h;
                        break;
                    }
                    self.at += 1;
                }
                Some(_) => self.at += 1,
            }
        }
        Ok(String::from_utf8_lossy(&self.text[start..self.at]).into_owned())
    }

    fn value(&mut self) -> Result<Node, SyntaxError> {
        self.skip_blank()?;
        let origin = self.origin();
        let raw_string =
            self.peek() == Some(b'r') && matches!(self.text.get(self.at + 1), Some(b'"' | b'#'));
        let value = match self.peek() {
            None => return Err(self.error("expected a value")),
            Some(b'"') => Value::Str(self.string()?),
            _ if raw_string => Value::Str(self.string()?),
            Some(b'[') => {
                self.at += 1;
                Value::Seq(self.items(b']', |p| p.value())?)
            }
            Some(b'{') => {
                self.at += 1;
                Value::Map(self.items(b'}', |p| {
                    let key = p.value()?;
                    p.expect(b':')?;
                    Ok((key, p.value()?))
                })?)
            }
            Some(b'(') => self.parenthesised(None)?,
            Some(c) if b")]},:".contains(&c) => return Err(self.error("expected a value")),
            Some(_) => {
                let word = self.word();
                self.skip_blank()?;
                if self.peek() == Some(b'(') {
                    self.parenthesised(Some(word))?
                } else {
                    Value::Atom(word)
                }
            }
        };
        Ok(Node { value, origin })
    }

    /// `(..)` after an optional name: a struct if it starts with `key:`, else a tuple.
    fn parenthesised(&mut self, name: Option<String>) -> Result<Value, SyntaxError> {
        self.at += 1;
        self.skip_blank()?;
        let start = self.at;
        let key = self.word();
        self.skip_blank()?;
        let is_struct = !key.is_empty()
            && self.peek() == Some(b':')
            && self.text.get(self.at + 1) != Some(&b':');
        self.at = start;
        if is_struct {
            let fields = self.items(b')', |p| {
                p.skip_blank()?;
                let key = p.word();
                p.expect(b':')?;
                Ok((key, p.value()?))
            })?;
            Ok(Value::Struct(name, fields))
        } else {
            Ok(Value::Tuple(name, self.items(b')', |p| p.value())?))
        }
    }

    /// Comma-separated items up to `close` (a trailing comma allowed).
    fn items<T>(
        &mut self,
        close: u8,
        mut item: impl FnMut(&mut Self) -> Result<T, SyntaxError>,
    ) -> Result<Vec<T>, SyntaxError> {
        let mut items = Vec::new();
        loop {
            self.skip_blank()?;
            if self.peek() == Some(close) {
                self.at += 1;
                return Ok(items);
            }
            items.push(item(self)?);
            self.skip_blank()?;
            match self.peek() {
                Some(b',') => self.at += 1,
                Some(c) if c == close => {}
                _ => return Err(self.error(&format!("expected ',' or '{}'", close as char))),
            }
        }
    }
}

/// RON text of a tree, and for each line of it the origin of the value printed there.
pub fn print(node: &Node) -> (String, Vec<Origin>) {
    let mut out = Printer::default();
    out.value(node, 0);
    out.text.push('\n');
    out.origins.push(node.origin.clone());
    (out.text, out.origins)
}

#[derive(Default)]
struct Printer {
    text: String,
    /// origins[k]: what line k + 1 holds.
    origins: Vec<Origin>,
}

impl Printer {
    fn newline(&mut self, indent: usize, origin: &Origin) {
        self.text.push('\n');
        self.origins.push(origin.clone());
        self.text.push_str(&"    ".repeat(indent));
    }

    fn value(&mut self, node: &Node, indent: usize) {
        if self.origins.is_empty() {
            self.origins.push(node.origin.clone());
        }
        match &node.value {
            Value::Atom(text) | Value::Str(text) => self.text.push_str(text),
            Value::Seq(items) => {
                self.text.push('[');
                for item in items {
                    self.newline(indent + 1, &item.origin);
                    self.value(item, indent + 1);
                    self.text.push(',');
                }
                self.newline(indent, &node.origin);
                self.text.push(']');
            }
            Value::Tuple(name, items) => {
                self.text.push_str(name.as_deref().unwrap_or(""));
                self.text.push('(');
                for (k, item) in items.iter().enumerate() {
                    if k > 0 {
                        self.text.push_str(", ");
                    }
                    self.value(item, indent);
                }
                self.text.push(')');
            }
            Value::Struct(name, fields) => {
                self.text.push_str(name.as_deref().unwrap_or(""));
                self.text.push('(');
                for (key, field) in fields {
                    self.newline(indent + 1, &field.origin);
                    write!(self.text, "{key}: ").expect("writing to a String");
                    self.value(field, indent + 1);
                    self.text.push(',');
                }
                self.newline(indent, &node.origin);
                self.text.push(')');
            }
            Value::Map(entries) => {
                self.text.push('{');
                for (key, value) in entries {
                    self.newline(indent + 1, &value.origin);
                    self.value(key, indent + 1);
                    self.text.push_str(": ");
                    self.value(value, indent + 1);
                    self.text.push(',');
                }
                self.newline(indent, &node.origin);
                self.text.push('}');
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_prints_back_to_the_same_tree() {
        let text = r##"Scene( // a comment
            name: "a \"b\"", /* another */ shape: Box(min: (0.0, -1e-3), max: (1.0, 2)),
            list: [1, 2,], unit: Flat, none: None, some: Some(3), map: {"k": 1.5},
            raw: r#"x"y"#, empty: [], nested: (inner: Uniform(0.02)),
        )"##;
        let tree = parse(text, "t.ron").unwrap();
        let (printed, origins) = print(&tree);
        assert_eq!(origins.len(), printed.lines().count() + 1);
        let again = parse(&printed, "t.ron").unwrap();
        assert_eq!(without_origins(&again), without_origins(&tree));
        let Value::Struct(Some(name), fields) = &tree.value else {
            panic!("{tree:?}")
        };
        assert_eq!(name, "Scene");
        assert_eq!(fields[0].1.as_str().unwrap(), "a \"b\"");
        assert_eq!(fields[1].1.origin.line, 2);
        assert!(matches!(&fields[1].1.value, Value::Struct(Some(n), _) if n == "Box"));
    }

    /// The tree with every origin blanked: the values alone.
    fn without_origins(n: &Node) -> Node {
        let blank = |n: &Node| without_origins(n);
        let value = match &n.value {
            Value::Atom(_) | Value::Str(_) => n.value.clone(),
            Value::Seq(items) => Value::Seq(items.iter().map(blank).collect()),
            Value::Tuple(name, items) => {
                Value::Tuple(name.clone(), items.iter().map(blank).collect())
            }
            Value::Struct(name, fields) => Value::Struct(
                name.clone(),
                fields.iter().map(|(k, v)| (k.clone(), blank(v))).collect(),
            ),
            Value::Map(entries) => {
                Value::Map(entries.iter().map(|(k, v)| (blank(k), blank(v))).collect())
            }
        };
        Node {
            value,
            origin: Origin {
                file: String::new(),
                line: 0,
                col: 0,
            },
        }
    }

    #[test]
    fn syntax_errors_say_where() {
        let e = parse("Scene(\n  a: (1, 2,\n", "t.ron").unwrap_err();
        assert_eq!((e.origin.line, e.message.as_str()), (3, "expected a value"));
        let e = parse("(a: 1) x", "t.ron").unwrap_err();
        assert_eq!(e.message, "unexpected text after the value");
        let e = parse("(a: \"open)", "t.ron").unwrap_err();
        assert_eq!(e.message, "unclosed string");
    }
}
