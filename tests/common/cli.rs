//! Helpers of the tests that run the `swesph` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the binary with `args` from the repository root.
pub fn swesph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swesph"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("swesph runs")
}

/// An empty folder of its own under the target's temporary folder.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// What a command printed, standard output then error.
pub fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// What a command that must succeed printed.
pub fn ok(out: Output) -> String {
    assert!(out.status.success(), "failed: {}", text(&out));
    text(&out)
}

/// Writes a scene variant and returns its path.
pub fn variant(dir: &Path, name: &str, body: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path.to_str().unwrap().to_string()
}

/// Runs Ritter's dam break at dx = 0.02 m (250 columns) into `out`, to its end time or
/// to `until` (s), which must succeed.
pub fn run_coarse_ritter(out: &Path, until: Option<&str>) -> String {
    let mut args = vec!["run", "scenes/dam_break_dry_1d.ron", "--dx", "0.02"];
    if let Some(t) = until {
        args.extend(["--until", t]);
    }
    args.extend(["--out", out.to_str().unwrap()]);
    ok(swesph(&args))
}

/// Starts the binary with `args` from the repository root, its output piped (to read
/// what it said) or dropped.
pub fn start(args: &[&str], out: &Path, piped: bool) -> std::process::Child {
    let io = || {
        if piped {
            std::process::Stdio::piped()
        } else {
            std::process::Stdio::null()
        }
    };
    Command::new(env!("CARGO_BIN_EXE_swesph"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .arg("--out")
        .arg(out)
        .stdout(io())
        .stderr(io())
        .spawn()
        .expect("swesph starts")
}

/// `swesph resume LOG --until T --out OUT`, which must succeed; what it printed.
pub fn resume(log: &Path, until: &str, out: &Path) -> String {
    ok(swesph(&[
        "resume",
        log.to_str().unwrap(),
        "--until",
        until,
        "--out",
        out.to_str().unwrap(),
    ]))
}
