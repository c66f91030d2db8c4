//! Deform-closure benchmarks (plain timing harness; criterion's repeated
//! sampling would take minutes per 100k-node case on two shared cores).
//!
//! `cargo bench -p fixel-host --bench deform` times, for rectangle meshes of
//! about 1k, 10k and 100k nodes (spade CDT + refinement of a 2:1 rectangle):
//! meshing, assembly + factorization, the 2p perimeter solves, the all-pairs
//! stiffness table, one super-source U_A pass, a given pair's exact optimum,
//! and the full all-pairs optimum; then per-pair mode (one FEM solve per
//! graph vertex) against the fast path on the same mesh.
//!
//! Environment: `FIXEL_BENCH_NODES=1000,10000` picks the sizes;
//! `FIXEL_BENCH_PER_PAIR=all|sample|none` (default: all up to 10k nodes, a
//! timed sample of 2000 solves extrapolated above).

use fixel_host::deform::{Model, Options};
use fixel_host::fem::Material;
use fixel_host::mesh::mesh_polygon;
use std::time::Instant;

fn main() {
    let sizes: Vec<usize> = std::env::var("FIXEL_BENCH_NODES")
        .ok()
        .map(|s| s.split(',').filter_map(|w| w.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![1_000, 10_000, 100_000]);
    let per_pair_mode = std::env::var("FIXEL_BENCH_PER_PAIR").unwrap_or_default();
    let mat = Material {
        youngs_modulus: 1.0,
        poisson_ratio: 0.3,
        thickness: 1.0,
        elastic_limit_strain: 0.3,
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
    println!(
        "nodes,triangles,perimeter,graph_vertices,mesh_s,factor_s,perimeter_solves_s,pairs_s,one_ua_pass_s,given_pair_s,all_pairs_s,all_pairs_certified,per_pair_s,per_pair_solves,per_pair_extrapolated,speedup"
    );
    for target in sizes {
        // a CDT mesh at 30° has about 2 triangles per node: area per node ≈ A / N
        let max_area = 0.85 * (w * h) / target as f64;
        let t = Instant::now();
        let mesh = mesh_polygon(&outer, &[], max_area, 25.0).expect("mesh");
        let mesh_s = t.elapsed().as_secs_f64();
        let (nn, nt) = (mesh.nodes.len(), mesh.tris.len());
        let (m, times) = Model::new(mesh, mat, Options::default()).expect("model");
        let p = m.p();
        let gv = m.valid.iter().filter(|&&x| x).count();
        let t = Instant::now();
        let ua = m.u_a_all_t(0.8 * w);
        std::hint::black_box(&ua);
        let ua_s = t.elapsed().as_secs_f64();
        let (i, j) = (
            m.nearest_perimeter([0.0, h / 2.0]),
            m.nearest_perimeter([w, h / 2.0]),
        );
        let t = Instant::now();
        let d = m.pair_data(i * p + j).expect("pair");
        let o = m.optimum_exact(&d);
        std::hint::black_box(o);
        let given_s = t.elapsed().as_secs_f64() + times.factor + times.compliance + times.pairs;
        let t = Instant::now();
        let all = m.optimum_all_pairs(64, 200, |_, _, _| {});
        let all_s = t.elapsed().as_secs_f64() + times.factor + times.compliance + times.pairs;
        // per-pair: one FEM solve per admissible unordered pair
        let solves_total = (0..p * p).filter(|&v| m.valid[v] && v / p < v % p).count();
        let full = per_pair_mode == "all" || (per_pair_mode.is_empty() && nn <= 12_000);
        let (pp_s, pp_n, extrap) = if per_pair_mode == "none" {
            (f64::NAN, 0, false)
        } else if full {
            let t = Instant::now();
            let k = m.per_pair_stiffness(|_, _| {});
            std::hint::black_box(&k);
            (t.elapsed().as_secs_f64(), solves_total, false)
        } else {
            let n = 2000.min(solves_total);
            let t = Instant::now();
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
            (
                t.elapsed().as_secs_f64() * solves_total as f64 / done.max(1) as f64,
                done,
                true,
            )
        };
        let fast = times.compliance + times.pairs;
        println!(
            "{nn},{nt},{p},{gv},{mesh_s:.4},{:.4},{:.4},{:.4},{ua_s:.4},{given_s:.4},{all_s:.4},{},{pp_s:.3},{pp_n},{extrap},{:.1}",
            times.factor,
            times.compliance,
            times.pairs,
            all.certified,
            pp_s / fast
        );
    }
}
