//! How numbers are written, in messages and in every output: the shortest form that reads
//! back to the same double (so CSV and tables lose nothing), in scientific notation when very
//! small or large (so that 1e-300 is not three hundred digits).

/// `x` as text.
pub fn number(x: f64) -> String {
    // Room for the longest, `-2.2250738585072014e-308`, so that it never grows.
    let mut text = String::with_capacity(24);
    push_number(&mut text, x);
    text
}

/// `x` as text, appended to `text` (no `String` of its own: a row of a large table is
/// written this way). The characters are those of Rust's `{x}` (between 1e-4 and 1e6, and
/// for zero and the non-finite) or `{x:e}` (elsewhere); the digits come from `zmij`, the
/// same shortest round-trip digits several times faster than the standard library's
/// (`the_fast_digits_are_the_standard_librarys`).
pub fn push_number(text: &mut String, x: f64) {
    use std::fmt::Write;
    let plain = x.abs() >= 1e-4 && x.abs() < 1e6;
    if x == 0.0 || !x.is_finite() {
        // Writing to a `String` cannot fail.
        let _ = write!(text, "{x}");
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let printed = buffer.format_finite(x.abs()).as_bytes();
    // zmij writes `12.34`, `0.001234` or `1.5e-07`: its digits, and where the decimal point
    // falls among them (x = 0.d₁d₂…dₖ × 10^point).
    let mut digits = [b'0'; 24];
    let (mut k, mut point, mut seen_point) = (0, 0i32, false);
    let mut rest = printed.len();
    for (i, &c) in printed.iter().enumerate() {
        match c {
            b'.' => seen_point = true,
            b'e' => {
                rest = i + 1;
                break;
            }
            _ => {
                // Leading zeros (of 0.001234) only move the point.
                if k == 0 && c == b'0' {
                    point -= i32::from(seen_point);
                } else {
                    digits[k] = c;
                    k += 1;
                    point += i32::from(!seen_point);
                }
            }
        }
    }
    if rest < printed.len() {
        let (negative, magnitude) = match printed[rest] {
            b'-' => (true, &printed[rest + 1..]),
            b'+' => (false, &printed[rest + 1..]),
            _ => (false, &printed[rest..]),
        };
        let e = magnitude
            .iter()
            .fold(0i32, |e, &d| 10 * e + i32::from(d - b'0'));
        point += if negative { -e } else { e };
    }
    while k > 1 && digits[k - 1] == b'0' {
        k -= 1;
    }
    // Where x lies exactly halfway between two shortest candidates, the two libraries round
    // the tie differently (1e15 + 0.25: zmij …02, the standard library …03).
    if k >= 16 && halfway(x.abs(), k) {
        let _ = if plain {
            write!(text, "{x}")
        } else {
            write!(text, "{x:e}")
        };
        return;
    }
    // Laid out in a buffer of bytes, then appended at once.
    let mut out = [b'0'; 48];
    let mut n = 0;
    let mut put = |bytes: &[u8]| {
        out[n..n + bytes.len()].copy_from_slice(bytes);
        n += bytes.len();
    };
    if x < 0.0 {
        put(b"-");
    }
    let mut exponent = None;
    if plain {
        // 1e-4 ≤ |x| < 1e6: the point is between −3 and 6.
        if point <= 0 {
            put(b"0.");
            put(&[b'0'; 4][..point.unsigned_abs() as usize]);
            put(&digits[..k]);
        } else {
            let point = point as usize;
            put(&digits[..k.min(point)]);
            if point >= k {
                put(&[b'0'; 8][..point - k]);
            } else {
                put(b".");
                put(&digits[point..k]);
            }
        }
    } else {
        put(&digits[..1]);
        if k > 1 {
            put(b".");
            put(&digits[1..k]);
        }
        exponent = Some(point - 1);
    }
    text.push_str(std::str::from_utf8(&out[..n]).unwrap_or("NaN"));
    if let Some(e) = exponent {
        let _ = write!(text, "e{e}");
    }
}

/// Whether the positive finite `x` is exactly halfway between two decimals of `k` significant
/// digits: whether its exact decimal expansion has k + 1 significant digits, the last a 5.
/// (Only k of 16 or 17 can tie: two shortest candidates fit in a double's rounding interval
/// only where a unit of the k-th digit is below its spacing.)
fn halfway(x: f64, k: usize) -> bool {
    let bits = x.to_bits();
    let (biased, fraction) = ((bits >> 52) as i32, bits & ((1 << 52) - 1));
    let (mut m, mut e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), biased - 1075)
    };
    let zeros = m.trailing_zeros();
    m >>= zeros;
    e += zeros as i32;
    // x = m · 2^e with m odd; its significant decimal digits are those of m · 5^(−e) for
    // e < 0, of m · 2^e (its trailing zeros dropped) for e ≥ 0.
    let significant: u128 = if e < 0 {
        // m · 5^(−e) ≥ 5^(−e) has more than 18 digits past 5^26.
        if e < -26 {
            return false;
        }
        m as u128 * 5u128.pow((-e) as u32)
    } else {
        // Past 2^127 the trailing zeros dropped would need m to hold a power of 5 it is too
        // short for.
        if e > 127 - 53 {
            return false;
        }
        let mut n = (m as u128) << e;
        while n.is_multiple_of(10) {
            n /= 10;
        }
        n
    };
    significant % 10 == 5 && significant.checked_ilog10() == Some(k as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What `number` wrote before its digits came from `zmij`.
    fn by_the_standard_library(x: f64) -> String {
        if x == 0.0 || (x.abs() >= 1e-4 && x.abs() < 1e6) || !x.is_finite() {
            format!("{x}")
        } else {
            format!("{x:e}")
        }
    }

    #[test]
    fn the_fast_digits_are_the_standard_librarys() {
        // Random bit patterns (every exponent, subnormals), random decimals of few digits
        // (the ties and round numbers of data), integers, powers of ten and the edges of
        // the two layouts, each with its neighbours.
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut values = vec![
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            5e-324,
            -0.0,
            0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.1 + 0.2,
            1.0 / 3.0,
            // Ties between two shortest candidates, which the libraries round differently.
            1e15 + 0.25,
            -(1e15 + 0.25),
            1e15 + 0.75,
            4503599627370495.5,
        ];
        assert!(halfway(1e15 + 0.25, 17) && !halfway(1e15 + 0.5, 17));
        for e in -320..=308 {
            for m in [1.0, 2.5, 9.999999999999999, 1.0000000000000002] {
                values.push(m * 10f64.powi(e));
            }
        }
        for edge in [1e-4f64, 1e6] {
            let mut x = edge;
            let mut y = edge;
            for _ in 0..50 {
                x = x.next_up();
                y = y.next_down();
                values.extend([x, y, -x, -y]);
            }
        }
        for _ in 0..400_000 {
            values.push(f64::from_bits(next()));
            let digits = (next() % 1_000_000) as f64;
            values.push(digits * 10f64.powi((next() % 24) as i32 - 12));
            values.push((next() % 10_000_000) as f64 - 5e6);
        }
        let mut text = String::new();
        for &x in &values {
            text.clear();
            push_number(&mut text, x);
            assert_eq!(text, by_the_standard_library(x), "{:#x}", x.to_bits());
        }
    }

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
