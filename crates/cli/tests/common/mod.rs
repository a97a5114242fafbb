//! Running the `slosh` binary from the integration tests, as a user would.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn slosh(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_slosh"))
        .args(args)
        .output()
        .expect("the slosh binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `args`, which must succeed, and returns what it printed.
pub fn succeeds(args: &[&str]) -> String {
    let o = slosh(args);
    assert!(o.status.success(), "slosh {args:?} failed: {}", stderr(&o));
    stdout(&o)
}

/// Runs `args`, which must succeed, and parses what it printed as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&succeeds(args)).expect("valid JSON")
}

/// Runs `args` and checks the exit code, that stderr says `message`, and that nothing
/// panicked.
pub fn fails(args: &[&str], code: i32, message: &str) -> Output {
    let o = slosh(args);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
    assert!(
        stderr(&o).contains(message),
        "{args:?}: expected `{message}` in `{}`",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    o
}

/// A fresh folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slosh-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    dir
}

/// A path as a command-line argument.
pub fn arg(path: &Path) -> String {
    path.to_str().expect("a UTF-8 path").to_string()
}

/// Temporary files left in a folder (there must be none after a run ends).
pub fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}
