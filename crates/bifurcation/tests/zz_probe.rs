mod systems;
use bifurcation::*;
use systems::*;
#[test]
fn probe() {
    let f = Lorenz::new();
    let c = EquilibriumContinuation { field: &f, parameters: vec![10.0, 0.0, 8.0/3.0], index: 1 };
    let o = ContinuationOptions { initial_step: 0.25, max_step: 0.25, min: -1.0, max: 3.0, ..Default::default() };
    let b = c.run(&[0.0;3], &o).unwrap();
    for p in &b.points { eprintln!("{:?} {}", p.state, p.parameter); }
    for s in &b.special_points { eprintln!("{:?} {} {:?}", s.kind, s.point.parameter, s.tangent); }
}
