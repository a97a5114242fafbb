//! Exact rational numbers on 128-bit integers.
//!
//! The coefficients of Euler–Lagrange equations are small (halves, twos, the decimals of a spec),
//! so machine integers keep them exact at a fraction of the cost of arbitrary precision. An
//! operation that would overflow yields [`Rational::OVERFLOW`], which absorbs every later
//! operation; the graph records it and the derivation reports an error, so a result is never
//! silently inexact.

use std::fmt;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub};

/// `num/den` in lowest terms with `den > 0`, or the overflow marker (`den == 0`).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Rational {
    num: i128,
    den: i128,
}

/// Greatest common divisor of |a| and |b| (Stein's binary algorithm: no 128-bit divisions,
/// which dominated the cost of rational arithmetic). Neither argument may be `i128::MIN`.
fn gcd(a: i128, b: i128) -> i128 {
    let (mut a, mut b) = (a.unsigned_abs(), b.unsigned_abs());
    if a == 0 || b == 0 {
        return (a | b) as i128;
    }
    let shift = (a | b).trailing_zeros();
    a >>= a.trailing_zeros();
    while b != 0 {
        b >>= b.trailing_zeros();
        if a > b {
            (a, b) = (b, a);
        }
        b -= a;
    }
    (a << shift) as i128
}

impl Rational {
    /// The result of an operation that overflowed.
    pub const OVERFLOW: Rational = Rational { num: 0, den: 0 };
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    pub const ONE: Rational = Rational { num: 1, den: 1 };

    /// `num/den` reduced; overflow if `den` is zero or a value is out of range.
    pub fn new(num: i128, den: i128) -> Rational {
        if den == 0 || num == i128::MIN || den == i128::MIN {
            return Rational::OVERFLOW;
        }
        if den == 1 {
            return Rational { num, den };
        }
        let g = gcd(num, den).max(1);
        let sign = if den < 0 { -1 } else { 1 };
        Rational {
            num: sign * num / g,
            den: sign * den / g,
        }
    }

    /// An integer.
    pub fn integer(n: i64) -> Rational {
        Rational {
            num: n as i128,
            den: 1,
        }
    }

    /// Whether an earlier operation overflowed.
    pub fn is_overflow(self) -> bool {
        self.den == 0
    }

    pub fn numer(self) -> i128 {
        self.num
    }

    pub fn denom(self) -> i128 {
        self.den
    }

    pub fn is_zero(self) -> bool {
        self.num == 0 && self.den == 1
    }

    pub fn is_one(self) -> bool {
        self.num == 1 && self.den == 1
    }

    pub fn is_negative(self) -> bool {
        self.num < 0
    }

    pub fn is_positive(self) -> bool {
        self.num > 0
    }

    pub fn is_integer(self) -> bool {
        self.den == 1
    }

    pub fn abs(self) -> Rational {
        Rational {
            num: self.num.abs(),
            den: self.den,
        }
    }

    /// 1/x (overflow for zero).
    pub fn recip(self) -> Rational {
        Rational::new(self.den, self.num)
    }

    /// `x^n` for an integer n; None for zero to a negative power.
    pub fn pow(self, n: i64) -> Option<Rational> {
        if n < 0 && self.num == 0 && !self.is_overflow() {
            return None;
        }
        let base = if n < 0 { self.recip() } else { self };
        let mut result = Rational::ONE;
        for _ in 0..n.unsigned_abs() {
            result *= base;
            if result.is_overflow() {
                break;
            }
        }
        Some(result)
    }

    /// The greatest common divisor of two rationals (gcd of numerators over lcm of
    /// denominators), positive.
    pub fn gcd(self, other: Rational) -> Rational {
        if self.is_overflow() || other.is_overflow() {
            return Rational::OVERFLOW;
        }
        if self.num == 0 {
            return other.abs();
        }
        if other.num == 0 {
            return self.abs();
        }
        let g = gcd(self.den, other.den);
        match (self.den / g).checked_mul(other.den) {
            Some(lcm) => Rational::new(gcd(self.num, other.num), lcm),
            None => Rational::OVERFLOW,
        }
    }

    /// The nearest `f64` (NaN for the overflow marker).
    pub fn to_f64(self) -> f64 {
        if self.is_overflow() {
            return f64::NAN;
        }
        // Exact when both fit in the 53-bit mantissa, so the division rounds once.
        const EXACT: i128 = 1 << 53;
        if self.num.abs() <= EXACT && self.den <= EXACT {
            return self.num as f64 / self.den as f64;
        }
        let int = self.num / self.den;
        let rem = self.num % self.den;
        int as f64 + rem as f64 / self.den as f64
    }

    /// The exact rational a decimal literal such as `19.6` or `1e-3` denotes (not its binary
    /// approximation), so that `0.1` is exactly one tenth; None if it does not fit.
    pub fn from_decimal(text: &str) -> Option<Rational> {
        let text = text.replace('_', "");
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(at) => (&text[..at], text[at + 1..].parse::<i32>().ok()?),
            None => (text.as_str(), 0),
        };
        let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let digits = format!("{int_part}{frac_part}");
        if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
            return None;
        }
        let digits = digits.trim_start_matches('0');
        let numerator: i128 = if digits.is_empty() {
            0
        } else {
            digits.parse().ok()?
        };
        let scale = exponent as i64 - frac_part.len() as i64;
        let power = 10i128.checked_pow(u32::try_from(scale.unsigned_abs()).ok()?)?;
        let value = if scale >= 0 {
            Rational::new(numerator.checked_mul(power)?, 1)
        } else {
            Rational::new(numerator, power)
        };
        (!value.is_overflow()).then_some(value)
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_overflow() {
            write!(f, "overflow")
        } else if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

impl Add for Rational {
    type Output = Rational;
    fn add(self, o: Rational) -> Rational {
        if self.is_overflow() || o.is_overflow() {
            return Rational::OVERFLOW;
        }
        if self.den == 1 && o.den == 1 {
            return self
                .num
                .checked_add(o.num)
                .map_or(Rational::OVERFLOW, |n| Rational::new(n, 1));
        }
        let g = gcd(self.den, o.den);
        let (a, b) = (self.den / g, o.den / g);
        let num = self
            .num
            .checked_mul(b)
            .and_then(|x| o.num.checked_mul(a).and_then(|y| x.checked_add(y)));
        match (num, a.checked_mul(o.den)) {
            (Some(n), Some(d)) => Rational::new(n, d),
            _ => Rational::OVERFLOW,
        }
    }
}

impl Sub for Rational {
    type Output = Rational;
    fn sub(self, o: Rational) -> Rational {
        self + (-o)
    }
}

impl Neg for Rational {
    type Output = Rational;
    fn neg(self) -> Rational {
        Rational {
            num: -self.num,
            den: self.den,
        }
    }
}

impl Mul for Rational {
    type Output = Rational;
    fn mul(self, o: Rational) -> Rational {
        if self.is_overflow() || o.is_overflow() {
            return Rational::OVERFLOW;
        }
        if self.den == 1 && o.den == 1 {
            return self
                .num
                .checked_mul(o.num)
                .map_or(Rational::OVERFLOW, |n| Rational::new(n, 1));
        }
        // Cross-reduce first so that the products stay small; the factors are then coprime,
        // so the result is in lowest terms.
        let g1 = gcd(self.num, o.den).max(1);
        let g2 = gcd(o.num, self.den).max(1);
        let num = (self.num / g1).checked_mul(o.num / g2);
        let den = (self.den / g2).checked_mul(o.den / g1);
        match (num, den) {
            (Some(num), Some(den)) if num != i128::MIN => Rational { num, den },
            _ => Rational::OVERFLOW,
        }
    }
}

impl Div for Rational {
    type Output = Rational;
    #[allow(clippy::suspicious_arithmetic_impl)] // x / y = x · (1/y), exactly
    fn div(self, o: Rational) -> Rational {
        self * o.recip()
    }
}

impl AddAssign for Rational {
    fn add_assign(&mut self, o: Rational) {
        *self = *self + o;
    }
}

impl MulAssign for Rational {
    fn mul_assign(&mut self, o: Rational) {
        *self = *self * o;
    }
}

/// The same operations on references, so that call sites need not copy explicitly.
macro_rules! by_reference {
    ($($trait:ident $method:ident),*) => {$(
        impl $trait<&Rational> for &Rational {
            type Output = Rational;
            fn $method(self, o: &Rational) -> Rational {
                (*self).$method(*o)
            }
        }
        impl $trait<&Rational> for Rational {
            type Output = Rational;
            fn $method(self, o: &Rational) -> Rational {
                self.$method(*o)
            }
        }
        impl $trait<Rational> for &Rational {
            type Output = Rational;
            fn $method(self, o: Rational) -> Rational {
                (*self).$method(o)
            }
        }
    )*};
}
by_reference!(Add add, Sub sub, Mul mul, Div div);

impl AddAssign<&Rational> for Rational {
    fn add_assign(&mut self, o: &Rational) {
        *self = *self + *o;
    }
}

#[cfg(test)]
mod tests {
    use super::{Rational, gcd};

    #[test]
    fn arithmetic_is_exact_and_reduced() {
        let a = Rational::new(1, 10);
        let b = Rational::new(2, 10);
        assert_eq!(a + b, Rational::new(3, 10));
        assert_eq!(Rational::new(6, -4), Rational::new(-3, 2));
        assert_eq!(a * Rational::integer(10), Rational::ONE);
        assert_eq!(Rational::new(2, 3).pow(-2), Some(Rational::new(9, 4)));
        assert_eq!(Rational::ZERO.pow(-1), None);
        assert_eq!(
            Rational::new(4, 6).gcd(Rational::new(2, 9)),
            Rational::new(2, 9)
        );
        assert_eq!(Rational::from_decimal("19.6"), Some(Rational::new(98, 5)));
        assert_eq!(Rational::from_decimal("1e-3"), Some(Rational::new(1, 1000)));
        assert_eq!(
            Rational::from_decimal("2.5E2"),
            Some(Rational::integer(250))
        );
        assert_eq!(Rational::new(1, 10).to_f64(), 0.1);
    }

    #[test]
    fn overflow_is_sticky_and_never_silent() {
        let big = Rational::new(i128::MAX / 2, 1);
        let o = big * big;
        assert!(o.is_overflow());
        assert!((o + Rational::ONE).is_overflow());
        assert!((Rational::ONE * o).is_overflow());
        assert!(o.to_f64().is_nan());
        assert_eq!(Rational::from_decimal("1e300"), None);
        assert!(Rational::new(1, 3).pow(200).unwrap().is_overflow());
    }

    /// Euclid's algorithm, the reference for the binary one.
    fn euclid(mut a: i128, mut b: i128) -> i128 {
        (a, b) = (a.abs(), b.abs());
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    }

    #[test]
    fn binary_gcd_and_fast_paths_agree_with_reference_arithmetic() {
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = |bits: u32| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> (64 - bits)) as i128 - (1i128 << (bits - 1))
        };
        for bits in [3, 8, 20, 40, 63] {
            for _ in 0..2000 {
                let (a, b) = (next(bits) * next(bits), next(bits));
                assert_eq!(gcd(a, b), euclid(a, b), "gcd({a}, {b})");
                let (p, q) = (Rational::new(a, 1), Rational::new(b, 1));
                let (r, s) = (Rational::new(a, 7), Rational::new(b, 12));
                for (u, v) in [(p, q), (p, s), (r, q), (r, s)] {
                    let (un, ud, vn, vd) = (u.numer(), u.denom(), v.numer(), v.denom());
                    let product = un.checked_mul(vn).zip(ud.checked_mul(vd));
                    if let Some((n, d)) = product {
                        assert_eq!(u * v, Rational::new(n, d), "{u} * {v}");
                    }
                    let sum = un
                        .checked_mul(vd)
                        .zip(vn.checked_mul(ud))
                        .and_then(|(x, y)| x.checked_add(y))
                        .zip(ud.checked_mul(vd));
                    if let Some((n, d)) = sum {
                        assert_eq!(u + v, Rational::new(n, d), "{u} + {v}");
                    }
                }
            }
        }
        assert_eq!(gcd(0, 0), 0);
        assert_eq!(gcd(0, -12), 12);
        assert_eq!(gcd(i128::MAX, i128::MAX - 1), 1);
    }
}
