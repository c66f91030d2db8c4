//! Grasp fixtures shared by host tests and benches (`mod support;`, or
//! `#[path = "../tests/support/mod.rs"] mod support;` from a bench).

use fixel_core::Contact3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A random unit vector in 3-D (rejection sampling in the unit ball).
pub fn unit(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.1 && n < 1.0 {
            return v.map(|x| x / n);
        }
    }
}

/// `k` random contacts on the unit sphere, normals pointing to its centre.
pub fn sphere_contacts(rng: &mut ChaCha8Rng, k: usize) -> Vec<Contact3<f64>> {
    (0..k)
        .map(|_| {
            let p = unit(rng);
            Contact3 {
                p,
                n: p.map(|x| -x),
            }
        })
        .collect()
}
