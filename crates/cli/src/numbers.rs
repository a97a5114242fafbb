//! Numbers for people: tables, plot labels and the report show six significant digits (or
//! `--digits N`), with rounding noise shown as 0; CSV and JSON keep every digit
//! (`bifurcation::text::number`), and so does `--digits full`.

use std::cell::Cell;

/// How many significant digits a number shown to a person keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Digits {
    /// Rounded to this many significant digits (1 to 17), noise shown as 0.
    Significant(u8),
    /// Every digit, as CSV and JSON write it: the shortest text that reads back to the same
    /// double.
    Full,
}

impl Default for Digits {
    fn default() -> Digits {
        Digits::Significant(6)
    }
}

impl std::str::FromStr for Digits {
    type Err = String;

    fn from_str(text: &str) -> Result<Digits, String> {
        if text == "full" {
            return Ok(Digits::Full);
        }
        match text.parse::<u8>() {
            Ok(n @ 1..=17) => Ok(Digits::Significant(n)),
            _ => Err(format!(
                "`{text}` is not a number of digits: give 1 to 17, or `full` for every digit"
            )),
        }
    }
}

/// A number this much smaller than the largest of its kind (in both its table row and its
/// column, or the modulus of its complex number) is rounding noise, shown as 0: the
/// computations carry about 16 digits and lose a few to cancellation, so below 1e-12 of the
/// scale no digit is left.
pub const NOISE: f64 = 1e-12;

thread_local! {
    static DIGITS: Cell<Digits> = Cell::new(Digits::default());
}

/// Runs `f` with numbers shown to `digits` on this thread (the command line's `--digits`).
pub fn with_digits<T>(digits: Digits, f: impl FnOnce() -> T) -> T {
    let before = DIGITS.with(|d| d.replace(digits));
    struct Restore(Digits);
    impl Drop for Restore {
        fn drop(&mut self) {
            DIGITS.with(|d| d.set(self.0));
        }
    }
    let _restore = Restore(before);
    f()
}

/// The digits numbers are shown to now.
pub fn digits() -> Digits {
    DIGITS.with(Cell::get)
}

/// `x` as a person reads it, rounded to the current digits.
pub fn shown(x: f64) -> String {
    shown_beside(x, 0.0)
}

/// An error bound as a person reads it: two significant digits (an error's third digit
/// means nothing), every digit with `--digits full`.
pub fn shown_error(e: f64) -> String {
    match digits() {
        Digits::Full => bifurcation::text::number(e),
        Digits::Significant(n) => rounded(e, n.min(2)),
    }
}

/// `x` as a person reads it, shown as 0 if it is noise next to `scale` (the largest
/// magnitude of its kind).
pub fn shown_beside(x: f64, scale: f64) -> String {
    match digits() {
        Digits::Full => bifurcation::text::number(x),
        Digits::Significant(n) if x.abs() < NOISE * scale => rounded(0.0, n),
        Digits::Significant(n) => rounded(x, n),
    }
}

/// A complex number as `re+imi` (a real one as `re`), each part shown as 0 where it is
/// noise next to the modulus.
pub fn shown_complex(z: &nalgebra::Complex<f64>) -> String {
    complex_beside(z.re, z.im, z.norm())
}

/// A complex number for people, each part shown as 0 where it is noise next to `scale`.
pub fn shown_complex_beside(z: &nalgebra::Complex<f64>, scale: f64) -> String {
    complex_beside(z.re, z.im, scale.max(z.norm()))
}

/// Complex numbers (eigenvalues, poles, zeros) for people, each part shown as 0 where it is
/// noise next to its own number's modulus (−1e-17 + 3.2i is 3.2i), never next to the others:
/// a real eigenvalue of −1e-9 beside one of −1e5 is a value, and its sign is the stability.
pub fn shown_complexes(z: &[nalgebra::Complex<f64>]) -> Vec<String> {
    z.iter().map(shown_complex).collect()
}

fn complex_beside(re: f64, im: f64, scale: f64) -> String {
    let part = |x: f64| shown_beside(x, scale);
    if part(im) == part(0.0) {
        return part(re);
    }
    let sign = if im < 0.0 { "-" } else { "+" };
    format!("{}{sign}{}i", part(re), part(im.abs()))
}

/// `x` rounded to `digits` significant digits, trailing zeros dropped, in scientific
/// notation outside [1e-4, 1e6) (as [`bifurcation::text::number`]) and where the integer
/// part has more digits than are kept (123443 to two digits is 1.2e5); never `-0`.
pub fn rounded(x: f64, digits: u8) -> String {
    if !x.is_finite() {
        return bifurcation::text::number(x);
    }
    let digits = usize::from(digits.clamp(1, 17));
    // The exponent after rounding (9.9999996 to six digits is 10).
    let scientific = format!("{x:.*e}", digits - 1);
    let (mantissa, exponent) = scientific.split_once('e').expect("`e` formatting");
    let exponent: i32 = exponent.parse().expect("an integer exponent");
    let text = if mantissa
        .trim_start_matches('-')
        .trim_matches(['0', '.'])
        .is_empty()
    {
        "0".to_string()
    } else if (-4..6).contains(&exponent) && exponent < digits as i32 {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        trimmed(&format!("{x:.decimals$}")).to_string()
    } else {
        format!("{}e{exponent}", trimmed(mantissa))
    };
    match text.strip_prefix('-') {
        Some(rest) if rest.trim_matches(['0', '.']).is_empty() => rest.to_string(),
        _ => text,
    }
}

/// A decimal without its trailing zeros (and point).
fn trimmed(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// A table cell that holds a number written with every digit.
enum Numeric {
    Real(f64),
    Complex(f64, f64),
}

impl Numeric {
    /// The number in `cell`, if it is one written by [`bifurcation::text::number`] or
    /// [`crate::output::complex`] with a fraction or exponent (counts and labels stay text).
    fn parse(cell: &str) -> Option<Numeric> {
        if cell == "-0" {
            return Some(Numeric::Real(-0.0));
        }
        if !cell.contains(['.', 'e']) || cell.contains(char::is_whitespace) {
            return None;
        }
        if let Ok(x) = cell.parse::<f64>() {
            return x.is_finite().then_some(Numeric::Real(x));
        }
        let body = cell.strip_suffix('i')?;
        // The sign between the parts: the last `+` or `-` that does not follow an `e`.
        let split = body
            .char_indices()
            .skip(1)
            .filter(|&(i, c)| (c == '+' || c == '-') && !body[..i].ends_with('e'))
            .map(|(i, _)| i)
            .last()?;
        let re = body[..split].parse::<f64>().ok()?;
        let im = body[split..].parse::<f64>().ok()?;
        (re.is_finite() && im.is_finite()).then_some(Numeric::Complex(re, im))
    }

    fn magnitude(&self) -> f64 {
        match *self {
            Numeric::Real(x) => x.abs(),
            Numeric::Complex(re, im) => re.hypot(im),
        }
    }

    fn shown(&self, scale: f64) -> String {
        match *self {
            Numeric::Real(x) => shown_beside(x, scale),
            Numeric::Complex(re, im) => complex_beside(re, im, scale),
        }
    }
}

/// The largest magnitude of the numbers in each column of `rows`, grown by more rows.
#[derive(Default)]
pub struct ColumnScales(Vec<f64>);

impl ColumnScales {
    /// Takes the numbers of `row` into account.
    pub fn add(&mut self, row: &[String]) {
        if self.0.len() < row.len() {
            self.0.resize(row.len(), 0.0);
        }
        for (scale, cell) in self.0.iter_mut().zip(row) {
            if let Some(n) = Numeric::parse(cell) {
                *scale = scale.max(n.magnitude());
            }
        }
    }

    /// `row` for people: its numbers rounded to the current digits, noise next to both its
    /// column's largest and its row's largest shown as 0 (a coupling of 1e-12 in a column of
    /// 1e8 is a value where its row's other entries are 1e-8); other cells as they are.
    pub fn shown(&self, row: &[String]) -> Vec<String> {
        let numbers: Vec<Option<Numeric>> = row.iter().map(|c| Numeric::parse(c)).collect();
        let row_scale = numbers
            .iter()
            .flatten()
            .map(Numeric::magnitude)
            .fold(0.0, f64::max);
        row.iter()
            .zip(&numbers)
            .enumerate()
            .map(|(c, (cell, number))| match (digits(), number) {
                (Digits::Significant(_), Some(n)) => {
                    let column = self.0.get(c).copied().unwrap_or(0.0);
                    n.shown(column.min(row_scale))
                }
                _ => cell.clone(),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_keeps_six_digits_and_drops_noise_and_negative_zero() {
        for (x, text) in [
            (0.060000000000000005, "0.06"),
            (0.029999999999999995, "0.03"),
            (-0.09999999999999999, "-0.1"),
            (8.399999999999999, "8.4"),
            (0.2538071065989847, "0.253807"),
            (-50.96000000000081, "-50.96"),
            (1.6999999999999253, "1.7"),
            (-0.0, "0"),
            (-1e-30, "-1e-30"),
            (999999.7, "1e6"),
            (9.9999996, "10"),
            (123456.4, "123456"),
            (1234567.0, "1.23457e6"),
            (0.000123456789, "0.000123457"),
            (0.0000123456789, "1.23457e-5"),
            (-2.5e-300, "-2.5e-300"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(rounded(x, 6), text, "{x}");
        }
        assert_eq!(rounded(-0.00000000001, 6), "-1e-11");
        assert_eq!(rounded(0.2538071065989847, 3), "0.254");
        assert_eq!(rounded(-4e-7, 1), "-4e-7");
        assert_eq!(rounded(123443.0, 2), "1.2e5");
        assert_eq!(rounded(-33.0, 1), "-3e1");
        assert_eq!(rounded(321.0, 3), "321");
    }

    #[test]
    fn rounded_numbers_are_within_half_a_unit_of_their_last_digit() {
        let mut x = 0.7315_f64;
        for _ in 0..2000 {
            x = (x * 3.7 + 0.123).fract() * 10f64.powi(((x * 1000.0) as i32 % 24) - 12);
            for digits in [1u8, 3, 6, 10] {
                let text = rounded(x, digits);
                let back: f64 = text.parse().unwrap();
                let unit = 10f64.powi(x.abs().log10().floor() as i32 - i32::from(digits) + 1);
                assert!(
                    (back - x).abs() <= 0.5 * unit * (1.0 + 1e-9),
                    "{x} {digits}: {text}"
                );
                let significant = text
                    .split('e')
                    .next()
                    .unwrap()
                    .trim_start_matches(['-', '0', '.'])
                    .replace('.', "");
                assert!(significant.len() <= usize::from(digits), "{x}: {text}");
            }
        }
    }

    #[test]
    fn digits_parse_from_one_to_seventeen_or_full() {
        assert_eq!("full".parse::<Digits>(), Ok(Digits::Full));
        assert_eq!("3".parse::<Digits>(), Ok(Digits::Significant(3)));
        for bad in ["0", "18", "-1", "six", ""] {
            let e = bad.parse::<Digits>().unwrap_err();
            assert!(e.contains("1 to 17"), "{e}");
        }
    }

    #[test]
    fn noise_next_to_its_column_or_modulus_is_zero_and_full_keeps_every_digit() {
        let rows: Vec<Vec<String>> = [
            [
                "z",
                "-1.7763568394002505e-15",
                "-0.10933458706841925+6.5469229119941454i",
            ],
            ["theta", "5.88", "1e-16-3.2i"],
            ["count", "12", "3e-11"],
        ]
        .iter()
        .map(|r| r.iter().map(|s| s.to_string()).collect())
        .collect();
        let mut scales = ColumnScales::default();
        rows.iter().for_each(|r| scales.add(r));
        let shown: Vec<Vec<String>> = rows.iter().map(|r| scales.shown(r)).collect();
        assert_eq!(shown[0], ["z", "0", "-0.109335+6.54692i"]);
        assert_eq!(shown[1], ["theta", "5.88", "0-3.2i"]);
        assert_eq!(shown[2], ["count", "12", "3e-11"]);
        let full = with_digits(Digits::Full, || scales.shown(&rows[0]));
        assert_eq!(full, rows[0]);
        assert_eq!(digits(), Digits::default(), "with_digits restores");
        let c = nalgebra::Complex::new;
        assert_eq!(
            shown_complexes(&[c(-1e-9, 0.0), c(-1e5, 0.0), c(1e-17, -3.2)]),
            ["-1e-9", "-100000", "0-3.2i"]
        );
        assert_eq!(
            shown_complex(&c(1.2, 1e-17)),
            "1.2",
            "a real eigenvalue with noise in its imaginary part"
        );
    }
}
