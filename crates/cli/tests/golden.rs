//! The data files of every `examples/` job against the copies kept in `tests/golden/`: a change
//! of the numbers a user gets is seen, not only a change of their shape.
//!
//! Each file is compared token by token: the words and separators must be the same, and each
//! number must equal its kept value to [`RELATIVE`] (the arithmetic of another instruction
//! set, FMA or not, or another libm moves the last digits; an algorithm that changes moves
//! more). Files that are not byte-identical are named on stderr with their largest difference.
//! `SLOSH_BLESS=1` writes the copies anew (docs/development.md says when).

use std::path::{Path, PathBuf};

/// The largest relative difference of a number from its kept value (with an absolute floor of
/// this times the largest magnitude in the file, for values that are rounding noise).
pub const RELATIVE: f64 = 1e-7;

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

/// How `actual` differs from `kept`: the largest relative difference of its numbers (0 when
/// byte-identical), or the first difference beyond [`RELATIVE`] or of a word.
pub fn compare(kept: &str, actual: &str) -> Result<f64, String> {
    if kept == actual {
        return Ok(0.0);
    }
    let (a, b) = (tokens(kept), tokens(actual));
    let scale = a
        .iter()
        .filter_map(|t| number(t))
        .fold(0.0f64, |m, x| m.max(x.abs()));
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
        match (number(x), number(y)) {
            (Some(p), Some(q)) => {
                let difference = (p - q).abs();
                let allowed = RELATIVE * p.abs().max(q.abs()).max(1e-5 * scale);
                if difference > allowed {
                    return Err(format!(
                        "line {line}: {y} where {x} was kept (relative difference {:.1e}, \
                         token {i})",
                        difference / p.abs().max(q.abs())
                    ));
                }
                largest = largest.max(difference / p.abs().max(q.abs()));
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
    Ok(largest)
}

/// Checks the file `name` written by the job `example` against its kept copy, or keeps it
/// when blessing.
pub fn check(example: &str, name: &str, written: &Path) {
    let kept = golden_dir().join(example).join(name);
    let actual =
        std::fs::read_to_string(written).unwrap_or_else(|e| panic!("{}: {e}", written.display()));
    if std::env::var_os("SLOSH_BLESS").is_some() {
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
        Ok(0.0) => {}
        Ok(largest) => eprintln!(
            "examples/{example}.toml, {name}: not byte-identical to its kept copy; numbers \
             within {largest:.1e} relative"
        ),
        Err(why) => panic!(
            "examples/{example}.toml, {name} differs from tests/golden/{example}/{name}: {why}"
        ),
    }
}

#[test]
fn the_comparison_sees_words_digits_and_lengths() {
    let kept = "# a\nx,y\n1.5,2e-3\n# end: 2 rows, checksum a68f65b5935ed59a\n";
    assert_eq!(compare(kept, kept), Ok(0.0));
    let close = kept.replace("1.5", "1.50000001");
    assert!(matches!(compare(kept, &close), Ok(d) if d > 0.0 && d < RELATIVE));
    let checksum = close.replace("a68f65b5935ed59a", "0123456789abcdef");
    assert!(compare(kept, &checksum).is_ok());
    let far = kept.replace("2e-3", "2.001e-3");
    assert!(compare(kept, &far).unwrap_err().starts_with("line 3:"));
    assert!(compare(kept, &kept.replace("x,y", "x,z")).is_err());
    assert!(compare(kept, &format!("{kept}3,4\n")).is_err());
    assert!(compare(kept, &kept.replace("checksum", "sum")).is_err());
}
