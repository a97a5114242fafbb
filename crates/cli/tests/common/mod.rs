//! Running the `slosh` binary from the integration tests, as a user would.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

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

/// A fresh folder for one test (its own even where two tests, running at once in this one
/// process, give the same name).
pub fn scratch(name: &str) -> PathBuf {
    static TAKEN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let serial = TAKEN.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("slosh-{name}-{}-{serial}", std::process::id()));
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

/// Starts a sweep far too long to finish with `--out target`, waits until its output is
/// staged (a temporary file beside the target), sends it `signal` (`INT`, `TERM`) and returns
/// its exit code, having checked that it said it was interrupted.
pub fn interrupt_a_sweep(target: &Path, signal: &str) -> Option<i32> {
    let dir = target.parent().expect("a folder");
    let child = Command::new(env!("CARGO_BIN_EXE_slosh"))
        .args([
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.95:3000",
            "--grid",
            "beta=0:4:3000",
            "--out",
            &arg(target),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while temporaries(dir).is_empty() && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(
        !temporaries(dir).is_empty(),
        "the output is staged beside its target"
    );
    Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(
        stderr(&o).contains("interrupted: outputs not finished were not written"),
        "{}",
        stderr(&o)
    );
    o.status.code()
}

/// The paper's branch in ε (0.05 to 0.6) as JSON, written to `path` and read back.
pub fn branch_to(path: &Path) -> serde_json::Value {
    let o = slosh(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.6",
        "--format",
        "json",
        "--out",
        &arg(path),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The branch-point boundary in (ε, β) from the special point in `path`.
pub fn boundary_from_special(path: &Path) -> Output {
    slosh(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,beta",
        "--range",
        "beta=0.05:4",
        "--from-special",
        &arg(path),
    ])
}

/// The font the project ships, read from its file (not through slosh).
pub fn shipped_font() -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/DejaVuSans.ttf"))
        .expect("crates/cli/assets/DejaVuSans.ttf")
}

/// An SVG file drawn by resvg here in the test, with the shipped font as the only font.
pub fn rasterize_svg(path: &Path) -> resvg::tiny_skia::Pixmap {
    use resvg::{tiny_skia, usvg};
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut options = usvg::Options::default();
    options.fontdb_mut().load_font_data(shipped_font());
    let tree = usvg::Tree::from_str(&text, &options)
        .unwrap_or_else(|e| panic!("{} is not SVG: {e}", path.display()));
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).expect("a size");
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
}

/// A PNG file decoded.
pub fn read_png(path: &Path) -> resvg::tiny_skia::Pixmap {
    resvg::tiny_skia::Pixmap::load_png(path)
        .unwrap_or_else(|e| panic!("{} is not a PNG: {e}", path.display()))
}
