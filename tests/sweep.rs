//! Stability maps of the paper's model: unstable exactly where S < 0 (eq. 20), and a sharded
//! sweep equals the whole one.

use slosh_model::find;
use slosh_model::sweep::{Axis, Measure, Sweep, grid_size, shard_range};

#[test]
fn the_stability_map_is_the_sign_of_s_and_shards_join_exactly() {
    let model = find("slosh_vehicle").unwrap();
    let info = model.info();
    let p = info.defaults();
    let (eps, beta) = (
        info.parameter_index("eps").unwrap(),
        info.parameter_index("beta").unwrap(),
    );
    let axes = [
        Axis {
            parameter: eps,
            from: 0.0,
            to: 0.9,
            points: 37,
        },
        Axis {
            parameter: beta,
            from: 0.0,
            to: 4.0,
            points: 41,
        },
    ];
    let size = grid_size(&axes);
    let map = Sweep {
        model,
        parameters: &p,
        axes: &axes,
        guess: &[0.0; 6],
        measure: Measure::Eigenvalues,
    };
    let whole = map.points(0..size);
    assert_eq!(whole.len(), 37 * 41);
    let mut checked = 0;
    for point in &whole {
        let (e, b) = (point.values[0], point.values[1]);
        let s = 10.0 - e * 19.6 * b / (1.0 - e);
        assert!(point.state.is_some(), "{point:?}");
        if s.abs() > 1e-6 {
            assert_eq!(
                point.classification.map(|c| c.unstable),
                Some(usize::from(s < 0.0)),
                "S = {s} at {point:?}"
            );
            assert_eq!(point.largest_real_part > 0.0, s < 0.0, "{point:?}");
            checked += 1;
        }
    }
    assert!(checked > 1000);
    let mut joined = Vec::new();
    for shard in [2, 0, 1] {
        joined.extend(map.points(shard_range(size, shard, 3)));
    }
    joined.sort_by_key(|q| q.index);
    assert_eq!(joined, whole);
}

#[test]
fn d8_shard_ranges_do_not_overflow() {
    // 10¹² points in 10⁸ shards: size × shard overflows 64 bits.
    let size = 1_000_000_000_000usize;
    assert_eq!(
        shard_range(size, 99_999_999, 100_000_000),
        999_999_990_000..1_000_000_000_000
    );
    let mut next = 0;
    for shard in 0..7 {
        let range = shard_range(size, shard, 7);
        assert_eq!(range.start, next);
        next = range.end;
    }
    assert_eq!(next, size);
}

#[test]
fn d20_a_sweep_hands_its_points_over_in_bounded_chunks() {
    // The whole map is never held: the points come in order, at most CHUNK at a time.
    let model = find("slosh_vehicle").unwrap();
    let info = model.info();
    let axes = [Axis {
        parameter: info.parameter_index("eps").unwrap(),
        from: 0.0,
        to: 0.9,
        points: 2 * slosh_model::sweep::CHUNK + 5,
    }];
    let mut next = 0;
    let mut largest = 0;
    let p = info.defaults();
    let map = Sweep {
        model,
        parameters: &p,
        axes: &axes,
        guess: &[0.0; 6],
        measure: Measure::Eigenvalues,
    };
    map.in_chunks::<()>(0..grid_size(&axes), &|| {}, &mut |chunk| {
        largest = largest.max(chunk.len());
        for p in chunk {
            assert_eq!(p.index, next);
            next += 1;
        }
        Ok(())
    })
    .unwrap();
    assert_eq!(next, grid_size(&axes));
    assert_eq!(largest, slosh_model::sweep::CHUNK);
}

#[test]
fn the_stability_alone_is_the_stability_the_eigenvalues_give() {
    // Over (ε, β) grids of the paper's model (damped, and undamped where every eigenvalue is
    // on the axis) and of the 4-mode vehicle: the classification by the Routh–Hurwitz
    // criterion, where it decides, is the one the eigenvalues give, point for point, and it
    // decides almost every point of the damped maps.
    for (name, set, eps, beta, decided_at_least) in [
        ("slosh_vehicle", vec![], "eps", "beta", 0.99),
        (
            "slosh_vehicle",
            vec![("cz", 0.0), ("cx", 0.0), ("ctheta", 0.0), ("cphi", 0.0)],
            "eps",
            "beta",
            0.0,
        ),
        ("slosh_vehicle_4modes", vec![], "eps1", "beta1", 0.99),
    ] {
        let model = find(name).unwrap();
        let info = model.info();
        let mut p = info.defaults();
        for (parameter, value) in set {
            p[info.parameter_index(parameter).unwrap()] = value;
        }
        let axes = [
            Axis {
                parameter: info.parameter_index(eps).unwrap(),
                from: 0.0,
                to: 0.9,
                points: 41,
            },
            Axis {
                parameter: info.parameter_index(beta).unwrap(),
                from: -2.0,
                to: 4.0,
                points: 43,
            },
        ];
        let size = grid_size(&axes);
        let guess = vec![0.0; info.ny()];
        let map = |measure| Sweep {
            model,
            parameters: &p,
            axes: &axes,
            guess: &guess,
            measure,
        };
        let with_eigenvalues = map(Measure::Eigenvalues).points(0..size);
        let alone = map(Measure::Stability).points(0..size);
        let mut kinds = std::collections::BTreeSet::new();
        for (a, b) in with_eigenvalues.iter().zip(&alone) {
            assert_eq!(a.state, b.state, "{name} {a:?}");
            assert_eq!(a.classification, b.classification, "{name} {a:?}");
            assert!(b.largest_real_part.is_nan());
            kinds.insert(format!("{:?}", a.classification.map(|c| c.stability)));
        }
        let decided = alone
            .iter()
            .filter_map(|q| {
                let y = q.state.as_ref()?;
                let mut parameters = p.clone();
                for (axis, v) in axes.iter().zip(&q.values) {
                    parameters[axis.parameter] = *v;
                }
                let (mut f, mut jy) = (
                    vec![0.0; y.len()],
                    nalgebra::DMatrix::zeros(y.len(), y.len()),
                );
                model
                    .jacobians(y, &parameters, &mut f, &mut jy, None)
                    .ok()?;
                bifurcation::stability::without_eigenvalues(&jy)
            })
            .count();
        assert!(
            decided as f64 >= decided_at_least * size as f64,
            "{name}: {decided} of {size} decided without eigenvalues ({kinds:?})"
        );
        assert!(
            kinds.len() >= 2 || decided_at_least == 0.0,
            "{name}: {kinds:?}"
        );
    }
}
