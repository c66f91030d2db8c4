//! Criterion benchmarks of the controller's checks: 7 frictionless contacts
//! in 3-D, 16 contacts, and 4 contacts × 8 cone edges, in f32 and f64.
//!
//! `cargo bench -p fixel-core --bench closure`

use criterion::{Criterion, criterion_group, criterion_main};
use fixel_core::{
    Contact3, ContactModel, Frame, Options, Real, Wrenches, analyze, closure, epsilon,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

#[path = "support/sphere.rs"]
mod sphere;

/// The benchmark's contacts: seeded, so every run sees the same set.
fn sphere_contacts<T: Real>(count: usize, seed: u64) -> Vec<Contact3<T>> {
    sphere::sphere_contacts(&mut ChaCha8Rng::seed_from_u64(seed), count)
}

fn bench_case<T: Real>(c: &mut Criterion, name: &str, count: usize, model: ContactModel<T>) {
    let contacts = sphere_contacts::<T>(count, 7);
    let g = Wrenches::<T, 64>::from_spatial(&contacts, model, Frame::default()).unwrap();
    let closed = closure(&g).unwrap().is_form_closed();
    let mut group = c.benchmark_group(name);
    group.bench_function("wrenches", |b| {
        b.iter(|| Wrenches::<T, 64>::from_spatial(black_box(&contacts), model, Frame::default()))
    });
    group.bench_function(
        if closed {
            "closure (closed)"
        } else {
            "closure (not closed)"
        },
        |b| b.iter(|| closure(black_box(&g))),
    );
    let no_eps = Options {
        epsilon: false,
        ..Options::default()
    };
    group.bench_function("analyze without epsilon", |b| {
        b.iter(|| analyze(black_box(&g), &no_eps))
    });
    if closed && g.len() <= 32 {
        group.bench_function("epsilon", |b| b.iter(|| epsilon(black_box(&g), 1 << 22)));
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_case::<f64>(c, "f64/7 frictionless", 7, ContactModel::Frictionless);
    bench_case::<f32>(c, "f32/7 frictionless", 7, ContactModel::Frictionless);
    bench_case::<f64>(c, "f64/16 frictionless", 16, ContactModel::Frictionless);
    bench_case::<f32>(c, "f32/16 frictionless", 16, ContactModel::Frictionless);
    let cone64 = ContactModel::Coulomb {
        mu: 0.5f64,
        edges: 8,
    };
    let cone32 = ContactModel::Coulomb {
        mu: 0.5f32,
        edges: 8,
    };
    bench_case::<f64>(c, "f64/4 contacts x 8 edges", 4, cone64);
    bench_case::<f32>(c, "f32/4 contacts x 8 edges", 4, cone32);
}

criterion_group! {
    name = closure_benches;
    config = Criterion::default().measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = benches
}
criterion_main!(closure_benches);
