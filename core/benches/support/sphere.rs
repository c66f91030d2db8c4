//! The random grasps of the closure benchmark and the `analyze_cost`
//! instruction harness (one generator, so both measure the same inputs).

use fixel_core::{Contact3, Real};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// `count` contacts on the unit sphere with inward normals tilted by up to
/// 0.5 rad, so that they exert torques.
pub fn sphere_contacts<T: Real>(rng: &mut ChaCha8Rng, count: usize) -> Vec<Contact3<T>> {
    let unit = |rng: &mut ChaCha8Rng| loop {
        let v: [f64; 3] = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ];
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if l > 0.1 && l <= 1.0 {
            return [v[0] / l, v[1] / l, v[2] / l];
        }
    };
    (0..count)
        .map(|_| {
            let p = unit(rng);
            let t = unit(rng);
            let n = [-p[0] + 0.5 * t[0], -p[1] + 0.5 * t[1], -p[2] + 0.5 * t[2]];
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            Contact3 {
                p: [T::c(p[0]), T::c(p[1]), T::c(p[2])],
                n: [T::c(n[0] / l), T::c(n[1] / l), T::c(n[2] / l)],
            }
        })
        .collect()
}
