//! Friction-grasp epsilon benchmarks (plain timing harness).
//!
//! `cargo bench -p fixel-host --bench epsilon` times the host's hull
//! epsilon (`rigid::hull::epsilon`) per grasp on seeded random grasps of a
//! unit sphere: 4 Coulomb contacts × 8 edges (32 wrenches), 3 soft fingers
//! × 8 edges (30), 25 contacts × 4 edges (100), 300 random 6-D wrenches and
//! 125 contacts × 8 edges (1,000). On the first two, fixel-core's facet
//! enumeration (what the host used before) is timed in the same rounds,
//! alternated, and the ratio printed; the results must agree to 1e-12.
//! scipy's qhull on the same kinds of grasp: `bench/closure_vs_scipy.py
//! --kind friction`.

#[path = "../tests/support/mod.rs"]
mod support;

use fixel_core::{ContactModel, Wrenches};
use fixel_host::rigid::hull;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

const FACETS: usize = 1 << 22;

/// A named family of wrench sets, and whether the enumeration is timed too.
type Kind = (&'static str, Vec<Vec<[f64; 6]>>, bool);

fn grasp(rng: &mut ChaCha8Rng, k: usize, model: ContactModel<f64>) -> Vec<[f64; 6]> {
    let cs = support::sphere_contacts(rng, k);
    let g = Wrenches::<f64, 1024>::from_spatial(&cs, model, Default::default()).unwrap();
    g.columns().to_vec()
}

/// Seconds per call of `f` over `sets`.
fn per_set(sets: &[Vec<[f64; 6]>], f: &mut dyn FnMut(&[[f64; 6]]) -> f64) -> (f64, f64) {
    let t = Instant::now();
    let mut s = 0.0;
    for w in sets {
        s += f(w);
    }
    (t.elapsed().as_secs_f64() / sets.len() as f64, s)
}

fn enumeration(w: &[[f64; 6]]) -> f64 {
    let rows: Vec<&[f64]> = w.iter().map(|x| &x[..]).collect();
    let g = Wrenches::<f64, 64>::from_raw(&rows).unwrap();
    fixel_core::epsilon(&g, u64::MAX).unwrap().value
}

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let coulomb = |edges| ContactModel::Coulomb { mu: 0.5, edges };
    let soft = ContactModel::SoftFinger {
        mu: 0.5,
        edges: 8,
        torsion: 0.05,
    };
    let kinds: Vec<Kind> = vec![
        (
            "4 contacts x 8 edges (32)",
            (0..24).map(|_| grasp(&mut rng, 4, coulomb(8))).collect(),
            true,
        ),
        (
            "3 soft fingers x 8 edges (30)",
            (0..24).map(|_| grasp(&mut rng, 3, soft)).collect(),
            true,
        ),
        (
            "25 contacts x 4 edges (100)",
            (0..12).map(|_| grasp(&mut rng, 25, coulomb(4))).collect(),
            false,
        ),
        (
            "300 random 6-D wrenches",
            (0..6)
                .map(|_| {
                    (0..300)
                        .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
                        .collect()
                })
                .collect(),
            false,
        ),
        (
            "125 contacts x 8 edges (1000)",
            (0..2).map(|_| grasp(&mut rng, 125, coulomb(8))).collect(),
            false,
        ),
    ];
    let rounds = 3;
    println!(
        "{:<32} {:>14} {:>16} {:>8}",
        "grasps", "hull us/grasp", "enumeration us", "ratio"
    );
    for (name, sets, compare) in &kinds {
        let (mut th, mut te) = (Vec::new(), Vec::new());
        for _ in 0..rounds {
            let (t, a) = per_set(sets, &mut |w| hull::epsilon(w, 6, FACETS).unwrap().value);
            th.push(t);
            if *compare {
                let (t, b) = per_set(sets, &mut enumeration);
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                    "{name}: {a} vs {b}"
                );
                te.push(t);
            }
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied()
        };
        let (h, e) = (med(&mut th).unwrap_or(0.0), med(&mut te));
        match e {
            Some(e) => println!(
                "{name:<32} {:>14.1} {:>16.1} {:>7.0}x",
                h * 1e6,
                e * 1e6,
                e / h
            ),
            None => println!("{name:<32} {:>14.1} {:>16} {:>8}", h * 1e6, "-", "-"),
        }
    }
}
