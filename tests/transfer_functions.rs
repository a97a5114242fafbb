//! The linearized model (22)–(25) and the transfer functions (26)–(29) of the paper, computed
//! from the generated Jacobians and compared coefficient by coefficient with the printed
//! polynomials, re-typed by hand below (with the corrections documented in
//! `docs/paper-notes.md`).

use nalgebra::{Complex, Matrix3, Vector3};
use slosh_model::paper::{Parameters, transfer_functions_as_printed, transfer_functions_corrected};
use slosh_model::{Model, TransferFunction, find, linearize};
use slosh_suite::Rng;

/// The parameters of eqs. (27)–(29).
type P = Parameters;

/// Eqs. (27)–(29) as printed (typed in `slosh_model::paper`): N_z, N_θ, D, highest power first.
fn printed(p: &P) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let printed = transfer_functions_as_printed(p);
    (printed.n_z, printed.n_theta, printed.d)
}

/// Eqs. (27)–(29) corrected (typed in `slosh_model::paper`, see `docs/paper-notes.md`): four
/// coefficients differ from print.
fn corrected(p: &P) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let corrected = transfer_functions_corrected(p);
    (corrected.n_z, corrected.n_theta, corrected.d)
}

/// G_z(s) and G_θ(s) straight from eqs. (22), (24), (25) as printed, Laplace-transformed in
/// (δḣ_z, δθ, δφ) and solved at one complex s.
fn from_linearized_equations(p: &P, s: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let P {
        eps,
        rho,
        beta,
        kbar,
        lambda,
        cz,
        ctheta,
        cphi,
    } = *p;
    let c = |x: f64| Complex::new(x, 0.0);
    let (e, b1) = (c(eps), c(1.0 - beta));
    let m = Matrix3::new(
        s + c(cz * (1.0 - eps)),
        e * s * s * b1,
        e * s * s,
        e * s * b1,
        s * s * c(rho * rho * (1.0 - eps) + eps * (1.0 - beta).powi(2))
            + c(ctheta * (1.0 - eps)) * s
            + c(eps * lambda * (1.0 - beta) + kbar * (1.0 - eps)),
        e * s * s * b1 + c(eps * cphi) * s + c(eps * lambda),
        s,
        s * s * b1 + c(lambda),
        s * s + c(cphi) * s + c(lambda),
    );
    let lu = m.lu();
    let z = lu
        .solve(&Vector3::new(c(1.0 - eps), c(0.0), c(0.0)))
        .unwrap();
    let t = lu
        .solve(&Vector3::new(c(0.0), c(1.0 - eps), c(0.0)))
        .unwrap();
    (z[0], t[1])
}

fn parameter(model: &dyn Model, name: &str) -> usize {
    model.info().parameter_index(name).unwrap()
}

/// G_z = δḣ_z/δF̄_z and G_θ = δθ/δM̄ of the reduced model at the trim (21), scaled so that D
/// has the leading coefficient ρ², as the paper writes them.
fn paper_transfer_functions(q: &P) -> (TransferFunction, TransferFunction, Vec<usize>) {
    let model = find("slosh_vehicle").unwrap();
    let info = model.info();
    let mut p = info.defaults();
    for (n, v) in [
        ("eps", q.eps),
        ("rho", q.rho),
        ("beta", q.beta),
        ("kbar", q.kbar),
        ("lambda", q.lambda),
        ("cz", q.cz),
        ("ctheta", q.ctheta),
        ("cphi", q.cphi),
    ] {
        p[parameter(model, n)] = v;
    }
    let reduced = linearize(model, &p, &[0.0; 6]).unwrap().reduced();
    let theta = info.state_index("theta").unwrap();
    let z_dot = info.state_index("z_dot").unwrap();
    let r2 = q.rho * q.rho;
    let gz = reduced
        .transfer_function(parameter(model, "Fz"), z_dot)
        .unwrap()
        .unwrap()
        .scaled(r2);
    let gt = reduced
        .transfer_function(parameter(model, "Mbar"), theta)
        .unwrap()
        .unwrap()
        .scaled(r2);
    (gz, gt, reduced.states)
}

fn random(rng: &mut Rng) -> P {
    P {
        eps: rng.uniform(0.02, 0.7),
        rho: rng.uniform(0.3, 3.0),
        beta: rng.uniform(-2.0, 3.0),
        kbar: rng.uniform(0.5, 40.0),
        lambda: rng.uniform(0.5, 40.0),
        cz: rng.uniform(0.01, 2.0),
        ctheta: rng.uniform(0.01, 2.0),
        cphi: rng.uniform(0.01, 2.0),
    }
}

/// Largest |a − b| over the coefficients, relative to the largest coefficient.
fn difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "degrees differ: {a:?} vs {b:?}");
    let scale = a.iter().chain(b).fold(0.0f64, |m, c| m.max(c.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn transfer_functions_match_the_corrected_equations_27_to_29() {
    let mut rng = Rng::new(0x5105_4a1e);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let q = random(&mut rng);
        let (gz, gt, states) = paper_transfer_functions(&q);
        // The axial velocity is exactly decoupled (eq. 23) and dropped.
        assert_eq!(states, [0, 2, 3, 4, 5]);
        let (nz, ntheta, d) = corrected(&q);
        for (ours, expected, what) in [
            (&gz.denominator, &d, "D"),
            (&gt.denominator, &d, "D"),
            (&gz.numerator, &nz, "N_z"),
            (&gt.numerator, &ntheta, "N_theta"),
        ] {
            let e = difference(ours, expected);
            worst = worst.max(e);
            // The coefficients come from eigenvalues and Markov parameters: sums that cancel
            // to ~1e-11 of the largest coefficient at the extremes of these ranges.
            assert!(e < 1e-10, "{what}: {ours:?} vs {expected:?}");
        }
        // The printed polynomials differ exactly in the four corrected coefficients.
        let (pz, ptheta, pd) = printed(&q);
        assert!(difference(&gt.numerator, &ptheta) < 1e-10);
        // ... which `paper::MISPRINTS` (the report's list) names by polynomial and power.
        let named = |polynomial: &str, degree: usize| -> Vec<usize> {
            slosh_model::paper::MISPRINTS
                .iter()
                .filter(|m| m.polynomial.starts_with(polynomial))
                .map(|m| degree - m.power)
                .collect()
        };
        assert_eq!(named("N_z", 4), [1, 2]);
        assert_eq!(named("D", 5), [2, 4]);
        for (ours, print, wrong) in [(&gz.numerator, &pz, [1, 2]), (&gz.denominator, &pd, [2, 4])] {
            for k in 0..ours.len() {
                let off = (ours[k] - print[k]).abs() > 1e-9 * ours[k].abs().max(1.0);
                assert_eq!(
                    off,
                    wrong.contains(&k),
                    "coefficient {k}: {ours:?} vs printed {print:?}"
                );
            }
        }
        // Against eqs. (22), (24), (25) directly, at points of the complex plane.
        for s in [
            Complex::new(0.3, 1.7),
            Complex::new(-0.8, 0.2),
            Complex::new(2.0, -3.0),
        ] {
            let (z, t) = from_linearized_equations(&q, s);
            for (ours, expected) in [(gz.evaluate(s), z), (gt.evaluate(s), t)] {
                let e = (ours - expected).norm() / expected.norm();
                worst = worst.max(e);
                assert!(
                    e < 1e-10,
                    "G({s}) = {ours} vs {expected} from eqs. (22)-(25)"
                );
            }
        }
    }
    eprintln!("transfer functions: worst relative difference {worst:.3e} over 200 parameter sets");
}

fn product(factors: &[&[f64]]) -> Vec<f64> {
    factors.iter().fold(vec![1.0], |acc, f| {
        let mut out = vec![0.0; acc.len() + f.len() - 1];
        for (i, a) in acc.iter().enumerate() {
            for (j, b) in f.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        out
    })
}

#[test]
fn limits_30_to_33_and_the_pole_at_the_origin_when_s_is_zero() {
    let mut rng = Rng::new(31);
    for _ in 0..50 {
        let q = random(&mut rng);
        let r2 = q.rho * q.rho;
        let pitch = [r2, q.ctheta, q.kbar];
        let slosh = [1.0, q.cphi, q.lambda];
        let heave = [1.0, q.cz];
        // ε = 0, eq. (30): everything factors into the decoupled modes.
        let (gz, gt, _) = paper_transfer_functions(&P { eps: 0.0, ..q });
        assert!(difference(&gz.denominator, &product(&[&pitch, &heave, &slosh])) < 1e-10);
        assert!(difference(&gz.numerator, &product(&[&pitch, &slosh])) < 1e-10);
        assert!(difference(&gt.numerator, &product(&[&heave, &slosh])) < 1e-10);
        // β = 0, eqs. (32)–(33): D = (ρ²s² + c_θ s + k̄) N_θ, so G_θ = 1/(ρ²s² + c_θ s + k̄).
        let (_, gt, _) = paper_transfer_functions(&P { beta: 0.0, ..q });
        assert!(difference(&gt.denominator, &product(&[&pitch, &gt.numerator])) < 1e-10);
        for s in [Complex::new(0.4, 1.1), Complex::new(-1.0, 0.3)] {
            let expected = Complex::new(1.0, 0.0) / (s * s * r2 + s * q.ctheta + q.kbar);
            assert!((gt.evaluate(s) - expected).norm() < 1e-10 * expected.norm());
        }
        // S = 0: k̄ = ελβ/(1 − ε); a factor s in N_z and D, not in N_θ.
        let kbar = q.eps * q.lambda * q.beta / (1.0 - q.eps);
        if kbar > 0.0 {
            let (gz, gt, _) = paper_transfer_functions(&P { kbar, ..q });
            let scale = |p: &[f64]| p.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            assert!(gz.denominator.last().unwrap().abs() < 1e-10 * scale(&gz.denominator));
            assert!(gz.numerator.last().unwrap().abs() < 1e-10 * scale(&gz.numerator));
            assert!(gt.numerator.last().unwrap().abs() > 1e-6 * scale(&gt.numerator));
        }
    }
}

#[test]
fn the_poles_are_the_eigenvalues_and_one_crosses_the_origin_at_the_critical_fraction() {
    let model = find("slosh_vehicle").unwrap();
    let info = model.info();
    let mut p = info.defaults();
    let eps = parameter(model, "eps");
    let critical = 10.0 / (10.0 + 19.6 * 1.5);
    for (value, unstable) in [(critical - 1e-9, 0), (critical + 1e-9, 1)] {
        p[eps] = value;
        let reduced = linearize(model, &p, &[0.0; 6]).unwrap().reduced();
        let g = reduced
            .transfer_function(parameter(model, "Mbar"), info.state_index("theta").unwrap())
            .unwrap()
            .unwrap();
        let mut poles = g.poles().unwrap();
        let mut eigenvalues = reduced.poles().unwrap();
        let key = |z: &Complex<f64>| (z.re, z.im);
        poles.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        eigenvalues.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        for (a, b) in poles.iter().zip(&eigenvalues) {
            assert!(
                (a - b).norm() < 1e-8 * (1.0 + b.norm()),
                "{poles:?} vs {eigenvalues:?}"
            );
        }
        assert_eq!(
            poles.iter().filter(|z| z.re > 0.0).count(),
            unstable,
            "{poles:?}"
        );
        // The crossing root is real and near the origin.
        let nearest = poles.iter().map(|z| z.norm()).fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-6, "{poles:?}");
    }
}

/// Figs. 6 and 7: the root loci of G_θ as ε or β goes from 0 to twice its baseline value. One
/// real pole crosses into the right half-plane at the origin, where S = 0.
#[test]
fn root_loci_of_figures_6_and_7_cross_at_s_equal_zero() {
    let model = find("slosh_vehicle").unwrap();
    let info = model.info();
    let p = info.defaults();
    let io = (parameter(model, "Mbar"), info.state_index("theta").unwrap());
    let (kbar, lambda, eps0, beta0) = (10.0, 19.6, 0.3, 1.5);
    for (name, top, critical) in [
        ("eps", 2.0 * eps0, kbar / (kbar + lambda * beta0)),
        ("beta", 2.0 * beta0, kbar * (1.0 - eps0) / (eps0 * lambda)),
    ] {
        let values: Vec<f64> = (0..=60).map(|k| top * k as f64 / 60.0).collect();
        let locus =
            slosh_model::root_locus(model, &p, parameter(model, name), &values, io, &[0.0; 6])
                .unwrap();
        assert_eq!(locus.poles.len(), values.len());
        assert!(locus.poles.iter().all(|poles| poles.len() == 5));
        assert!(locus.zeros.iter().all(|zeros| zeros.len() == 3));
        assert_eq!(locus.crossings.len(), 1, "{:?}", locus.crossings);
        let (value, pole) = locus.crossings[0];
        eprintln!(
            "{name}: crossing at {value} (S = 0 at {critical}, error {:.2e}), pole {pole}",
            (value - critical).abs()
        );
        assert!(
            (value - critical).abs() < 1e-10 * critical,
            "{value} vs {critical}"
        );
        assert!(pole.norm() < 1e-8, "{pole}");
        // The slosh pair is complex all along.
        for poles in &locus.poles {
            assert!(poles.iter().filter(|z| z.im.abs() > 1e-9).count() >= 2);
        }
    }
}
