//! Dimensional input converted to the paper's non-dimensional parameters by the spec's
//! [from_base]: the defaults agree, and the two models have the same eigenvalues (time keeps
//! its unit in the non-dimensionalization).

use nalgebra::{Complex, DMatrix};
use slosh_model::{Model, find};
use slosh_suite::Rng;

fn eigenvalues(model: &dyn Model, p: &[f64]) -> Vec<Complex<f64>> {
    let n = model.info().ny();
    let mut f = vec![0.0; n];
    let mut j = DMatrix::zeros(n, n);
    model
        .jacobians(&vec![0.0; n], p, &mut f, &mut j, None)
        .unwrap();
    assert!(f.iter().all(|x| x.abs() < 1e-9), "not at the trim: {f:?}");
    let mut e: Vec<Complex<f64>> = bifurcation::eigenvalues(&j).unwrap().eigenvalues;
    e.sort_by(|a, b| (a.re, a.im).partial_cmp(&(b.re, b.im)).unwrap());
    e
}

#[test]
fn dimensional_input_gives_the_paper_s_parameters_and_the_same_dynamics() {
    let paper = find("slosh_vehicle").unwrap();
    let base = find(paper.info().base).unwrap();
    assert_eq!(base.info().name, "slosh_vehicle.dimensional");
    // The dimensional defaults are the paper's baseline.
    let converted = paper
        .parameters_from_base(&base.info().defaults())
        .unwrap()
        .unwrap();
    for (pi, (a, b)) in paper
        .info()
        .parameters
        .iter()
        .zip(converted.iter().zip(paper.info().defaults()))
    {
        assert!(
            (a - b).abs() < 1e-12 * (1.0 + b.abs()),
            "{}: {a} vs {b}",
            pi.name
        );
    }
    assert!(base.parameters_from_base(&base.info().defaults()).is_none());
    // Random vehicles, with the axial force at the trim (m0 + m)g of eq. (21).
    let info = base.info();
    let index = |n: &str| info.parameter_index(n).unwrap();
    let mut rng = Rng::new(9);
    let mut worst = 0.0f64;
    for _ in 0..100 {
        let mut d = info.defaults();
        for (name, lo, hi) in [
            ("m0", 100.0, 2000.0),
            ("m", 10.0, 1000.0),
            ("R", 0.2, 2.0),
            ("l", 0.1, 2.0),
            ("b", -1.0, 2.0),
            ("k", 100.0, 1e4),
            ("g", 1.0, 20.0),
            ("c_z", 1.0, 200.0),
            ("c_x", 1.0, 200.0),
            ("c_theta", 1.0, 50.0),
            ("c_phi", 1.0, 20.0),
        ] {
            d[index(name)] = rng.uniform(lo, hi);
        }
        d[index("F_x")] = (d[index("m0")] + d[index("m")]) * d[index("g")];
        let p = paper.parameters_from_base(&d).unwrap().unwrap();
        paper.info().check_parameters(&p).unwrap();
        let (ours, theirs) = (eigenvalues(base, &d), eigenvalues(paper, &p));
        for (a, b) in ours.iter().zip(&theirs) {
            let e = (a - b).norm() / (1.0 + b.norm());
            worst = worst.max(e);
            assert!(e < 1e-10, "{ours:?} vs {theirs:?}");
        }
    }
    eprintln!("dimensional vs converted non-dimensional eigenvalues: worst {worst:.2e}");
}
