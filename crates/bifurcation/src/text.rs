//! How numbers are written, in messages and in every output: the shortest form that reads
//! back to the same double (so CSV and tables lose nothing), in scientific notation when very
//! small or large (so that 1e-300 is not three hundred digits).

/// `x` as text.
pub fn number(x: f64) -> String {
    let mut text = String::new();
    push_number(&mut text, x);
    text
}

/// `x` as text, appended to `text` (no `String` of its own: a row of a large table is
/// written this way).
pub fn push_number(text: &mut String, x: f64) {
    use std::fmt::Write;
    // Writing to a `String` cannot fail.
    let _ = if x == 0.0 || (x.abs() >= 1e-4 && x.abs() < 1e6) || !x.is_finite() {
        write!(text, "{x}")
    } else {
        write!(text, "{x:e}")
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_and_stay_short() {
        for x in [
            0.0,
            1.5,
            -2.5e-300,
            1e300,
            123456.0,
            1e6,
            9.999e-5,
            f64::MAX,
        ] {
            let text = number(x);
            assert_eq!(text.parse::<f64>().unwrap(), x, "{text}");
            assert!(text.len() < 30, "{text}");
        }
        assert_eq!(number(2.3000000000000003e-300), "2.3000000000000003e-300");
        assert_eq!(number(0.25), "0.25");
        let mut row = String::from("a,");
        push_number(&mut row, 1e-300);
        assert_eq!(row, "a,1e-300");
    }
}
