//! Two-parameter curves of folds and period doublings of cycles, against closed forms and
//! against shooting.

use super::{Rossler, settled_orbit};
use bifurcation::periodic::shooting::{self, ShootingOptions};
use bifurcation::{
    CycleContinuation, CycleCurve, CycleCurveEnd, CycleCurvePoint, CycleOptions, CyclePoint,
    Cycles, FieldError, SpecialKind, VectorField,
};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// ṙ = r(μ + νr² − r⁴), θ̇ = 1 + r², parameters [μ, ν]. For ν > 0 the Hopf point at μ = 0
/// is subcritical and its cycles fold at μ = −ν²/4, where r² = ν/2 and T = 2π/(1 + ν/2): the
/// LPC curve, which ends at the Bautin point (0, 0).
pub(crate) struct Quintic;

impl VectorField for Quintic {
    fn dim(&self) -> usize {
        2
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into(), "nu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let rho = x[0] * x[0] + x[1] * x[1];
        let (g, w) = (p[0] + p[1] * rho - rho * rho, 1.0 + rho);
        out[0] = g * x[0] - w * x[1];
        out[1] = w * x[0] + g * x[1];
        Ok(())
    }
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.eval(x, p, out)?;
        let rho = x[0] * x[0] + x[1] * x[1];
        let (g, w) = (p[0] + p[1] * rho - rho * rho, 1.0 + rho);
        let dg = [
            2.0 * x[0] * (p[1] - 2.0 * rho),
            2.0 * x[1] * (p[1] - 2.0 * rho),
        ];
        let dw = [2.0 * x[0], 2.0 * x[1]];
        jx[(0, 0)] = g + x[0] * dg[0] - x[1] * dw[0];
        jx[(0, 1)] = x[0] * dg[1] - w - x[1] * dw[1];
        jx[(1, 0)] = w + x[0] * dw[0] + x[1] * dg[0];
        jx[(1, 1)] = x[0] * dw[1] + g + x[1] * dg[1];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let rho = x[0] * x[0] + x[1] * x[1];
        jp[(0, 0)] = x[0];
        jp[(1, 0)] = x[1];
        jp[(0, 1)] = rho * x[0];
        jp[(1, 1)] = rho * x[1];
        Ok(())
    }
}

/// A cycle whose transverse plane turns by half a turn per period (a Möbius band): in (x₁, x₂)
/// ṙ = r(μ − r²), θ̇ = ω = 1 + r²; in y = (y₁, y₂), ẏ = ½ω J y + (ν − r²) y + M(x) y with
/// M(x) = [[x₁, x₂], [x₂, −x₁]]. In the frame turning with θ/2 the y-equation is constant on
/// the cycle r² = μ, with rates ν − μ ± √μ; after one period T = 2π/(1 + μ) the frame has
/// turned by π, so the multipliers are −e^{T(ν − μ ± √μ)}: a period doubling on the curve
/// ν = μ − √μ. Parameters [μ, ν].
struct Mobius;

impl VectorField for Mobius {
    fn dim(&self) -> usize {
        4
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into(), "nu".into()]
    }
    fn eval(&self, s: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let (x1, x2, y1, y2) = (s[0], s[1], s[2], s[3]);
        let rho = x1 * x1 + x2 * x2;
        let (w, a) = (1.0 + rho, p[1] - rho);
        out[0] = (p[0] - rho) * x1 - w * x2;
        out[1] = w * x1 + (p[0] - rho) * x2;
        out[2] = -0.5 * w * y2 + a * y1 + x1 * y1 + x2 * y2;
        out[3] = 0.5 * w * y1 + a * y2 + x2 * y1 - x1 * y2;
        Ok(())
    }
    fn jacobian(
        &self,
        s: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.eval(s, p, out)?;
        let (x1, x2, y1, y2) = (s[0], s[1], s[2], s[3]);
        let rho = x1 * x1 + x2 * x2;
        let (w, a, g) = (1.0 + rho, p[1] - rho, p[0] - rho);
        let d = [2.0 * x1, 2.0 * x2]; // ∂ρ = ∂ω = −∂a = −∂g
        jx.fill(0.0);
        jx[(0, 0)] = g - d[0] * x1 - d[0] * x2;
        jx[(0, 1)] = -d[1] * x1 - w - d[1] * x2;
        jx[(1, 0)] = w + d[0] * x1 - d[0] * x2;
        jx[(1, 1)] = d[1] * x1 + g - d[1] * x2;
        for (c, dc) in d.iter().enumerate() {
            jx[(2, c)] = -0.5 * dc * y2 - dc * y1;
            jx[(3, c)] = 0.5 * dc * y1 - dc * y2;
        }
        jx[(2, 0)] += y1;
        jx[(2, 1)] += y2;
        jx[(3, 0)] += -y2;
        jx[(3, 1)] += y1;
        jx[(2, 2)] = a + x1;
        jx[(2, 3)] = -0.5 * w + x2;
        jx[(3, 2)] = 0.5 * w + x2;
        jx[(3, 3)] = a - x1;
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        s: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jp.fill(0.0);
        jp[(0, 0)] = s[0];
        jp[(1, 0)] = s[1];
        jp[(2, 1)] = s[2];
        jp[(3, 1)] = s[3];
        Ok(())
    }
}

fn circle(radius: f64, period: f64, dim: usize) -> bifurcation::Orbit {
    let times: Vec<f64> = (0..=200).map(|k| period * k as f64 / 200.0).collect();
    let states = times
        .iter()
        .map(|t| {
            let phase = 2.0 * PI * t / period;
            let mut x = vec![0.0; dim];
            x[0] = radius * phase.cos();
            x[1] = radius * phase.sin();
            x
        })
        .collect();
    bifurcation::Orbit { times, states }
}

fn branch(
    field: &dyn VectorField,
    parameters: &[f64],
    orbit: &bifurcation::Orbit,
    options: &CycleOptions,
) -> Cycles {
    let mut observer = |_: &CyclePoint| {};
    CycleContinuation {
        field,
        parameters: parameters.to_vec(),
        index: 0,
    }
    .from_orbit(orbit, options, &mut observer)
    .unwrap()
}

/// The quintic's fold of cycles at ν = 1 (parameters [−0.2, 1]): its unstable small cycles from
/// μ = 0 fold at μ = −1/4 into stable large ones; the branch from the large cycle at μ = −0.2,
/// r² = (1 + √0.2)/2, towards the fold.
pub(crate) fn quintic_fold() -> bifurcation::CycleSpecialPoint {
    fold_of(&Quintic, 1.0, &CycleOptions::default())
}

/// The fold of the quintic's cycles at ν (ν > 0) in `field` (the quintic in other coordinates,
/// or coupled to more states), on the branch of [`fold_branch`].
pub(crate) fn fold_of(
    field: &dyn VectorField,
    nu: f64,
    mesh: &CycleOptions,
) -> bifurcation::CycleSpecialPoint {
    fold_branch(field, nu, mesh)
        .special_points
        .into_iter()
        .find(|s| s.kind == SpecialKind::LPC)
        .expect("the quintic's cycles fold")
}

/// The branch of `field`'s cycles at ν from the quintic's large cycle at μ = −0.2 ν², r² =
/// ν(1 + √0.2)/2, towards the fold, with `options`' mesh and steps.
pub(crate) fn fold_branch(field: &dyn VectorField, nu: f64, mesh: &CycleOptions) -> Cycles {
    let options = CycleOptions {
        min: -1.0 - nu * nu,
        max: 1.0,
        initial_step: -0.01,
        ..*mesh
    };
    let rho = nu * (1.0 + 0.2f64.sqrt()) / 2.0;
    let orbit = circle(rho.sqrt(), 2.0 * PI / (1.0 + rho), field.dim());
    branch(field, &[-0.2 * nu * nu, nu], &orbit, &options)
}

/// The curve from `start` along both directions of the second parameter (index 1).
fn both_ways(
    field: &dyn VectorField,
    parameters: &[f64],
    start: &bifurcation::CycleSpecialPoint,
    second_bounds: (f64, f64),
    options: &CycleOptions,
) -> [CycleCurve; 2] {
    let continuation = CycleContinuation {
        field,
        parameters: parameters.to_vec(),
        index: 0,
    };
    [1.0, -1.0].map(|sign| {
        let options = CycleOptions {
            initial_step: sign * options.initial_step.abs(),
            ..*options
        };
        let mut observer = |_: &CycleCurvePoint| {};
        continuation
            .curve(start, 1, second_bounds, &options, &mut observer)
            .unwrap()
    })
}

#[test]
fn the_fold_of_cycles_follows_mu_equals_minus_nu_squared_over_four_to_the_bautin_point() {
    let lpc = &quintic_fold();
    assert!((lpc.point.parameter + 0.25).abs() < 1e-8);
    let options = CycleOptions {
        min: -2.0,
        max: 1.0,
        max_step: 0.1,
        ..Default::default()
    };
    let [up, down] = both_ways(&Quintic, &[-0.2, 1.0], lpc, (-1.0, 2.0), &options);
    // Up to the bound ν = 2, down to the Bautin point where the cycles vanish.
    assert!(
        matches!(up.end, CycleCurveEnd::Bound { parameter: 1, value } if value == 2.0),
        "{:?}",
        up.end
    );
    match down.end {
        CycleCurveEnd::HopfPoint { parameters } => {
            assert!(
                parameters[0].abs() < 1e-4 && parameters[1].abs() < 1e-2,
                "{parameters:?}"
            );
            // The estimate is nearer the Bautin point than the last point, and no point is
            // reported past it (t7_8).
            let last = down.points.last().unwrap();
            assert!(
                last.second > 0.0 && parameters[1].abs() < last.second,
                "{last:?}"
            );
        }
        ref end => panic!("{end:?}"),
    }
    let mut worst = [0.0f64; 3];
    for p in up.points.iter().chain(&down.points) {
        let nu = p.second;
        if nu < 0.05 {
            continue; // near the Bautin point the mesh is coarse beside the tiny cycle
        }
        worst[0] = worst[0].max((p.cycle.parameter + nu * nu / 4.0).abs());
        worst[1] = worst[1].max((p.cycle.period - 2.0 * PI / (1.0 + nu / 2.0)).abs());
        worst[2] = worst[2].max((p.cycle.amplitude[0] - (nu / 2.0).sqrt()).abs());
        assert!(p.critical_multiplier_error < 1e-4, "{p:?}");
    }
    println!(
        "{} + {} points; worst errors: μ {:.1e}, T {:.1e}, amplitude {:.1e}",
        up.points.len(),
        down.points.len(),
        worst[0],
        worst[1],
        worst[2]
    );
    assert!(
        worst[0] < 1e-10 && worst[1] < 1e-9 && worst[2] < 1e-9,
        "{worst:?}"
    );
    assert!(up.special_points.is_empty() && down.special_points.is_empty());
}

#[test]
fn the_period_doubling_follows_nu_equals_mu_minus_root_mu_through_its_turn() {
    // ν = 0: the cycles r² = μ double their period at μ = 1 (unstable before, stable after).
    let options = CycleOptions {
        min: 0.1,
        max: 2.0,
        max_step: 0.1,
        ..Default::default()
    };
    let radius = 0.5f64.sqrt();
    let cycles = branch(
        &Mobius,
        &[0.5, 0.0],
        &circle(radius, 2.0 * PI / 1.5, 4),
        &options,
    );
    let pd = cycles
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::PD)
        .unwrap_or_else(|| panic!("{:?}", cycles.special_points));
    assert!(
        (pd.point.parameter - 1.0).abs() < 1e-8,
        "{}",
        pd.point.parameter
    );
    let options = CycleOptions {
        min: 0.0,
        max: 5.0,
        max_step: 0.1,
        ..Default::default()
    };
    let [up, down] = both_ways(&Mobius, &[0.5, 0.0], pd, (-1.0, 2.0), &options);
    assert!(
        matches!(up.end, CycleCurveEnd::Bound { parameter: 1, value } if value == 2.0),
        "{:?}",
        up.end
    );
    // Down in ν to its least value −1/4 at μ = 1/4, then up again as μ falls: the curve
    // turns, and ends where the cycles shrink to the equilibrium at μ = 0.
    let least = down
        .points
        .iter()
        .map(|p| p.second)
        .fold(f64::INFINITY, f64::min);
    assert!((least + 0.25).abs() < 1e-3, "{least}");
    assert!(
        matches!(
            down.end,
            CycleCurveEnd::HopfPoint { .. } | CycleCurveEnd::Bound { parameter: 0, .. }
        ),
        "{:?}",
        down.end
    );
    let mut worst = [0.0f64; 3];
    for p in up.points.iter().chain(&down.points) {
        let mu = p.cycle.parameter;
        if mu < 0.01 {
            continue;
        }
        worst[0] = worst[0].max((p.second - (mu - mu.sqrt())).abs());
        worst[1] = worst[1].max((p.cycle.period - 2.0 * PI / (1.0 + mu)).abs());
        worst[2] = worst[2].max(p.critical_multiplier_error);
        // The other transverse multiplier, −e^{−2T√μ}, is inside the circle.
        assert_eq!(p.cycle.unstable, 0, "{p:?}");
    }
    println!(
        "{} + {} points; worst errors: ν {:.1e}, T {:.1e}, multiplier −1 {:.1e}",
        up.points.len(),
        down.points.len(),
        worst[0],
        worst[1],
        worst[2]
    );
    assert!(
        worst[0] < 1e-9 && worst[1] < 1e-9 && worst[2] < 1e-9,
        "{worst:?}"
    );
}

#[test]
fn rossler_period_doubling_curve_has_a_multiplier_minus_one_by_shooting() {
    let parameters = [2.5, 0.2, 0.2];
    let orbit = settled_orbit(&Rossler, &parameters, &[1.0, 1.0, 0.0]);
    let options = CycleOptions {
        max: 3.5,
        max_step: 0.1,
        ..Default::default()
    };
    let cycles = branch(&Rossler, &parameters, &orbit, &options);
    let pd = cycles
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::PD)
        .unwrap();
    let options = CycleOptions {
        min: 1.0,
        max: 8.0,
        max_step: 0.05,
        max_points: 100,
        ..Default::default()
    };
    let [up, down] = both_ways(&Rossler, &parameters, pd, (0.15, 0.3), &options);
    for curve in [&up, &down] {
        let last = curve.points.last().unwrap();
        println!(
            "{} points to (c, a) = ({}, {}): {:?}",
            curve.points.len(),
            last.cycle.parameter,
            last.second,
            curve.end
        );
        assert!(
            matches!(curve.end, CycleCurveEnd::Bound { parameter: 1, .. }),
            "{:?}",
            curve.end
        );
        for p in curve.points.iter().step_by(5) {
            let at = [p.cycle.parameter, p.second, 0.2];
            let shot = shooting::cycle(
                &Rossler,
                &at,
                &p.cycle.orbit[0],
                p.cycle.period,
                &ShootingOptions::default(),
            )
            .unwrap();
            let nearest = shot
                .multipliers
                .iter()
                .map(|z| (z.re + 1.0).hypot(z.im))
                .fold(f64::INFINITY, f64::min);
            println!(
                "(c, a) = ({:.6}, {:.6}): shooting's multiplier nearest −1 is {nearest:.1e} \
                 from it, period {:.1e} apart",
                p.cycle.parameter,
                p.second,
                (shot.period - p.cycle.period).abs()
            );
            assert!(nearest < 1e-8, "{:?}", shot.multipliers);
            assert!((shot.period - p.cycle.period).abs() < 1e-9);
        }
    }
}

#[test]
fn a_curve_starts_only_at_a_fold_or_a_period_doubling() {
    let options = CycleOptions {
        min: 0.1,
        max: 2.0,
        max_step: 0.1,
        ..Default::default()
    };
    let radius = 0.5f64.sqrt();
    let cycles = branch(
        &Mobius,
        &[0.5, 0.0],
        &circle(radius, 2.0 * PI / 1.5, 4),
        &options,
    );
    let pd = cycles
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::PD)
        .unwrap();
    let continuation = CycleContinuation {
        field: &Mobius as &dyn VectorField,
        parameters: vec![0.5, 0.0],
        index: 0,
    };
    let mut observer = |_: &CycleCurvePoint| {};
    let mut not_a_pd = pd.clone();
    not_a_pd.kind = SpecialKind::NS;
    let error = continuation
        .curve(&not_a_pd, 1, (-1.0, 1.0), &options, &mut observer)
        .unwrap_err();
    assert!(format!("{error:?}").contains("LPC or a PD"), "{error:?}");
    let error = continuation
        .curve(pd, 0, (-1.0, 1.0), &options, &mut observer)
        .unwrap_err();
    assert!(format!("{error:?}").contains("another"), "{error:?}");
    let error = continuation
        .curve(pd, 1, (0.5, 1.0), &options, &mut observer)
        .unwrap_err();
    assert!(
        format!("{error:?}").contains("must hold its value"),
        "{error:?}"
    );
}

#[test]
fn a_curve_leaves_its_box_where_it_first_meets_a_bound() {
    // μ = −ν²/4 meets ν = 1.4 at μ = −0.49, before μ = −0.5 (at ν = 1.414): a long step that
    // crosses both must end on the first.
    let lpc = &quintic_fold();
    for max_step in [0.05, 0.2, 0.5, 1.0] {
        let options = CycleOptions {
            min: -0.5,
            max: 1.0,
            max_step,
            ..Default::default()
        };
        let [up, _] = both_ways(&Quintic, &[-0.2, 1.0], lpc, (0.2, 1.4), &options);
        assert!(
            matches!(up.end, CycleCurveEnd::Bound { parameter: 1, value } if value == 1.4),
            "max step {max_step}: {:?}",
            up.end
        );
        for p in &up.points {
            assert!(
                p.cycle.parameter >= -0.5 - 1e-12 && p.second <= 1.4 + 1e-12,
                "{p:?}"
            );
        }
    }
}
