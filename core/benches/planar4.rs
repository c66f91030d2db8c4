//! The O(1) four-contact test against the general LP test on the same inputs.
//! `cargo bench -p fixel-core --bench planar4` (prints the ratio at the end).

use criterion::{Criterion, criterion_group};
use fixel_core::planar4::planar4;
use fixel_core::{Contact2, ContactModel, Frame, Wrenches, closure};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;

fn sets() -> Vec<[Contact2<f64>; 4]> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    (0..1024)
        .map(|_| {
            let (a, b) = (rng.random_range(0.5..2.0), rng.random_range(0.3..1.5));
            core::array::from_fn(|_| {
                let u: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let n = [-b * u.cos(), -a * u.sin()];
                let l = (n[0] * n[0] + n[1] * n[1]).sqrt();
                Contact2 {
                    p: [a * u.cos(), b * u.sin()],
                    n: [n[0] / l, n[1] / l],
                }
            })
        })
        .collect()
}

fn lp(cs: &[Contact2<f64>; 4]) -> bool {
    Wrenches::<f64, 8>::from_planar(cs, ContactModel::Frictionless, Frame::default())
        .ok()
        .and_then(|g| closure(&g).ok())
        .is_some_and(|c| c.is_form_closed())
}

fn bench(c: &mut Criterion) {
    let s = sets();
    let s32: Vec<[Contact2<f32>; 4]> = s
        .iter()
        .map(|cs| {
            cs.map(|c| Contact2 {
                p: [c.p[0] as f32, c.p[1] as f32],
                n: [c.n[0] as f32, c.n[1] as f32],
            })
        })
        .collect();
    let mut g = c.benchmark_group("four_contacts_x1024");
    g.bench_function("planar4_f64", |b| {
        b.iter(|| {
            s.iter()
                .filter(|cs| planar4(black_box(*cs)).is_ok_and(|r| r.form_closed))
                .count()
        })
    });
    g.bench_function("planar4_f32", |b| {
        b.iter(|| {
            s32.iter()
                .filter(|cs| planar4(black_box(*cs)).is_ok_and(|r| r.form_closed))
                .count()
        })
    });
    g.bench_function("lp_closure_f64", |b| {
        b.iter(|| s.iter().filter(|cs| lp(black_box(cs))).count())
    });
    g.finish();
}

criterion_group!(benches, bench);

fn main() {
    benches();
    // The ratio, measured directly on the same inputs.
    let s = sets();
    let reps = 200;
    let t = Instant::now();
    let mut n = 0;
    for _ in 0..reps {
        n += s
            .iter()
            .filter(|cs| planar4(black_box(*cs)).is_ok_and(|r| r.form_closed))
            .count();
    }
    let core = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut m = 0;
    for _ in 0..reps {
        m += s.iter().filter(|cs| lp(black_box(cs))).count();
    }
    let lpt = t.elapsed().as_secs_f64();
    let per = |x: f64| x / (reps * s.len()) as f64 * 1e9;
    println!(
        "planar4 {:.1} ns/grasp, LP {:.1} ns/grasp, ratio {:.1}x (verdicts {n} vs {m})",
        per(core),
        per(lpt),
        lpt / core
    );
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
}
