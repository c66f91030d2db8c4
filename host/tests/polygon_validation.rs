//! Polygon validation of large drawings (issue 15.7): the sweep that checks
//! edge crossings above `PAIRWISE_EDGES` edges agrees with the pairwise
//! test, and a drawing of 200,000 points is validated, not left to an
//! O(n²) scan of 2·10^10 segment pairs.

use fixel_host::geom::{P2, PolygonError, validate_polygon, validate_swept};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

fn circle(n: usize, c: P2, r: f64) -> Vec<P2> {
    (0..n)
        .map(|k| {
            let t = TAU * k as f64 / n as f64;
            [c[0] + r * t.cos(), c[1] + r * t.sin()]
        })
        .collect()
}

/// Random star-shaped rings (valid), some with two vertices swapped (most
/// then cross themselves), some holes pushed across the outline: the sweep
/// and the pairwise test accept exactly the same ones.
#[test]
fn the_sweep_agrees_with_the_pairwise_test() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let (mut bad, mut good) = (0, 0);
    for _ in 0..2000 {
        let n = rng.random_range(3..40);
        let mut outer: Vec<P2> = (0..n)
            .map(|k| {
                let t = TAU * (k as f64 + rng.random_range(0.0..0.9)) / n as f64;
                let r = rng.random_range(5.0..10.0);
                [r * t.cos(), r * t.sin()]
            })
            .collect();
        if rng.random_bool(0.3) {
            let (i, j) = (rng.random_range(0..n), rng.random_range(0..n));
            outer.swap(i, j);
        }
        let mut holes = Vec::new();
        if rng.random_bool(0.5) {
            let c = [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)];
            holes.push(circle(
                rng.random_range(3..12),
                c,
                rng.random_range(0.5..4.5),
            ));
        }
        let a = validate_polygon(&outer, &holes);
        let b = validate_swept(&outer, &holes);
        assert_eq!(a.is_ok(), b.is_ok(), "{outer:?} {holes:?}: {a:?} vs {b:?}");
        if a.is_ok() { good += 1 } else { bad += 1 }
    }
    assert!(good > 500 && bad > 300, "{good} valid, {bad} invalid");
}

/// 200,000 points in the outline and a 1,000-point hole: valid, checked
/// through `validate_polygon` (which takes the sweep at this size); one
/// point pulled across the circle is named as the crossing it makes.
#[test]
fn a_large_drawing_is_validated_by_the_sweep() {
    let mut outer = circle(200_000, [0.0, 0.0], 100.0);
    let holes = vec![circle(1000, [10.0, 5.0], 20.0)];
    validate_polygon(&outer, &holes).unwrap();
    // vertex 0 moved to the far side: edges 199999→0 and 0→1 cross many others
    outer[0] = [-150.0, 0.0];
    match validate_polygon(&outer, &holes) {
        Err(PolygonError::SelfIntersecting { ring, .. }) => assert_eq!(ring, "outer"),
        Err(PolygonError::HoleCrosses { .. }) => {}
        r => panic!("{r:?}"),
    }
    // a hole across the outline
    let outer = circle(200_000, [0.0, 0.0], 100.0);
    let holes = vec![circle(1000, [95.0, 0.0], 20.0)];
    match validate_polygon(&outer, &holes) {
        Err(PolygonError::HoleCrosses { hole, other }) => {
            assert_eq!((hole.as_str(), other.as_str()), ("holes[0]", "outer"))
        }
        r => panic!("{r:?}"),
    }
}
