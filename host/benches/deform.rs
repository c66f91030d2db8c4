//! Deform-closure benchmarks (plain timing harness; criterion's repeated
//! sampling would take minutes per 100k-node case on two shared cores).
//!
//! `cargo bench -p fixel-host --bench deform` times, for rectangle meshes of
//! about 1k, 10k and 100k nodes (spade CDT + refinement of a 2:1 rectangle):
//! meshing, assembly + factorization, the perimeter compliance, the all-pairs
//! stiffness table, one super-source U_A pass, a given pair's exact optimum,
//! and the full all-pairs optimum; then per-pair mode (one FEM solve per
//! graph vertex) against the fast path on the same mesh.
//!
//! Environment: `FIXEL_BENCH_NODES=1000,10000` picks the sizes;
//! `FIXEL_BENCH_PER_PAIR=all|sample|none` (default: all up to 10k nodes, a
//! timed sample of 2000 solves extrapolated above); `FIXEL_BENCH_ALL_PAIRS=none`
//! skips the all-pairs optimum. Each stage prints wall and CPU seconds.

use fixel_host::deform::{Model, Options, cpu_seconds};
use fixel_host::fem::mesh::mesh_polygon;
use fixel_host::part::Material;
use std::time::Instant;

/// Wall and CPU seconds of `f`.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let (t, c) = (Instant::now(), cpu_seconds());
    let out = f();
    (out, t.elapsed().as_secs_f64(), cpu_seconds() - c)
}

fn main() {
    let sizes: Vec<usize> = std::env::var("FIXEL_BENCH_NODES")
        .ok()
        .map(|s| s.split(',').filter_map(|w| w.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![1_000, 10_000, 100_000]);
    let per_pair_mode = std::env::var("FIXEL_BENCH_PER_PAIR").unwrap_or_default();
    let skip_all = std::env::var("FIXEL_BENCH_ALL_PAIRS").is_ok_and(|v| v == "none");
    let mat = Material {
        youngs_modulus: 1.0,
        poisson_ratio: 0.3,
        thickness: Some(1.0),
        elastic_limit_strain: Some(0.3),
    };
    let (w, h) = (20.0, 10.0);
    let outer = vec![
        [0.0, 0.0],
        [w, 0.0],
        [w, h / 2.0],
        [w, h],
        [0.0, h],
        [0.0, h / 2.0],
    ];
    println!("stage times: wall s / cpu s (process CPU time; compare CPU on a shared machine)");
    for target in sizes {
        // a CDT mesh at 30° has about 2 triangles per node: area per node ≈ A / N
        let max_area = 0.85 * (w * h) / target as f64;
        let (mesh, mesh_w, mesh_c) =
            timed(|| mesh_polygon(&outer, &[], max_area, 25.0).expect("mesh"));
        let (nn, nt) = (mesh.nodes.len(), mesh.tris.len());
        let ((m, times), _, _) =
            timed(|| Model::new(mesh, mat, Options::default()).expect("model"));
        let p = m.p();
        let gv = m.valid.iter().filter(|&&x| x).count();
        let (_, ua_w, ua_c) = timed(|| std::hint::black_box(m.u_a_all_t(0.8 * w)));
        let (i, j) = (
            m.nearest_perimeter([0.0, h / 2.0]),
            m.nearest_perimeter([w, h / 2.0]),
        );
        let (d, pd_w, pd_c) = timed(|| m.pair_data(i * p + j).expect("pair"));
        let (o, ex_w, ex_c) = timed(|| m.optimum_exact(&d));
        std::hint::black_box(o);
        let setup_w = times.factor + times.compliance + times.pairs;
        let setup_c = times.factor_cpu + times.compliance_cpu + times.pairs_cpu;
        let given_w = setup_w + pd_w + ex_w;
        let given_c = setup_c + pd_c + ex_c;
        println!("nodes {nn}, triangles {nt}, perimeter {p}, graph vertices {gv}");
        println!("  mesh                 {mesh_w:8.4} / {mesh_c:8.4}");
        println!(
            "  assembly+factor      {:8.4} / {:8.4}",
            times.factor, times.factor_cpu
        );
        println!(
            "  perimeter compliance {:8.4} / {:8.4}",
            times.compliance, times.compliance_cpu
        );
        println!(
            "  all-pairs stiffness  {:8.4} / {:8.4}",
            times.pairs, times.pairs_cpu
        );
        println!("  one U_A pass         {ua_w:8.4} / {ua_c:8.4}");
        println!("  pair data (1 solve)  {pd_w:8.4} / {pd_c:8.4}");
        println!("  exact sweep          {ex_w:8.4} / {ex_c:8.4}");
        println!(
            "  given pair (set-up + pair data + sweep) {given_w:8.4} / {given_c:8.4}; with meshing {:8.4} / {:8.4}",
            given_w + mesh_w,
            given_c + mesh_c
        );
        if !skip_all {
            let (all, all_w, all_c) = timed(|| m.optimum_all_pairs(64, 200, |_, _, _| {}));
            println!(
                "  all-pairs optimum (set-up + search) {:8.4} / {:8.4}; search alone {all_w:.4} / {all_c:.4}; {} exact, certified {}",
                setup_w + all_w,
                setup_c + all_c,
                all.exact_solved,
                all.certified
            );
        }
        // per-pair: one FEM solve per admissible unordered pair
        let solves_total = (0..p * p).filter(|&v| m.valid[v] && v / p < v % p).count();
        let full = per_pair_mode == "all" || (per_pair_mode.is_empty() && nn <= 12_000);
        if per_pair_mode == "none" {
            continue;
        }
        let (pp_c, pp_n, extrap) = if full {
            let (k, _, c) = timed(|| m.per_pair_stiffness(|_, _| {}));
            std::hint::black_box(&k);
            (c, solves_total, false)
        } else {
            let n = 2000.min(solves_total);
            let (done, _, c) = timed(|| {
                let mut done = 0;
                'o: for a in 0..p {
                    for b in a + 1..p {
                        if m.valid[a * p + b] {
                            std::hint::black_box(m.pair_compliance_solve(a, b));
                            done += 1;
                            if done >= n {
                                break 'o;
                            }
                        }
                    }
                }
                done
            });
            (c * solves_total as f64 / done.max(1) as f64, done, true)
        };
        let fast_c = times.compliance_cpu + times.pairs_cpu;
        println!(
            "  per-pair stiffness   cpu {pp_c:.3} s ({pp_n} solves{}); fast path (compliance + pairs) cpu {fast_c:.4} s; speedup {:.0}x",
            if extrap {
                format!(", extrapolated to {solves_total}")
            } else {
                String::new()
            },
            pp_c / fast_c
        );
    }
}
