//! Steady states of the paper's model by Newton on the full nonlinear equations, against the
//! small-angle steady state (19), and the static stability factor S (20).

use slosh_model::{Model, find, trim};
use slosh_suite::Rng;

fn model() -> &'static dyn Model {
    find("slosh_vehicle").unwrap()
}

fn set(model: &dyn Model, p: &mut [f64], name: &str, value: f64) {
    p[model.info().parameter_index(name).unwrap()] = value;
}

fn get(model: &dyn Model, p: &[f64], name: &str) -> f64 {
    p[model.info().parameter_index(name).unwrap()]
}

fn state(model: &dyn Model, y: &[f64], name: &str) -> f64 {
    y[model.info().state_index(name).unwrap()]
}

/// The derived S of the spec, k̄ − ελβ/(1 − ε).
fn derived_s(model: &dyn Model, p: &[f64]) -> f64 {
    let info = model.info();
    let k = info.derived.iter().position(|d| d.name == "S").unwrap();
    model.derived_parameters(p).unwrap()[k]
}

#[test]
fn small_inputs_give_the_small_angle_steady_state_19() {
    let model = model();
    let mut rng = Rng::new(19);
    let mut worst = 0.0f64;
    for _ in 0..100 {
        let mut p = model.info().defaults();
        for (name, lo, hi) in [
            ("eps", 0.02, 0.6),
            ("beta", -1.0, 2.0),
            ("kbar", 1.0, 30.0),
            ("lambda", 1.0, 30.0),
            ("cz", 0.05, 1.0),
            ("cphi", 0.05, 1.0),
        ] {
            set(model, &mut p, name, rng.uniform(lo, hi));
        }
        let s = derived_s(model, &p);
        if s.abs() < 0.5 {
            continue; // near the instability the small-angle response is not small
        }
        let (fz, m) = (1e-6 * rng.uniform(-1.0, 1.0), 1e-6 * rng.uniform(-1.0, 1.0));
        set(model, &mut p, "Fz", fz);
        set(model, &mut p, "Mbar", m);
        let t = trim(model, &p, &[0.0; 6]).unwrap();
        let y = &t.state;
        let cz = get(model, &p, "cz");
        // Eq. (19), with h* read as the steady velocities; the axial force is at its trim (21).
        let errors = [
            (state(model, y, "z_dot") - fz / cz).abs() / (fz / cz).abs(),
            state(model, y, "x_dot").abs(),
            (state(model, y, "theta") - m / s).abs() / (m / s).abs(),
            (state(model, y, "phi") + m / s).abs() / (m / s).abs(),
            state(model, y, "theta_dot").abs() + state(model, y, "phi_dot").abs(),
        ];
        for e in errors {
            worst = worst.max(e);
            assert!(e < 1e-8, "{errors:?} at S = {s}");
        }
    }
    eprintln!("trim vs eq. (19) at inputs of 1e-6: worst relative difference {worst:.3e}");
}

#[test]
fn the_stiffness_determinant_is_the_factor_s_up_to_a_positive_factor() {
    let model = model();
    let mut rng = Rng::new(20);
    for _ in 0..100 {
        let mut p = model.info().defaults();
        for (name, lo, hi) in [
            ("eps", 0.0, 0.9),
            ("beta", -2.0, 3.0),
            ("kbar", 0.5, 40.0),
            ("lambda", 0.5, 40.0),
        ] {
            set(model, &mut p, name, rng.uniform(lo, hi));
        }
        let t = trim(model, &p, &[0.0; 6]).unwrap();
        assert!(t.state.iter().all(|x| x.abs() < 1e-14), "{:?}", t.state);
        let (eps, lambda, kbar, beta) = (
            get(model, &p, "eps"),
            get(model, &p, "lambda"),
            get(model, &p, "kbar"),
            get(model, &p, "beta"),
        );
        let s = kbar - eps * lambda * beta / (1.0 - eps);
        assert!((derived_s(model, &p) - s).abs() <= 1e-12 * (1.0 + s.abs()));
        // K over (θ, φ) from rows (14) and (15): [[ελ(1−β) + k̄(1−ε), ελ], [λ, λ]], so
        // det K = λ(1 − ε)S.
        let expected = lambda * (1.0 - eps) * s;
        assert!(
            (t.stiffness_determinant - expected).abs() <= 1e-11 * (1.0 + expected.abs()),
            "det K = {} vs λ(1−ε)S = {expected}",
            t.stiffness_determinant
        );
        assert_eq!(t.coordinates, [2, 3]);
    }
}

#[test]
fn a_large_moment_gives_a_nonlinear_trim_that_solves_the_full_equations() {
    let model = model();
    let mut p = model.info().defaults();
    set(model, &mut p, "eps", 0.1);
    set(model, &mut p, "Mbar", 2.0);
    let t = trim(model, &p, &[0.0; 6]).unwrap();
    let mut f = [0.0; 6];
    model.rhs(&t.state, &p, &mut f).unwrap();
    assert!(f.iter().all(|x| x.abs() < 1e-12), "{f:?}");
    let s = derived_s(model, &p);
    let theta = state(model, &t.state, "theta");
    // Far from the small-angle value M/S, but of its sign and with φ = −θ (the pendulum hangs
    // along the vehicle's acceleration).
    eprintln!("M = 2: theta* = {theta}, small-angle M/S = {}", 2.0 / s);
    assert!(theta > 0.0 && (theta - 2.0 / s).abs() > 1e-3);
    assert!((state(model, &t.state, "phi") + theta).abs() < 1e-12);
    assert!(trim(model, &p, &[0.0; 5]).is_err());
}

/// The state-space A and B at a non-trivial trim against central differences of the full
/// nonlinear right-hand side.
#[test]
fn the_linearization_matches_finite_differences_of_the_nonlinear_model() {
    let model = model();
    let mut p = model.info().defaults();
    set(model, &mut p, "eps", 0.15);
    set(model, &mut p, "Mbar", 1.0);
    set(model, &mut p, "Fz", 0.3);
    let t = trim(model, &p, &[0.0; 6]).unwrap();
    let ss = slosh_model::linearize(model, &p, &t.state).unwrap();
    let f = |y: &[f64], p: &[f64]| {
        let mut out = [0.0; 6];
        model.rhs(y, p, &mut out).unwrap();
        out
    };
    let mut worst = 0.0f64;
    for j in 0..6 {
        let h = 1e-6;
        let (mut yp, mut ym) = (t.state.clone(), t.state.clone());
        yp[j] += h;
        ym[j] -= h;
        let (fp, fm) = (f(&yp, &p), f(&ym, &p));
        for i in 0..6 {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            let e = (ss.a[(i, j)] - fd).abs() / (1.0 + fd.abs());
            worst = worst.max(e);
            assert!(e < 1e-7, "A[{i}][{j}] = {} vs {fd}", ss.a[(i, j)]);
        }
    }
    for j in 0..p.len() {
        let h = 1e-6 * (1.0 + p[j].abs());
        let (mut pp, mut pm) = (p.clone(), p.clone());
        pp[j] += h;
        pm[j] -= h;
        let (fp, fm) = (f(&t.state, &pp), f(&t.state, &pm));
        for i in 0..6 {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            let e = (ss.b[(i, j)] - fd).abs() / (1.0 + fd.abs());
            worst = worst.max(e);
            assert!(e < 1e-7, "B[{i}][{j}] = {} vs {fd}", ss.b[(i, j)]);
        }
    }
    eprintln!("linearization at a non-trivial trim vs central differences: worst {worst:.2e}");
}

/// The second-order linearized matrices at the trim (21) equal eqs. (22)–(25) re-typed by hand,
/// in the coordinates (z, x, θ, φ).
#[test]
fn second_order_matrices_are_equations_22_to_25() {
    let model = model();
    let mut rng = Rng::new(22);
    for _ in 0..100 {
        let mut p = model.info().defaults();
        for (name, lo, hi) in [
            ("eps", 0.0, 0.9),
            ("rho", 0.3, 3.0),
            ("beta", -2.0, 3.0),
            ("kbar", 0.5, 40.0),
            ("lambda", 0.0, 40.0),
            ("cz", 0.0, 2.0),
            ("cx", 0.0, 2.0),
            ("ctheta", 0.0, 2.0),
            ("cphi", 0.0, 2.0),
        ] {
            set(model, &mut p, name, rng.uniform(lo, hi));
        }
        let g = |n: &str| get(model, &p, n);
        let (e, r, b, k, l) = (g("eps"), g("rho"), g("beta"), g("kbar"), g("lambda"));
        let (cz, cx, ct, cp) = (g("cz"), g("cx"), g("ctheta"), g("cphi"));
        let b1 = 1.0 - b;
        let mass = [
            [1.0, 0.0, e * b1, e],
            [0.0, 1.0, 0.0, 0.0],
            [e * b1, 0.0, r * r * (1.0 - e) + e * b1 * b1, e * b1],
            [1.0, 0.0, b1, 1.0],
        ];
        let damping = [
            [cz * (1.0 - e), 0.0, 0.0, 0.0],
            [0.0, cx * (1.0 - e), 0.0, 0.0],
            [0.0, 0.0, ct * (1.0 - e), e * cp],
            [0.0, 0.0, 0.0, cp],
        ];
        let stiffness = [
            [0.0; 4],
            [0.0; 4],
            [0.0, 0.0, e * l * b1 + k * (1.0 - e), e * l],
            [0.0, 0.0, l, l],
        ];
        let s = slosh_model::second_order(model, &p, &[0.0; 6]).unwrap();
        for (ours, printed, what) in [
            (&s.mass, &mass, "M"),
            (&s.damping, &damping, "C"),
            (&s.stiffness, &stiffness, "K"),
        ] {
            for i in 0..4 {
                for j in 0..4 {
                    assert!(
                        (ours[(i, j)] - printed[i][j]).abs() < 1e-12 * (1.0 + printed[i][j].abs()),
                        "{what}[{i}][{j}] = {} vs {}",
                        ours[(i, j)],
                        printed[i][j]
                    );
                }
            }
        }
        // Inputs: F̄_z(1 − ε) in (22), M̄(1 − ε) in (24).
        let (fz, mbar) = (
            model.info().parameter_index("Fz").unwrap(),
            model.info().parameter_index("Mbar").unwrap(),
        );
        let input = |i: usize, j: usize| s.input[(i, j)];
        assert!((input(0, fz) - (1.0 - e)).abs() < 1e-12);
        assert!((input(2, mbar) - (1.0 - e)).abs() < 1e-12);
        for i in [1, 2, 3] {
            assert!(input(i, fz).abs() < 1e-12);
        }
        for i in [0, 1, 3] {
            assert!(input(i, mbar).abs() < 1e-12);
        }
    }
}
