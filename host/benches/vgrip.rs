//! V-grip and unilateral-fixture benchmarks (plain timing harness).
//!
//! `cargo bench -p fixel-host --bench vgrip` times, for random star polygons
//! with 100, 1,000 and 10,000 vertices (and a hole of a tenth as many):
//! concave vertices + jaw clearance, all v-grips by brute force and by the
//! wedge (kd-tree) enumeration, including the LP quality of every grip; then
//! the full unilateral search (Phase I + mesh + plate + DFS) on the bundled
//! door panel. `FIXEL_BENCH_SIZES=100,1000` picks the sizes.

use fixel_host::geom::Polygon;
use fixel_host::io::load;
use fixel_host::sheet::{SheetFile, plan};
use fixel_host::vgrip::{Method, all_grips, concave_vertices};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::time::Instant;

fn star(rng: &mut ChaCha8Rng, n: usize, rlo: f64, rhi: f64) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let a = (k as f64 + rng.random_range(0.2..0.8)) * 2.0 * PI / n as f64;
            let r = rng.random_range(rlo..rhi);
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

fn time<T>(label: &str, reps: usize, mut f: impl FnMut() -> T) -> T {
    let t0 = Instant::now();
    let mut out = None;
    for _ in 0..reps {
        out = Some(f());
    }
    let dt = t0.elapsed().as_secs_f64() / reps as f64;
    println!("{label:<48} {:>12.3} ms", dt * 1e3);
    out.unwrap()
}

fn main() {
    let sizes: Vec<usize> = std::env::var("FIXEL_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![100, 1000, 10000]);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for n in sizes {
        let outer = star(&mut rng, n, 0.8, 1.0);
        let poly = Polygon::new(outer, vec![star(&mut rng, (n / 10).max(3), 0.2, 0.3)]);
        let reps = if n <= 1000 { 5 } else { 1 };
        let r = 0.0;
        let cv = time(
            &format!("n={n}: concave vertices + clearance"),
            reps,
            || concave_vertices(&poly, r),
        );
        let clear = cv.iter().filter(|c| c.clear).count();
        let g1 = time(
            &format!("n={n}: all v-grips, brute ({clear} jaws)"),
            reps,
            || all_grips(&cv, Method::Brute),
        );
        let g2 = time(&format!("n={n}: all v-grips, wedge kd-tree"), reps, || {
            all_grips(&cv, Method::Wedge)
        });
        assert_eq!(g1, g2);
        println!(
            "n={n}: {} concave vertices, {} v-grips (K/m² = {:.4})",
            cv.len(),
            g1.len(),
            g1.len() as f64 / (clear * clear).max(1) as f64
        );
    }
    let sheet: SheetFile = load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/parts/sheet_door_panel.json"
    )))
    .unwrap();
    let fx = time("door panel: unilateral plan (Phase I + II)", 1, || {
        plan(&sheet, &|_| {}, &|_| {}).unwrap()
    });
    println!(
        "door panel: mesh {} nodes, {} sites, {} supports, max |w| {:.4}, ratio {:.3}, met {}, tree nodes {}, children scored {}",
        fx.mesh[0],
        fx.sites,
        fx.supports.len(),
        fx.max_deflection,
        fx.max_ratio,
        fx.tolerance_met,
        fx.tree.nodes_visited,
        fx.tree.children_scored
    );
}
