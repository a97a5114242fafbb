//! Stability maps of the paper's model: unstable exactly where S < 0 (eq. 20), and a sharded
//! sweep equals the whole one.

use slosh_model::find;
use slosh_model::sweep::{Axis, grid_size, shard_range, sweep};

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
    let whole = sweep(model, &p, &axes, &[0.0; 6], 0..size);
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
        joined.extend(sweep(
            model,
            &p,
            &axes,
            &[0.0; 6],
            shard_range(size, shard, 3),
        ));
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
    slosh_model::sweep::sweep_in_chunks::<()>(
        model,
        &info.defaults(),
        &axes,
        &[0.0; 6],
        0..grid_size(&axes),
        &|| {},
        &mut |chunk| {
            largest = largest.max(chunk.len());
            for p in chunk {
                assert_eq!(p.index, next);
                next += 1;
            }
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(next, grid_size(&axes));
    assert_eq!(largest, slosh_model::sweep::CHUNK);
}
