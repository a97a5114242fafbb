//! Locating a zero of a test function between two points of a branch or curve.

/// The zero of a continuous function of the arclength s between `lo` = (s₀, value) and `hi`,
/// where the values have opposite signs, by the Illinois variant of regula falsi
/// (superlinear, and the bracket always shrinks). `evaluate(s)` returns the function's value
/// and the point it was computed at; the last point computed is returned, None if an
/// evaluation fails.
pub fn illinois<T>(
    mut lo: (f64, f64),
    mut hi: (f64, f64),
    tolerance: f64,
    mut evaluate: impl FnMut(f64) -> Option<(f64, T)>,
) -> Option<T> {
    // An end already on the root: the bracket would otherwise close on the other end.
    for end in [lo, hi] {
        if end.1 == 0.0 {
            return evaluate(end.0).map(|(_, point)| point);
        }
    }
    let mut best = None;
    let mut side = 0i8;
    for _ in 0..60 {
        let s = (lo.0 * hi.1 - hi.0 * lo.1) / (hi.1 - lo.1);
        let s = if s.is_finite() && s > lo.0.min(hi.0) && s < lo.0.max(hi.0) {
            s
        } else {
            0.5 * (lo.0 + hi.0)
        };
        let (value, point) = evaluate(s)?;
        best = Some(point);
        if value == 0.0 {
            break;
        }
        if value * lo.1 < 0.0 {
            hi = (s, value);
            if side == -1 {
                lo.1 *= 0.5;
            }
            side = -1;
        } else {
            lo = (s, value);
            if side == 1 {
                hi.1 *= 0.5;
            }
            side = 1;
        }
        if (hi.0 - lo.0).abs() <= tolerance {
            break;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::illinois;

    #[test]
    fn finds_simple_zeros_to_the_tolerance() {
        for (f, root) in [
            (
                Box::new(|s: f64| s * s - 2.0) as Box<dyn Fn(f64) -> f64>,
                2f64.sqrt(),
            ),
            (Box::new(|s: f64| (s - 0.3).powi(3) + 0.01 * (s - 0.3)), 0.3),
            (Box::new(|s: f64| (1.5 - s).exp() - 1.0), 1.5),
        ] {
            let mut calls = 0;
            let s = illinois((0.0, f(0.0)), (2.0, f(2.0)), 1e-14, |s| {
                calls += 1;
                Some((f(s), s))
            })
            .expect("converges");
            assert!((s - root).abs() <= 1e-12, "{s} vs {root}");
            assert!(calls < 40, "{calls} evaluations");
        }
    }

    #[test]
    fn an_end_on_the_root_is_the_root() {
        // (a grid value exactly on a crossing: its value is 0, the other end's is not)
        let f = |s: f64| s;
        for (lo, hi) in [(0.0, 0.05), (-0.05, 0.0)] {
            let s = illinois((lo, f(lo)), (hi, f(hi)), 1e-14, |s| Some((f(s), s)));
            assert_eq!(s, Some(0.0), "[{lo}, {hi}]");
        }
    }

    #[test]
    fn a_failed_evaluation_is_none() {
        assert_eq!(
            illinois::<f64>((0.0, -1.0), (1.0, 1.0), 1e-12, |_| None),
            None
        );
    }
}
