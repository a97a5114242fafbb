//! A spec read at run time (`slosh_model::RuntimeModel`, tapes of the simplified equations)
//! against the same spec compiled into the registry: the same numbers for f, ∂f/∂y, ∂f/∂p,
//! energies and forces at random points of every registered model.

use nalgebra::DMatrix;
use slosh_model::{Model, RuntimeModel, models};
use slosh_suite::{Rng, random_parameters};

#[test]
fn a_spec_read_at_run_time_gives_the_compiled_numbers() {
    for &compiled in models() {
        let info = compiled.info();
        if info.name != info.spec {
            continue; // the runtime path reads a spec's default model
        }
        let runtime = RuntimeModel::from_text(info.spec_file, info.spec, info.spec_text)
            .unwrap_or_else(|e| panic!("{e}"));
        let (ny, np) = (info.ny(), info.np());
        let mut rng = Rng::new(5);
        let mut worst = 0.0f64;
        for _ in 0..50 {
            let p = random_parameters(compiled, &mut rng);
            let y: Vec<f64> = (0..ny).map(|_| rng.uniform(-1.5, 1.5)).collect();
            let mut results = Vec::new();
            for model in [compiled, &runtime as &dyn Model] {
                let mut f = vec![0.0; ny];
                let mut jy = DMatrix::zeros(ny, ny);
                let mut jp = DMatrix::zeros(ny, np);
                model
                    .jacobians(&y, &p, &mut f, &mut jy, Some(&mut jp))
                    .unwrap();
                let (q, v) = info.split_state(&y);
                let e = model.energies(&q, &v, &p).unwrap();
                let mut all = f;
                all.extend(jy.iter());
                all.extend(jp.iter());
                all.extend(model.generalized_forces(&q, &v, &p).unwrap());
                all.extend([e.total]);
                results.push(all);
            }
            for (a, b) in results[0].iter().zip(&results[1]) {
                worst = worst.max((a - b).abs() / (1.0 + a.abs()));
            }
        }
        assert!(
            worst < 1e-13,
            "{}: relative difference {worst:e}",
            info.name
        );
    }
}
