//! Finds of the seventh outside trial (`docs/reliability.md`), each kept as a test.

use super::curves::{Quintic, quintic_fold};
use super::systems::HopfNormalForm;
use super::{cycles_from_hopf, hopf_points};
use bifurcation::{
    CycleContinuation, CycleCurveEnd, CycleCurvePoint, CycleEnd, CycleOptions, CyclePoint,
    SpecialKind, VectorField,
};
use std::f64::consts::PI;

fn circle(radius: f64, samples: usize) -> bifurcation::Orbit {
    let times: Vec<f64> = (0..=samples)
        .map(|k| 2.0 * PI * k as f64 / samples as f64)
        .collect();
    let states = times
        .iter()
        .map(|t| vec![radius * t.cos(), radius * t.sin()])
        .collect();
    bifurcation::Orbit { times, states }
}

#[test]
fn t7_1_a_long_step_through_the_hopf_point_ends_there_without_a_false_fold() {
    // ṙ = r(μ − r²): cycles r = √μ down to the Hopf point μ = 0; the default largest step
    // is longer than the small cycles are large, and went through it and back.
    let options = CycleOptions {
        min: -0.5,
        max: 0.5,
        initial_step: -0.01,
        ..Default::default()
    };
    let mut observer = |_: &CyclePoint| {};
    let cycles = CycleContinuation {
        field: &HopfNormalForm as &dyn VectorField,
        parameters: vec![0.5, 1.0, -1.0],
        index: 0,
    }
    .from_orbit(&circle(0.5f64.sqrt(), 400), &options, &mut observer)
    .unwrap();
    let kinds: Vec<SpecialKind> = cycles.special_points.iter().map(|s| s.kind).collect();
    assert!(!kinds.contains(&SpecialKind::LPC), "{kinds:?}");
    match cycles.end {
        CycleEnd::HopfPoint { parameter } => assert!(parameter.abs() < 1e-6, "{parameter}"),
        other => panic!("{other:?} {kinds:?}"),
    }
    // No cycle reported past the Hopf point, none retraced.
    let parameters: Vec<f64> = cycles.points.iter().map(|p| p.parameter).collect();
    assert!(parameters.windows(2).all(|w| w[1] < w[0]), "{parameters:?}");
    assert!(parameters.iter().all(|&mu| mu > 0.0));
}

#[test]
fn t7_2_a_branch_that_starts_above_the_period_limit_and_falls_is_not_cut() {
    // The quintic's cycles start at the Hopf point with T = 2π and fall towards 2.66.
    let hopf = &hopf_points(&Quintic, &[-0.5, 1.0], 0, &[0.0, 0.0], (-0.5, 0.5))[0];
    let options = CycleOptions {
        min: -0.5,
        max: 0.5,
        max_period: 6.0,
        ..Default::default()
    };
    let cycles = cycles_from_hopf(&Quintic, &[-0.5, 1.0], hopf, &options);
    assert!(
        matches!(cycles.end, CycleEnd::Bound(b) if b == 0.5),
        "{:?}",
        cycles.end
    );
    assert!(cycles.points.len() > 10);
}

#[test]
fn t7_4_a_field_whose_cycles_are_tiny_starts_within_the_range() {
    // ṙ = r(μ − 1e8 r²): cycles r = 1e-4 √μ; the default first amplitude 0.01 would sit at
    // μ = 1e4 by the normal form.
    let parameters = [-0.5, 1.0, -1e8];
    let hopf = &hopf_points(&HopfNormalForm, &parameters, 0, &[0.0, 0.0], (-0.5, 1.0))[0];
    let options = CycleOptions {
        min: -0.5,
        max: 1.0,
        ..Default::default()
    };
    let cycles = cycles_from_hopf(&HopfNormalForm, &parameters, hopf, &options);
    assert!(
        matches!(cycles.end, CycleEnd::Bound(b) if b == 1.0),
        "{:?}",
        cycles.end
    );
    let first = &cycles.points[0];
    assert!(first.parameter < 0.2, "{first:?}");
    for p in &cycles.points {
        assert!((-0.5..=1.0).contains(&p.parameter), "{p:?}");
        let radius = 1e-4 * p.parameter.sqrt();
        assert!((p.amplitude[0] - radius).abs() < 1e-3 * radius, "{p:?}");
    }
}

#[test]
fn t7_9_a_curve_that_starts_on_a_bound_of_its_range_does_not_repeat_its_first_point() {
    let lpc = quintic_fold();
    let continuation = CycleContinuation {
        field: &Quintic as &dyn VectorField,
        parameters: vec![-0.2, 1.0],
        index: 0,
    };
    // Down from ν = 1, the lower bound: the start alone. Up: no point twice.
    for sign in [-1.0, 1.0] {
        let options = CycleOptions {
            min: -2.0,
            initial_step: sign * 0.01,
            ..Default::default()
        };
        let mut observer = |_: &CycleCurvePoint| {};
        let curve = continuation
            .curve(&lpc, 1, (1.0, 2.0), &options, &mut observer)
            .unwrap();
        assert!(
            matches!(curve.end, CycleCurveEnd::Bound { parameter: 1, .. }),
            "{:?}",
            curve.end
        );
        if sign < 0.0 {
            assert_eq!(curve.points.len(), 1, "{:?}", curve.points);
        }
        let seconds: Vec<f64> = curve.points.iter().map(|p| p.second).collect();
        assert!(seconds.windows(2).all(|w| w[1] > w[0]), "{seconds:?}");
    }
}

#[test]
fn t7_4_the_first_cycle_stays_within_a_bound_near_the_hopf_point() {
    let parameters = [-0.5, 1.0, -1.0];
    let hopf = &hopf_points(&HopfNormalForm, &parameters, 0, &[0.0, 0.0], (-0.5, 0.5))[0];
    let continuation = CycleContinuation {
        field: &HopfNormalForm as &dyn VectorField,
        parameters: parameters.to_vec(),
        index: 0,
    };
    let options = CycleOptions {
        min: -0.5,
        max: 0.001,
        ..Default::default()
    };
    let mut observer = |_: &CyclePoint| {};
    let cycles = continuation
        .from_hopf(hopf, &options, &mut observer)
        .unwrap();
    assert!(
        cycles.points.iter().all(|p| p.parameter <= 0.001 + 1e-12),
        "{:?}",
        cycles
            .points
            .iter()
            .map(|p| p.parameter)
            .collect::<Vec<_>>()
    );
    assert!(
        matches!(cycles.end, CycleEnd::Bound(b) if b == 0.001),
        "{:?}",
        cycles.end
    );
    // With the bound on the Hopf point the cycles lie beyond it: said so.
    let options = CycleOptions {
        max: 0.0,
        ..options
    };
    let mut observer = |_: &CyclePoint| {};
    let error = continuation
        .from_hopf(hopf, &options, &mut observer)
        .unwrap_err();
    assert!(
        format!("{error}").contains("lie beyond the range"),
        "{error}"
    );
}

#[test]
fn t7_11_the_cycle_located_at_a_hopf_end_is_neutral() {
    let options = CycleOptions {
        min: -0.5,
        max: 0.5,
        initial_step: -0.01,
        max_step: 0.05,
        ..Default::default()
    };
    let mut observer = |_: &CyclePoint| {};
    let cycles = CycleContinuation {
        field: &HopfNormalForm as &dyn VectorField,
        parameters: vec![0.5, 1.0, -1.0],
        index: 0,
    }
    .from_orbit(&circle(0.5f64.sqrt(), 400), &options, &mut observer)
    .unwrap();
    let hb = cycles
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::HB)
        .unwrap();
    assert!(hb.point.parameter.abs() < 1e-6, "{:?}", hb.point.parameter);
    assert_eq!(hb.point.unstable, 0, "{:?}", hb.point.multipliers);
    assert!(hb.point.neutral >= 1 && !hb.point.stable);
}
