//! The exact Jacobians of every registered model against finite differences of its
//! right-hand side. New specs are covered automatically through `slosh_model::models()`.

use nalgebra::DMatrix;
use slosh_model::{Model, models};
use slosh_suite::{Rng, Worst, derivative, random_parameters};

/// Points per model.
const POINTS: usize = 40;
/// Relative finite-difference step (times max(1, |x|)).
const STEP: f64 = 1e-6;
/// Agreement required, relative to max(1, |entry|).
const TOLERANCE: f64 = 1e-6;

/// A random state: positions in [-1.5, 1.5], velocities in [-2, 2].
fn random_state(model: &dyn Model, rng: &mut Rng) -> Vec<f64> {
    let info = model.info();
    let mut y = vec![0.0; info.ny()];
    for (position, velocity) in info.state_layout() {
        if let Some(k) = position {
            y[k] = rng.uniform(-1.5, 1.5);
        }
        y[velocity] = rng.uniform(-2.0, 2.0);
    }
    y
}

fn rhs(model: &dyn Model, y: &[f64], p: &[f64]) -> Vec<f64> {
    let mut f = vec![0.0; y.len()];
    model
        .rhs(y, p, &mut f)
        .unwrap_or_else(|e| panic!("{}: rhs at y={y:?} p={p:?}: {e}", model.info().name));
    f
}

fn check_model(model: &dyn Model, seed: u64) {
    let info = model.info();
    let (ny, np) = (info.ny(), info.np());
    let mut rng = Rng::new(seed);
    let mut worst = Worst::default();
    for point in 0..POINTS {
        let p = random_parameters(model, &mut rng);
        let y = random_state(model, &mut rng);
        let mut f = vec![0.0; ny];
        let mut jy = DMatrix::zeros(ny, ny);
        let mut jp = DMatrix::zeros(ny, np);
        model
            .jacobians(&y, &p, &mut f, &mut jy, Some(&mut jp))
            .unwrap_or_else(|e| panic!("{}: jacobians at y={y:?} p={p:?}: {e}", info.name));
        let context = || format!("point {point}: y={y:?} p={p:?}");

        // f from jacobians() is rhs().
        let f_rhs = rhs(model, &y, &p);
        for k in 0..ny {
            let error = (f[k] - f_rhs[k]).abs() / f_rhs[k].abs().max(1.0);
            worst.check(error, 1e-13, || {
                format!(
                    "f[{}] from jacobians {:e} != rhs {:e} ({})",
                    info.state_names[k],
                    f[k],
                    f_rhs[k],
                    context()
                )
            });
        }

        // d f / d y.
        for col in 0..ny {
            let h = STEP * y[col].abs().max(1.0);
            let fd = derivative(
                &mut |x| {
                    let mut yy = y.clone();
                    yy[col] = x;
                    rhs(model, &yy, &p)
                },
                y[col],
                h,
                &|_| true,
            );
            for row in 0..ny {
                let exact = jy[(row, col)];
                let error = (exact - fd[row]).abs() / exact.abs().max(1.0);
                worst.check(error, TOLERANCE, || {
                    format!(
                        "d {}' / d {} = {exact:e}, finite difference {:e} ({})",
                        info.state_names[row],
                        info.state_names[col],
                        fd[row],
                        context()
                    )
                });
            }
        }

        // d f / d p, one-sided at the edge of a parameter's range.
        for (col, pi) in info.parameters.iter().enumerate() {
            let h = STEP * p[col].abs().max(1.0);
            let range = slosh_suite::Interval::from(pi);
            let fd = derivative(
                &mut |x| {
                    let mut pp = p.clone();
                    pp[col] = x;
                    rhs(model, &y, &pp)
                },
                p[col],
                h,
                &|x| range.allows(x),
            );
            for row in 0..ny {
                let exact = jp[(row, col)];
                let error = (exact - fd[row]).abs() / exact.abs().max(1.0);
                worst.check(error, TOLERANCE, || {
                    format!(
                        "d {}' / d {} = {exact:e}, finite difference {:e} ({})",
                        info.state_names[row],
                        pi.name,
                        fd[row],
                        context()
                    )
                });
            }
        }
    }
    worst.finish(&format!("{}: jacobians vs finite differences", info.name));
}

#[test]
fn jacobians_match_finite_differences_for_every_model() {
    assert!(!models().is_empty(), "no models registered");
    for (i, model) in models().iter().enumerate() {
        check_model(*model, 0x1AC0_B1A5 + i as u64);
    }
}

#[test]
fn finite_difference_check_can_fail() {
    // The comparison must notice a wrong Jacobian: perturb one entry of a correct one and
    // check that it no longer matches the finite differences.
    let model = slosh_model::find("slosh_vehicle").unwrap();
    let mut rng = Rng::new(99);
    let p = random_parameters(model, &mut rng);
    let y = random_state(model, &mut rng);
    let (ny, np) = (model.info().ny(), model.info().np());
    let mut f = vec![0.0; ny];
    let mut jy = DMatrix::zeros(ny, ny);
    let mut jp = DMatrix::zeros(ny, np);
    model
        .jacobians(&y, &p, &mut f, &mut jy, Some(&mut jp))
        .unwrap();
    let col = 2; // theta
    let h = STEP * y[col].abs().max(1.0);
    let fd = derivative(
        &mut |x| {
            let mut yy = y.clone();
            yy[col] = x;
            rhs(model, &yy, &p)
        },
        y[col],
        h,
        &|_| true,
    );
    let row = 3; // theta_dot'
    let exact = jy[(row, col)];
    let good = (exact - fd[row]).abs() / exact.abs().max(1.0);
    let bad = (exact * (1.0 + 1e-4) + 1e-4 - fd[row]).abs() / exact.abs().max(1.0);
    assert!(good <= TOLERANCE, "correct entry rejected: {good:e}");
    assert!(bad > TOLERANCE, "perturbed entry accepted: {bad:e}");
}
