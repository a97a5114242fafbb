//! The data files of every `examples/` job against the copies kept in `tests/golden/`: a change
//! of the numbers a user gets is seen, not only a change of their shape.
//!
//! Each file is compared token by token: the words and separators must be the same, and each
//! number must equal its kept value to [`RELATIVE`] (the arithmetic of another instruction
//! set, FMA or not, or another libm moves the last digits; an algorithm that changes moves
//! more). A whole number (a count, an index) must be the same; a difference below [`ABSOLUTE`]
//! is rounding noise. Files that are not byte-identical are named on stderr with their largest
//! difference. `SLOSH_BLESS=1` writes the copies anew (docs/development.md says when).

use std::path::{Path, PathBuf};

/// The largest relative difference of a number from its kept value.
pub const RELATIVE: f64 = 1e-7;

/// Below this, a difference is rounding noise whatever the values (an eigenvalue's real part
/// of 1e-17 that is 3e-17 elsewhere); the outputs' smallest data are some 1e-9.
pub const ABSOLUTE: f64 = 1e-14;

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Words, numbers and the single characters between them, in order.
fn tokens(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, c) in text.char_indices() {
        if matches!(
            c,
            ',' | '\n' | ' ' | ':' | '[' | ']' | '{' | '}' | '"' | '=' | '(' | ')' | ';'
        ) {
            if start < i {
                out.push(&text[start..i]);
            }
            out.push(&text[i..i + 1]);
            start = i + 1;
        }
    }
    if start < text.len() {
        out.push(&text[start..]);
    }
    out
}

fn hex(token: &str) -> bool {
    token.len() == 16 && token.chars().all(|c| c.is_ascii_hexdigit())
}

fn number(token: &str) -> Option<f64> {
    token.parse::<f64>().ok().filter(|x| x.is_finite())
}

/// A count or an index: digits only, compared exactly (a float that is a whole number prints
/// so too; it is compared as a number where the other side is not whole).
fn integer(token: &str) -> bool {
    let digits = token.strip_prefix('-').unwrap_or(token);
    !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit())
}

/// How `actual` differs from `kept`: None when byte-identical, else the largest relative
/// difference of its numbers; an error at the first difference of a word, of a whole number,
/// or of a number beyond [`RELATIVE`] and [`ABSOLUTE`].
pub fn compare(kept: &str, actual: &str) -> Result<Option<f64>, String> {
    if kept == actual {
        return Ok(None);
    }
    let (a, b) = (tokens(kept), tokens(actual));
    let mut line = 1;
    let mut largest = 0.0f64;
    // A checksum of the rows (a sweep's last line) changes with any digit of them.
    let mut checksum = false;
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        if *x == "\n" {
            line += 1;
            checksum = false;
        }
        checksum |= *x == "checksum";
        if x == y || (checksum && hex(x) && hex(y)) {
            continue;
        }
        let zeros = |t: &str| t.trim_start_matches('-') == "0";
        if integer(x) && integer(y) && !(zeros(x) && zeros(y)) {
            return Err(format!("line {line}: {y} where {x} was kept (token {i})"));
        }
        match (number(x), number(y)) {
            (Some(p), Some(q)) => {
                let (difference, size) = ((p - q).abs(), p.abs().max(q.abs()));
                if difference > (RELATIVE * size).max(ABSOLUTE) {
                    return Err(format!(
                        "line {line}: {y} where {x} was kept (relative difference {:.1e}, \
                         token {i})",
                        difference / size
                    ));
                }
                if size > 0.0 {
                    largest = largest.max(difference / size);
                }
            }
            _ => return Err(format!("line {line}: {y:?} where {x:?} was kept")),
        }
    }
    if a.len() != b.len() {
        return Err(format!(
            "{} tokens where {} were kept (the first {} agree)",
            b.len(),
            a.len(),
            a.len().min(b.len())
        ));
    }
    Ok(Some(largest))
}

/// Whether this run keeps new copies instead of comparing: `SLOSH_BLESS=1` exactly.
fn blessing() -> bool {
    std::env::var("SLOSH_BLESS").is_ok_and(|v| v == "1")
}

/// Checks the file `name` written by the job `example` against its kept copy, or keeps it
/// when blessing.
pub fn check(example: &str, name: &str, written: &Path) {
    let kept = golden_dir().join(example).join(name);
    let actual =
        std::fs::read_to_string(written).unwrap_or_else(|e| panic!("{}: {e}", written.display()));
    if blessing() {
        std::fs::create_dir_all(kept.parent().unwrap()).unwrap();
        std::fs::write(&kept, &actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&kept).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (a new output is kept with SLOSH_BLESS=1)",
            kept.display()
        )
    });
    match compare(&expected, &actual) {
        Ok(None) => {}
        Ok(Some(largest)) => eprintln!(
            "examples/{example}.toml, {name}: not byte-identical to its kept copy; numbers \
             within {largest:.1e} relative"
        ),
        Err(why) => panic!(
            "examples/{example}.toml, {name} differs from tests/golden/{example}/{name}: {why}"
        ),
    }
}

/// The kept files of `example` that no study of it wrote (`written`): a study renamed or
/// removed leaves a copy that nothing checks any more.
pub fn unchecked(example: &str, written: &[String]) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(golden_dir().join(example)) else {
        return Vec::new();
    };
    let mut left: Vec<String> = entries
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|name| !written.contains(name))
        .collect();
    left.sort();
    left
}

/// The examples' folders kept, for a check that each still has its job.
pub fn kept_examples() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(golden_dir())
        .expect("tests/golden")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .collect();
    names.sort();
    names
}

#[test]
fn the_comparison_sees_words_digits_and_lengths() {
    let kept = "# a\nx,y,n\n1.5,2e-3,14399\n# end: 2 rows, checksum a68f65b5935ed59a\n";
    assert_eq!(compare(kept, kept), Ok(None));
    let close = kept.replace("1.5", "1.50000001");
    assert!(matches!(compare(kept, &close), Ok(Some(d)) if d > 0.0 && d < RELATIVE));
    let checksum = close.replace("a68f65b5935ed59a", "0123456789abcdef");
    assert!(compare(kept, &checksum).is_ok());
    let far = kept.replace("2e-3", "2.001e-3");
    assert!(compare(kept, &far).unwrap_err().starts_with("line 3:"));
    assert!(compare(kept, &kept.replace("x,y", "x,z")).is_err());
    assert!(compare(kept, &format!("{kept}3,4\n")).is_err());
    assert!(compare(kept, &kept.replace("checksum", "sum")).is_err());
    // A count is exact, however large; a small datum is not swamped by the file's largest.
    assert!(compare(kept, &kept.replace("14399", "14400")).is_err());
    let small = "\"evaluations\": 13298,\n\"x\": 1.3296345134236808e-9\n";
    assert!(compare(small, &small.replace("1.3296345134236808e-9", "-9.0e-9")).is_err());
    // Rounding noise near zero, and a zero's sign, pass but are not byte-identical.
    let noise = "1e-17,0\n";
    assert!(matches!(compare(noise, "3e-17,-0\n"), Ok(Some(_))));
    assert!(matches!(compare("1,2\n", "1.0,2\n"), Ok(Some(_))));
}
