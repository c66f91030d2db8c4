//! Grasps on a mesh (plain timing harness).
//!
//! `cargo bench -p fixel-host --bench mesh_grasp` writes a torus of
//! 100,000 triangles as a binary STL, then times, in alternated rounds:
//! reading and checking it into a [`Solid`] (BVH included), sampling 1,000
//! antipodal jaw grasps with closure and epsilon (no trials), and the same
//! with 20 robustness trials each (issue target: under 1 s on 2 cores).
//! Medians of 5 rounds; the trials' share is printed as a ratio.

use fixel_host::rigid::grasp::ModelIn;
use fixel_host::sampling::rank::Stage;
use fixel_host::sampling::robust::Uncertainty;
use fixel_host::sampling::{Request, sample};
use fixel_host::solid::shapes::{to_stl, torus};
use fixel_host::solid::{Solid, Units};
use std::time::Instant;

fn request(s: &Solid, trials: usize) -> Request {
    Request {
        fingers: 2,
        samples: 1000,
        attempts: 100_000,
        model: ModelIn::SoftPatch {
            mu: 0.5,
            edges: 8,
            radius: 5.0,
            axis: None,
        },
        max_width: f64::INFINITY,
        torque_scale: s.radius,
        robust: Uncertainty {
            trials,
            position_sigma: 0.01 * s.diagonal,
            rotation_sigma: 0.05,
            mu_sigma: 0.1,
            epsilon: false,
        },
        seed: 1,
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let path = std::env::temp_dir().join(format!("fixel-bench-torus-{}.stl", std::process::id()));
    let soup = torus(40.0, 12.0, 250, 200);
    std::fs::write(&path, to_stl(&soup).expect("stl")).expect("write");
    let quiet = |_: Stage, _: usize, _: usize| {};
    let (mut load, mut bare, mut full) = (vec![], vec![], vec![]);
    for _ in 0..5 {
        let t = Instant::now();
        let s = Solid::load(&path, Units::Mm).expect("torus");
        load.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let a = sample(&s, &request(&s, 0), &quiet).expect("sample");
        bare.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let b = sample(&s, &request(&s, 20), &quiet).expect("sample");
        full.push(t.elapsed().as_secs_f64());
        assert_eq!((a.grasps.len(), b.grasps.len()), (1000, 1000));
    }
    let _ = std::fs::remove_file(&path);
    let (l, a, b) = (median(load), median(bare), median(full));
    println!(
        "torus, {} triangles, 1000 antipodal grasps, medians of 5 alternated rounds:",
        soup.triangles.len()
    );
    println!("  read + check + BVH          {:8.1} ms", l * 1e3);
    println!("  sample + closure + epsilon  {:8.1} ms", a * 1e3);
    println!(
        "  ... + 20 robustness trials  {:8.1} ms  ({:.2}x the untried run)",
        b * 1e3,
        b / a
    );
    println!(
        "  whole run (read + trials)   {:8.1} ms  (target < 1000 ms)",
        (l + b) * 1e3
    );
}
