//! Criterion benches of the elastic-grasp kernels (fixel_core::elastic) for
//! 7 frictionless contacts on a box, form closed in 6-D, in f32 and f64:
//! building (G, K) (closure check + Ks + Ks⁻¹ + A), effective forces,
//! load membership in F, and the closed-form load capacity.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fixel_core::elastic::Elastic;
use fixel_core::{Contact3, ContactModel, Frame, Real, Wrenches};

const BOX7: [([f64; 3], [f64; 3]); 7] = [
    ([0.8, 0.0, 0.36], [0.0, 1.0, 0.0]),
    ([0.3, 0.64, 0.0], [0.0, 0.0, 1.0]),
    ([0.9, 0.32, 0.6], [0.0, 0.0, -1.0]),
    ([1.0, 0.24, 0.42], [-1.0, 0.0, 0.0]),
    ([0.0, 0.24, 0.06], [1.0, 0.0, 0.0]),
    ([0.0, 0.64, 0.42], [1.0, 0.0, 0.0]),
    ([0.4, 0.8, 0.18], [0.0, -1.0, 0.0]),
];

fn box7<T: Real>() -> Wrenches<T, 16> {
    let v = |a: [f64; 3]| [T::c(a[0]), T::c(a[1]), T::c(a[2])];
    let cs: Vec<Contact3<T>> = BOX7
        .iter()
        .map(|(p, n)| Contact3 { p: v(*p), n: v(*n) })
        .collect();
    let frame = Frame {
        reference: v([0.5, 0.4, 0.3]),
        torque_scale: T::one(),
    };
    Wrenches::from_spatial(&cs, ContactModel::Frictionless, frame).unwrap()
}

fn bench_type<T: Real>(c: &mut Criterion, name: &str) {
    let g = box7::<T>();
    let k: Vec<T> = (0..7).map(|i| T::c(1.0 + 0.2 * i as f64)).collect();
    let w: Vec<T> = [0.3, -0.2, -1.0, 0.05, 0.1, -0.02]
        .iter()
        .map(|x| T::c(*x))
        .collect();
    c.bench_function(&format!("elastic/new (closure + Ks + A) {name}"), |b| {
        b.iter(|| Elastic::new(black_box(&g), black_box(&k)).unwrap())
    });
    let e = Elastic::new(&g, &k).unwrap();
    c.bench_function(&format!("elastic/effective_forces {name}"), |b| {
        b.iter(|| e.effective_forces(black_box(&w)).unwrap())
    });
    c.bench_function(&format!("elastic/auto_preload {name}"), |b| {
        b.iter(|| e.auto_preload(black_box(T::one())).unwrap())
    });
    let l0 = e.auto_preload(T::one()).unwrap();
    let lim = [T::c(3.0); 7];
    let env = e.envelope(&l0[..7], &lim, None).unwrap();
    c.bench_function(&format!("elastic/load_membership {name}"), |b| {
        b.iter(|| env.load_membership(black_box(&w)).unwrap())
    });
    c.bench_function(&format!("elastic/capacity {name}"), |b| {
        b.iter(|| env.capacity(black_box(&w)).unwrap())
    });
}

fn benches(c: &mut Criterion) {
    bench_type::<f32>(c, "f32");
    bench_type::<f64>(c, "f64");
}

criterion_group!(elastic, benches);
criterion_main!(elastic);
