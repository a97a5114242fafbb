//! Power balance of every registered model: along the motion, the rate of change of the
//! energy (the Jacobi integral, T + V for these natural systems) equals the power of the
//! generalized forces, dE/dt = Σ Q_i q̇_i, pointwise. The derivative is a finite difference
//! of `energies().total` along (q + h q̇, q̇ + h q̈) in full coordinates, ignorable
//! positions included.

use slosh_model::{Model, find, models};
use slosh_suite::{Rng, Worst, derivative4, random_parameters, residual_and_scale};

/// Points per model.
const POINTS: usize = 100;
/// Time step of the finite difference of the energy.
const STEP: f64 = 1e-4;
/// Agreement required, relative to |dT/dt| + |dV/dt| + Σ |Q_i q̇_i|.
const TOLERANCE: f64 = 1e-7;

/// Full coordinates: ignorable positions in [-5, 5], the others in [-1.5, 1.5]; velocities
/// in [-2, 2].
fn random_configuration(model: &dyn Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let info = model.info();
    let q = info
        .coordinates
        .iter()
        .map(|c| {
            if c.ignorable {
                rng.uniform(-5.0, 5.0)
            } else {
                rng.uniform(-1.5, 1.5)
            }
        })
        .collect();
    let v = rng.vector(info.nq(), -2.0, 2.0);
    (q, v)
}

/// The power balance at one point.
struct Balance {
    /// dE/dt by finite differences.
    energy_rate: f64,
    /// Σ Q_i q̇_i.
    power: f64,
    /// |dT/dt| + |dV/dt| (or |dE/dt| without T and V) + Σ |Q_i q̇_i|.
    scale: f64,
}

fn balance(model: &dyn Model, q: &[f64], v: &[f64], p: &[f64]) -> Balance {
    let name = model.info().name;
    let a = model
        .accelerations(q, v, p)
        .unwrap_or_else(|e| panic!("{name}: accelerations at q={q:?} v={v:?}: {e}"));
    let along = |h: f64| {
        let qh: Vec<f64> = q.iter().zip(v).map(|(q, v)| q + h * v).collect();
        let vh: Vec<f64> = v.iter().zip(&a).map(|(v, a)| v + h * a).collect();
        model.energies(&qh, &vh, p).unwrap()
    };
    let energy_rate = derivative4(&mut |h| along(h).total, STEP);
    let kinetic_rate = derivative4(&mut |h| along(h).kinetic, STEP);
    let potential_rate = derivative4(&mut |h| along(h).potential, STEP);
    let forces = model.generalized_forces(q, v, p).unwrap();
    let terms: Vec<f64> = forces.iter().zip(v).map(|(f, v)| f * v).collect();
    let (power, power_size) = residual_and_scale(&terms);
    let energy_size = if kinetic_rate.is_finite() && potential_rate.is_finite() {
        kinetic_rate.abs() + potential_rate.abs()
    } else {
        energy_rate.abs()
    };
    Balance {
        energy_rate,
        power,
        scale: energy_size + power_size,
    }
}

#[test]
fn energy_rate_equals_power_of_generalized_forces_for_every_model() {
    assert!(!models().is_empty(), "no models registered");
    for (m, model) in models().iter().enumerate() {
        let model = *model;
        let name = model.info().name;
        let mut rng = Rng::new(0xE4E6_0000 + m as u64);
        let mut worst = Worst::default();
        let mut total_vs_sum = Worst::default();
        for point in 0..POINTS {
            let p = random_parameters(model, &mut rng);
            let (q, v) = random_configuration(model, &mut rng);
            let b = balance(model, &q, &v, &p);
            worst.check((b.energy_rate - b.power).abs() / b.scale, TOLERANCE, || {
                format!(
                    "point {point}: dE/dt = {:e}, Σ Q q̇ = {:e} (scale {:e}), q={q:?} v={v:?} p={p:?}",
                    b.energy_rate, b.power, b.scale
                )
            });
            // For a natural system the Jacobi integral is T + V.
            let e = model.energies(&q, &v, &p).unwrap();
            if e.kinetic.is_finite() && e.potential.is_finite() {
                let size = e.kinetic.abs() + e.potential.abs();
                let error = (e.total - e.kinetic - e.potential).abs() / size.max(1e-300);
                total_vs_sum.check(error, 1e-12, || {
                    format!("point {point}: {e:?}, q={q:?} v={v:?} p={p:?}")
                });
            }
        }
        worst.finish(&format!("{name}: dE/dt vs Σ Q q̇"));
        total_vs_sum.finish(&format!("{name}: Jacobi integral vs T + V"));
    }
}

/// Dimensional parameters near the defaults with every damping, force and moment zero
/// (F_x too: it is a force, while gravity stays in V).
fn conservative_parameters(model: &dyn Model, rng: &mut Rng) -> Vec<f64> {
    let info = model.info();
    let mut p = random_parameters(model, rng);
    for name in ["c_z", "c_x", "c_theta", "c_phi", "F_z", "F_x", "M"] {
        p[info.parameter_index(name).unwrap()] = 0.0;
    }
    info.check_parameters(&p).unwrap();
    p
}

#[test]
fn energy_is_conserved_without_damping_and_forces() {
    let model = find("slosh_vehicle.dimensional").unwrap();
    let mut rng = Rng::new(0xC0_5E4E);
    let mut worst = Worst::default();
    for point in 0..POINTS {
        let p = conservative_parameters(model, &mut rng);
        let (q, v) = random_configuration(model, &mut rng);
        let forces = model.generalized_forces(&q, &v, &p).unwrap();
        assert!(
            forces.iter().all(|&f| f == 0.0),
            "generalized forces {forces:?} with no damping or force, p={p:?}"
        );
        let b = balance(model, &q, &v, &p);
        // The check is only meaningful if T and V do exchange energy here.
        assert!(b.scale > 1.0, "degenerate point: scale {:e}", b.scale);
        worst.check(b.energy_rate.abs() / b.scale, TOLERANCE, || {
            format!(
                "point {point}: dE/dt = {:e} (scale {:e}), q={q:?} v={v:?} p={p:?}",
                b.energy_rate, b.scale
            )
        });
    }
    worst.finish("slosh_vehicle.dimensional: dE/dt = 0 without damping and forces");
}

#[test]
fn energy_drift_along_a_conservative_trajectory() {
    // End to end: integrate the full coordinates (the vehicle falls freely, the pendulum
    // and the pitch oscillate) with classical RK4 and watch E = T + V.
    let model = find("slosh_vehicle.dimensional").unwrap();
    let mut rng = Rng::new(0xD21F7);
    let nq = model.info().nq();
    for run in 0..5 {
        let p = conservative_parameters(model, &mut rng);
        let (q0, v0) = random_configuration(model, &mut rng);
        let mut y: Vec<f64> = q0.iter().chain(&v0).copied().collect();
        let deriv = |y: &[f64]| -> Vec<f64> {
            let a = model.accelerations(&y[..nq], &y[nq..], &p).unwrap();
            y[nq..].iter().copied().chain(a).collect()
        };
        let energy = |y: &[f64]| model.energies(&y[..nq], &y[nq..], &p).unwrap();
        let e0 = energy(&y);
        let dt = 1e-3;
        let mut size = e0.kinetic.abs() + e0.potential.abs();
        let mut drift: f64 = 0.0;
        for _ in 0..1000 {
            let k1 = deriv(&y);
            let y2: Vec<f64> = y.iter().zip(&k1).map(|(y, k)| y + 0.5 * dt * k).collect();
            let k2 = deriv(&y2);
            let y3: Vec<f64> = y.iter().zip(&k2).map(|(y, k)| y + 0.5 * dt * k).collect();
            let k3 = deriv(&y3);
            let y4: Vec<f64> = y.iter().zip(&k3).map(|(y, k)| y + dt * k).collect();
            let k4 = deriv(&y4);
            for i in 0..y.len() {
                y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            let e = energy(&y);
            size = size.max(e.kinetic.abs() + e.potential.abs());
            drift = drift.max((e.total - e0.total).abs());
        }
        assert!(
            drift / size < 1e-8,
            "run {run}: energy drift {drift:e} over 1 s (size {size:e}), p={p:?} q0={q0:?} v0={v0:?}"
        );
        println!("run {run}: relative energy drift {:e}", drift / size);
    }
}
