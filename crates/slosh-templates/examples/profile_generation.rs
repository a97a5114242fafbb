fn main() {
    let n: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    let text = slosh_templates::slosh_modes(n);
    for _ in 0..3 {
        let t = std::time::Instant::now();
        let spec = lagrange_derive::spec::parse_spec("x", "x", &text).unwrap();
        let t1 = t.elapsed();
        let eqs = lagrange_derive::mechanics::derive_all(&spec).unwrap();
        let t2 = t.elapsed();
        let mut sizes = Vec::new();
        for e in &eqs { sizes.push(lagrange_derive::codegen::functions_source(e).len()); }
        let t3 = t.elapsed();
        for e in &eqs { let _ = lagrange_derive::codegen::equations_text(e); }
        let t4 = t.elapsed();
        println!("parse {:?} derive {:?} emit {:?} text {:?} nodes {:?}", t1, t2-t1, t3-t2, t4-t3, eqs.iter().map(|e| e.graph.len()).collect::<Vec<_>>());
    }
}
