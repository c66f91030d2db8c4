//! Fixed inputs for counting the instructions of one `analyze` call with
//! callgrind (the instruction count is what a per-check cost comparison on a
//! shared machine can rely on):
//!
//! ```text
//! cargo build --release -p fixel-core --example analyze_cost
//! valgrind --tool=callgrind --callgrind-out-file=cg.out target/release/examples/analyze_cost
//! callgrind_annotate --inclusive=yes cg.out | grep batch_
//! ```
//!
//! Each `batch_*` function runs `analyze` once on each of [`PER_CASE`] grasps
//! of one kind, at the capacity the host picks for it; divide its inclusive
//! count by [`PER_CASE`]. The 7-contact cases include the epsilon (as `fixel
//! closure` computes it); the 16-contact and cone cases leave it out, since
//! their facet enumeration (C(16, 6) and C(32, 6) solves) would swamp the rest.
//! The `*-closure` and `*-epsilon` cases call `fixel_core::closure` and
//! `fixel_core::epsilon` alone, the entry points of `fixel closure --only
//! closure` and `--only epsilon`.

use fixel_core::{
    Analysis, ContactModel, DEFAULT_EPSILON_BUDGET, Frame, Options, Real, Wrenches, analyze,
    closure, epsilon,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

#[path = "../benches/support/sphere.rs"]
mod sphere;
use sphere::sphere_contacts;

/// Grasps per case.
const PER_CASE: usize = 100;

/// `PER_CASE` grasps of `count` contacts whose verdict is `closed`.
fn grasps<T: Real, const W: usize>(
    count: usize,
    model: ContactModel<T>,
    closed: bool,
) -> Vec<Wrenches<T, W>> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut out = Vec::new();
    let opts = Options {
        epsilon: false,
        ..Options::default()
    };
    for _ in 0..1_000_000 {
        if out.len() == PER_CASE {
            break;
        }
        let c = sphere_contacts::<T>(&mut rng, count);
        let Ok(g) = Wrenches::<T, W>::from_spatial(&c, model, Frame::default()) else {
            continue;
        };
        if analyze(&g, &opts).is_ok_and(|a| a.closure.is_form_closed() == closed) {
            out.push(g);
        }
    }
    out
}

fn run<T: Real, const W: usize>(gs: &[Wrenches<T, W>], epsilon: bool) -> usize {
    let opts = Options {
        epsilon,
        ..Options::default()
    };
    let mut closed = 0;
    for g in gs {
        let a: Result<Analysis<T, W>, _> = analyze(black_box(g), black_box(&opts));
        if black_box(a).is_ok_and(|a| a.closure.is_form_closed()) {
            closed += 1;
        }
    }
    closed
}

#[inline(never)]
fn batch_f64_7_closed(gs: &[Wrenches<f64, 8>]) -> usize {
    run(gs, true)
}
#[inline(never)]
fn batch_f64_7_open(gs: &[Wrenches<f64, 8>]) -> usize {
    run(gs, true)
}
#[inline(never)]
fn batch_f32_7_closed(gs: &[Wrenches<f32, 8>]) -> usize {
    run(gs, true)
}
#[inline(never)]
fn batch_f64_16_closed(gs: &[Wrenches<f64, 16>]) -> usize {
    run(gs, false)
}
#[inline(never)]
fn batch_f64_16_open(gs: &[Wrenches<f64, 16>]) -> usize {
    run(gs, false)
}
#[inline(never)]
fn batch_f64_4x8_closed(gs: &[Wrenches<f64, 32>]) -> usize {
    run(gs, false)
}
#[inline(never)]
fn batch_f64_4x8_open(gs: &[Wrenches<f64, 32>]) -> usize {
    run(gs, false)
}

/// `fixel_core::closure` alone, as `fixel closure --only closure` calls it.
fn run_closure<T: Real, const W: usize>(gs: &[Wrenches<T, W>]) -> usize {
    let mut closed = 0;
    for g in gs {
        if closure(black_box(g)).is_ok_and(|c| black_box(c).is_form_closed()) {
            closed += 1;
        }
    }
    closed
}

/// `fixel_core::epsilon` alone, as `fixel closure --only epsilon` calls it.
fn run_epsilon<T: Real, const W: usize>(gs: &[Wrenches<T, W>]) -> usize {
    let mut positive = 0;
    for g in gs {
        if epsilon(black_box(g), black_box(DEFAULT_EPSILON_BUDGET))
            .is_ok_and(|e| black_box(e).value > T::zero())
        {
            positive += 1;
        }
    }
    positive
}

#[inline(never)]
fn batch_f64_7_closed_closure(gs: &[Wrenches<f64, 8>]) -> usize {
    run_closure(gs)
}
#[inline(never)]
fn batch_f64_7_open_closure(gs: &[Wrenches<f64, 8>]) -> usize {
    run_closure(gs)
}
#[inline(never)]
fn batch_f64_7_closed_epsilon(gs: &[Wrenches<f64, 8>]) -> usize {
    run_epsilon(gs)
}

/// With an argument (a case name such as `f64-7-closed`), runs that case
/// only, so that `--toggle-collect='*batch_*'` profiles it alone.
fn main() {
    let only = std::env::args().nth(1);
    let want = |name: &str| only.as_deref().is_none_or(|o| o == name);
    let fr = ContactModel::Frictionless;
    let cone = ContactModel::Coulomb { mu: 0.5, edges: 8 };
    if want("f64-7-closed") {
        let gs = grasps::<f64, 8>(7, fr, true);
        dump("f64-7-closed", &gs);
        report("f64-7-closed", gs.len(), batch_f64_7_closed(&gs));
        for _ in 0..repeat() {
            black_box(batch_f64_7_closed(&gs));
        }
    }
    if want("f64-7-open") {
        let gs = grasps::<f64, 8>(7, fr, false);
        dump("f64-7-open", &gs);
        report("f64-7-open", gs.len(), batch_f64_7_open(&gs));
        for _ in 0..repeat() {
            black_box(batch_f64_7_open(&gs));
        }
    }
    if want("f32-7-closed") {
        let gs = grasps::<f32, 8>(7, ContactModel::Frictionless, true);
        dump("f32-7-closed", &gs);
        report("f32-7-closed", gs.len(), batch_f32_7_closed(&gs));
        for _ in 0..repeat() {
            black_box(batch_f32_7_closed(&gs));
        }
    }
    for (name, closed) in [
        ("f64-7-closed-closure", true),
        ("f64-7-open-closure", false),
        ("f64-7-closed-epsilon", true),
    ] {
        if want(name) {
            let gs = grasps::<f64, 8>(7, fr, closed);
            let batch = match name {
                "f64-7-closed-closure" => batch_f64_7_closed_closure,
                "f64-7-open-closure" => batch_f64_7_open_closure,
                _ => batch_f64_7_closed_epsilon,
            };
            report(name, gs.len(), batch(&gs));
            for _ in 0..repeat() {
                black_box(batch(&gs));
            }
        }
    }
    if want("f64-16-closed") {
        let gs = grasps::<f64, 16>(16, fr, true);
        dump("f64-16-closed", &gs);
        report("f64-16-closed", gs.len(), batch_f64_16_closed(&gs));
        for _ in 0..repeat() {
            black_box(batch_f64_16_closed(&gs));
        }
    }
    if want("f64-16-open") {
        let gs = grasps::<f64, 16>(16, fr, false);
        dump("f64-16-open", &gs);
        report("f64-16-open", gs.len(), batch_f64_16_open(&gs));
        for _ in 0..repeat() {
            black_box(batch_f64_16_open(&gs));
        }
    }
    if want("f64-4x8-closed") {
        let gs = grasps::<f64, 32>(4, cone, true);
        dump("f64-4x8-closed", &gs);
        report("f64-4x8-closed", gs.len(), batch_f64_4x8_closed(&gs));
        for _ in 0..repeat() {
            black_box(batch_f64_4x8_closed(&gs));
        }
    }
    if want("f64-4x8-open") {
        let gs = grasps::<f64, 32>(4, cone, false);
        dump("f64-4x8-open", &gs);
        report("f64-4x8-open", gs.len(), batch_f64_4x8_open(&gs));
        for _ in 0..repeat() {
            black_box(batch_f64_4x8_open(&gs));
        }
    }
}

/// `REPEAT=N` (environment) runs each selected batch N more times, for CPU
/// timing with `/usr/bin/time` (subtract a run with `REPEAT=0`).
fn repeat() -> usize {
    std::env::var("REPEAT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

/// `DUMP=1` (environment) prints the results of every grasp of the selected
/// cases, for comparing two builds.
fn dump<T: Real, const W: usize>(name: &str, gs: &[Wrenches<T, W>]) {
    if std::env::var("DUMP").is_err() {
        return;
    }
    for (i, g) in gs.iter().enumerate() {
        let Ok(a) = analyze(g, &Options::default()) else {
            println!("{name} {i} error");
            continue;
        };
        let c = &a.closure;
        let f = |x: T| x.to_f64();
        let mut line = format!(
            "{name} {i} {:?} rank {} margin {:?} sigma {:e} {:e}",
            c.verdict,
            c.rank,
            c.margin.map(f),
            f(a.singular.min),
            f(a.singular.max)
        );
        if let Some(l) = c.forces {
            line += &format!(
                " forces {:?}",
                l.iter().take(g.len()).map(|x| f(*x)).collect::<Vec<_>>()
            );
        }
        if let Some(t) = c.escape_twist {
            line += &format!(" twist {:?}", t.iter().map(|x| f(*x)).collect::<Vec<_>>());
        }
        if let Some(s) = a.simplex {
            line += &format!(" simplex {:e} {:e} {:e}", f(s.min), f(s.max), f(s.volume));
        }
        if let Some(Ok(e)) = a.epsilon {
            line += &format!(
                " eps {:e} dir {:?}",
                f(e.value),
                e.direction.iter().map(|x| f(*x)).collect::<Vec<_>>()
            );
        }
        println!("{line}");
    }
}

fn report(name: &str, grasps: usize, closed: usize) {
    println!("{name}: {grasps} grasps, {closed} closed");
}
