//! The plate FEM against closed forms, the low-rank support updates against
//! fresh factorizations, the fixture DFS against exhaustive search, Phase I
//! against the 3-D closure LP, and the `fixel unilateral` CLI.

use fixel_core::vgrip::{Groove, Notch, contacts_3d};
use fixel_core::{ContactModel, Frame, Verdict, Wrenches, closure};
use fixel_host::fem::mesh::{mesh_polygon_with, structured_rectangle};
use fixel_host::fem::plate::{Plate, navier_point, navier_uniform_centre};
use fixel_host::io::load;
use fixel_host::sheet::{
    Phase2, Search, SearchOpts, SheetFile, TolRegion, exhaustive, plan, primaries, prune, recheck,
    sheet_mesh,
};
use std::path::Path;
use std::process::Command;

fn centre_node(nx: usize) -> usize {
    (nx / 2) * (nx + 1) + nx / 2
}

/// Simply supported unit square under uniform load: the Morley deflection at
/// the centre converges to Navier's series, with the error shrinking ~4× per
/// halving of h (O(h²)); stated bound: < 1 % at 32 × 32 cells.
#[test]
fn plate_simply_supported_uniform_load_matches_navier_and_converges() {
    let (e, nu, t, q) = (1.0e4, 0.3, 0.1, 1.0);
    let d = e * t * t * t / (12.0 * (1.0 - nu * nu));
    let exact = navier_uniform_centre(1.0, 1.0, q, d, 401);
    // The series itself: 0.00406235 q a⁴ / D (Timoshenko's table).
    assert!((exact * d / q - 0.00406235).abs() < 2e-8);
    let mut errs = Vec::new();
    for nx in [8, 16, 32] {
        let mesh = structured_rectangle(1.0, 1.0, nx, nx);
        let plate = Plate::new(&mesh, e, nu, t);
        let f = plate.uniform_load(q).unwrap();
        let fac = plate.factor(&plate.boundary_nodes()).unwrap();
        let u = fac.solve(&f);
        let w = u[centre_node(nx)];
        errs.push(((w - exact) / exact).abs());
    }
    eprintln!("SS uniform: relative errors at 8, 16, 32 cells: {errs:?}");
    assert!(errs[2] < 0.01, "{errs:?}");
    assert!(
        errs[1] < errs[0] / 2.5 && errs[2] < errs[1] / 2.5,
        "{errs:?}"
    );
}

/// Simply supported square under a central point load: Navier's series.
#[test]
fn plate_simply_supported_point_load_matches_navier() {
    let (e, nu, t, p) = (1.0e4, 0.3, 0.1, 1.0);
    let d = e * t * t * t / (12.0 * (1.0 - nu * nu));
    let exact = navier_point(1.0, 1.0, p, d, [0.5, 0.5], [0.5, 0.5], 301);
    // 0.01160 P a² / D (Timoshenko).
    assert!((exact * d / p - 0.01160).abs() < 5e-5, "{}", exact * d / p);
    let mut errs = Vec::new();
    for nx in [8, 16, 32] {
        let mesh = structured_rectangle(1.0, 1.0, nx, nx);
        let plate = Plate::new(&mesh, e, nu, t);
        let mut f = vec![0.0; plate.ndof()];
        f[centre_node(nx)] = p;
        let u = plate.factor(&plate.boundary_nodes()).unwrap().solve(&f);
        errs.push(((u[centre_node(nx)] - exact) / exact).abs());
    }
    eprintln!("SS point load: relative errors at 8, 16, 32 cells: {errs:?}");
    assert!(errs[2] < 0.02, "{errs:?}");
    assert!(errs[2] < errs[0], "{errs:?}");
}

/// Clamped square under uniform load: 0.00126532 q a⁴ / D (Timoshenko; Taylor
/// & Govindjee's series value 0.0012653). Stated bound: < 1 % at 64 × 64
/// cells, the error shrinking at least 2.5× per halving of h.
#[test]
fn plate_clamped_uniform_load_matches_the_tabulated_value() {
    let (e, nu, t, q) = (1.0e4, 0.3, 0.1, 1.0);
    let d = e * t * t * t / (12.0 * (1.0 - nu * nu));
    let exact = 0.00126532 * q / d;
    let mut errs = Vec::new();
    for nx in [8, 16, 32, 64] {
        let mesh = structured_rectangle(1.0, 1.0, nx, nx);
        let plate = Plate::new(&mesh, e, nu, t);
        let mut fixed = plate.boundary_nodes();
        fixed.extend(plate.boundary_slope_dofs());
        let u = plate
            .factor(&fixed)
            .unwrap()
            .solve(&plate.uniform_load(q).unwrap());
        errs.push(((u[centre_node(nx)] - exact) / exact).abs());
    }
    eprintln!("clamped uniform: relative errors at 8, 16, 32, 64 cells: {errs:?}");
    assert!(errs[3] < 0.01, "{errs:?}");
    for k in 1..4 {
        assert!(errs[k] < errs[k - 1] / 2.5, "{errs:?}");
    }
}

fn examples() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/parts"))
}

fn small_sheet() -> SheetFile {
    load(&examples().join("sheet_small_bracket.json")).unwrap()
}

#[test]
fn phase_one_lists_only_lp_confirmed_3d_grips_ranked_by_q() {
    let sheet = small_sheet();
    let (cv, prim) = primaries(&sheet).unwrap();
    assert!(!prim.is_empty());
    let g = Groove {
        cone_angle: sheet.cone_angle_deg.unwrap().to_radians(),
        half_thickness: sheet.thickness() / 2.0,
    };
    let find =
        |v: [f64; 2]| -> Notch<f64> { cv.iter().find(|c| c.notch.vertex == v).unwrap().notch };
    for p in &prim {
        let cs = contacts_3d(&find(p.a), &find(p.b), g).unwrap();
        let w = Wrenches::<f64, 8>::from_spatial(&cs, ContactModel::Frictionless, Frame::default())
            .unwrap();
        assert_eq!(closure(&w).unwrap().verdict, Verdict::Form);
    }
    // ranked by Q; equal Q up to rounding (1e-12 of the largest) is one tier
    let top = prim.iter().map(|p| p.quality).fold(0.0, f64::max);
    assert!(
        prim.windows(2)
            .all(|w| w[0].quality <= w[1].quality + 1e-12 * top)
    );
}

/// Primary jaw pairs tied in Q (the door panel's holes sit on a grid, so
/// many pairs are congruent) are ranked by geometry, the wider pair first,
/// not by the last bits of Q: the chosen primary is the widest of the best.
#[test]
fn tied_primaries_are_ranked_widest_first() {
    let sheet: SheetFile = load(&examples().join("sheet_door_panel.json")).unwrap();
    let (_, prim) = primaries(&sheet).unwrap();
    let top = prim.iter().map(|p| p.quality).fold(0.0, f64::max);
    let spread = |p: &fixel_host::sheet::Primary| (p.a[0] - p.b[0]).hypot(p.a[1] - p.b[1]);
    let mut tied_pairs = 0;
    for w in prim.windows(2) {
        if (w[0].quality - w[1].quality).abs() <= 1e-12 * top {
            tied_pairs += 1;
            assert!(spread(&w[0]) >= spread(&w[1]) * (1.0 - 1e-12));
        }
    }
    assert!(tied_pairs > 0, "the door panel has tied primaries");
    let best = prim[0].quality;
    let widest = prim
        .iter()
        .filter(|p| (p.quality - best).abs() <= 1e-12 * top)
        .map(spread)
        .fold(0.0, f64::max);
    assert_eq!(spread(&prim[0]), widest);
}

fn small_phase2(sheet: &SheetFile) -> Phase2 {
    let mesh = sheet_mesh(sheet).unwrap();
    let m = sheet.material;
    let plate = Plate::new(&mesh, m.youngs_modulus, m.poisson_ratio, sheet.thickness());
    let (_, prim) = primaries(sheet).unwrap();
    Phase2::new(sheet, &plate, &prim[0].contacts, &|_| {})
        .unwrap()
        .0
}

#[test]
fn low_rank_support_updates_match_fresh_factorizations() {
    let sheet = small_sheet();
    let mesh = sheet_mesh(&sheet).unwrap();
    let m = sheet.material;
    let plate = Plate::new(&mesh, m.youngs_modulus, m.poisson_ratio, sheet.thickness());
    let (_, prim) = primaries(&sheet).unwrap();
    let (p2, _) = Phase2::new(&sheet, &plate, &prim[0].contacts, &|_| {}).unwrap();
    let mut f = vec![0.0; plate.ndof()];
    for l in &sheet.loads {
        let k = (0..mesh.nodes.len())
            .min_by(|a, b| {
                let d = |i: usize| (mesh.nodes[i][0] - l.p[0]).hypot(mesh.nodes[i][1] - l.p[1]);
                d(*a).total_cmp(&d(*b))
            })
            .unwrap();
        f[k] += l.force;
    }
    for set in [vec![0usize], vec![3, 17], vec![1, 8, 25, 30]] {
        let e = p2.evaluate(&set, true).unwrap();
        let mut fixed = p2.jaw_nodes.clone();
        fixed.extend(set.iter().map(|&s| p2.sites[s]));
        let u = plate.factor(&fixed).unwrap().solve(&f);
        let scale = u.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for (i, (ui, ei)) in u.iter().zip(&e.u).enumerate().take(mesh.nodes.len()) {
            assert!((ui - ei).abs() <= 1e-8 * scale, "node {i}: {ui} vs {ei}");
        }
        // Reactions balance: K u = f + Σ r e_s, so the reaction at a support
        // equals (K u − f) there; check via equilibrium of total force is not
        // available without K, so check the support DOFs are zero instead.
        for &s in &set {
            assert!(e.u[p2.sites[s]].abs() <= 1e-9 * scale);
        }
    }
}

#[test]
fn dfs_with_full_branching_agrees_with_exhaustive_search() {
    let mut sheet = small_sheet();
    sheet.search.max_sites = 12;
    let p2 = small_phase2(&sheet);
    assert!(p2.sites.len() <= 12 && p2.sites.len() >= 8);
    let mut found_any = false;
    let mut none_any = false;
    // Vary the tolerance so that some bounds admit fixtures and some do not:
    // r0 is the violation ratio with no supports.
    let r0 = p2
        .free_deflection
        .iter()
        .zip(p2.tolerance.iter())
        .fold(0.0f64, |m, (u, t)| m.max(u.abs() / t));
    for scale in [0.002, 0.01, 0.05, 0.2, 0.5, 1.01].map(|x| x * r0) {
        let mut p = Phase2 {
            sites: p2.sites.clone(),
            free_deflection: p2.free_deflection.clone(),
            compliance: p2.compliance.clone(),
            tolerance: p2.tolerance.iter().map(|t| t * scale).collect(),
            jaw_nodes: p2.jaw_nodes.clone(),
            positions: p2.positions.clone(),
        };
        p.tolerance.shrink_to_fit();
        for max in 0..=3 {
            let ex = exhaustive(&p, max);
            let opts = SearchOpts {
                max_supports: max,
                branching: p.sites.len(),
                max_nodes: 1_000_000,
                max_sites: 12,
                max_primaries: 1,
                max_seconds: 1e9,
                ..SearchOpts::default()
            };
            let mut s = Search::new(&p, opts, &|_| {});
            let dfs = s.run();
            assert!(!s.stats.node_limit_hit);
            assert!(s.stats.exhaustive);
            eprintln!(
                "scale {scale} max {max}: dfs {dfs:?} exhaustive {ex:?} nodes {}",
                s.stats.nodes_visited
            );
            assert_eq!(dfs.is_some(), ex.is_some(), "scale {scale}, max {max}");
            if let Some(set) = &dfs {
                found_any = true;
                assert!(set.len() <= max);
                let ok = if set.is_empty() {
                    p.free_deflection
                        .iter()
                        .zip(p.tolerance.iter())
                        .all(|(u, t)| u.abs() <= *t)
                } else {
                    p.evaluate(set, false).unwrap().ok()
                };
                assert!(ok);
            } else {
                none_any = true;
            }
        }
    }
    assert!(found_any && none_any);
}

#[test]
fn small_sheet_plan_meets_tolerances_with_pushing_supports() {
    let sheet = small_sheet();
    let fx = plan(&sheet, &|_| {}, &|_| {}).unwrap();
    eprintln!(
        "{:?} {:?} {:?} {}",
        fx.supports, fx.reactions, fx.message, fx.max_ratio
    );
    assert!(fx.tolerance_met, "{:?}", fx.message);
    assert!(fx.max_ratio <= 1.0);
    let rmax = fx.reactions.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(fx.reactions.iter().all(|r| *r >= -1e-9 * rmax));
    assert!(fx.supports.len() <= sheet.search.max_supports);
}

#[test]
fn cli_unilateral_door_panel() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let svg = std::env::temp_dir().join(format!("fixel-door-{}.svg", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args([
            "unilateral",
            "examples/parts/sheet_door_panel.json",
            "--json",
            "--quiet",
            "--svg",
            svg.to_str().unwrap(),
        ])
        .current_dir(root)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "primary",
        "supports",
        "max_deflection",
        "tolerance_met",
        "tree",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!(v["tree"]["nodes_visited"].as_u64().unwrap() >= 1);
    assert!(v["tree"]["depth"].is_u64());
    eprintln!(
        "door panel: tolerance_met {} supports {} max_deflection {} ratio {} nodes {} seconds {}",
        v["tolerance_met"],
        v["supports"].as_array().unwrap().len(),
        v["max_deflection"],
        v["max_ratio"],
        v["tree"]["nodes_visited"],
        v["seconds"]
    );
    assert_eq!(v["tolerance_met"], true, "{}", v["message"]);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    std::fs::remove_file(&svg).unwrap();
}

#[test]
fn sheet_validation_names_the_field() {
    let err = |f: &dyn Fn(&mut SheetFile)| {
        let mut s = small_sheet();
        s.validate().unwrap();
        f(&mut s);
        s.validate().unwrap_err().to_string()
    };
    type Case<'a> = (&'a dyn Fn(&mut SheetFile), &'a str);
    let cases: [Case; 7] = [
        (&|s| s.pressure = f64::NAN, "field `pressure`"),
        (
            &|s| s.loads[0].radius = Some(-1.0),
            "field `loads[0].radius`",
        ),
        (
            &|s| s.loads[0].radius = Some(f64::NAN),
            "field `loads[0].radius`",
        ),
        (
            &|s| {
                s.stay_out
                    .push(vec![[0.0, 0.0], [f64::NAN, 0.0], [5.0, 5.0]])
            },
            "field `stay_out[2][1]`: not a finite point",
        ),
        (
            &|s| s.stay_in.push(vec![[0.0, 0.0], [1.0, 0.0]]),
            "field `stay_in[0]`",
        ),
        (
            &|s| s.search.max_seconds = f64::NAN,
            "field `search.max_seconds`",
        ),
        (&|s| s.search.max_nodes = 0, "field `search`"),
    ];
    for (f, want) in cases {
        let e = err(f);
        assert!(e.contains(want), "{want}: {e}");
    }
    let e = err(&|s| {
        s.tolerance_regions.push(TolRegion {
            polygon: vec![[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]],
            tolerance: 0.0,
        })
    });
    assert!(e.contains("field `tolerance_regions[0].tolerance`"), "{e}");
}

#[test]
fn cli_unilateral_rejects_unknown_keys_and_nan_with_exit_2() {
    let text = std::fs::read_to_string(examples().join("sheet_small_bracket.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let dir = std::env::temp_dir().join(format!("fixel-unilateral-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |name: &str, text: &str| {
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_fixel"))
            .args(["unilateral", f.to_str().unwrap(), "--json", "--quiet"])
            .output()
            .unwrap();
        assert!(o.stdout.is_empty());
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    v["pressur"] = serde_json::json!(1.0);
    let (code, e) = run("typo.json", &v.to_string());
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("typo.json") && e.contains("field `pressur`"),
        "{e}"
    );
    v.as_object_mut().unwrap().remove("pressur");
    v["search"]["max_node"] = serde_json::json!(5);
    let (code, e) = run("search.json", &v.to_string());
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("field `search.max_node`"), "{e}");
    let toml = "outer = [[0.0, 0.0], [120.0, 0.0], [120.0, 80.0], [0.0, 80.0]]\n\
        jaw_radius = 3.0\ntolerance = 0.5\npressure = nan\nloads = []\n\
        [material]\nyoungs_modulus = 70000.0\npoisson_ratio = 0.33\nthickness = 2.0\n";
    let (code, e) = run("nan.toml", toml);
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("nan.toml") && e.contains("field `pressure`"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sheet meshed too finely for memory is refused before meshing, with the
/// estimate and the option that raises the limit (2M triangles of the small
/// bracket went past 8.5 GB and two minutes before this check).
#[test]
fn a_mesh_too_fine_for_memory_is_refused_before_meshing() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/parts/sheet_small_bracket.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    v["max_area"] = serde_json::json!(0.01);
    let f = std::env::temp_dir().join(format!("fixel-fine-sheet-{}.json", std::process::id()));
    std::fs::write(&f, v.to_string()).unwrap();
    let t = std::time::Instant::now();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(["unilateral", f.to_str().unwrap(), "--quiet", "--json"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("max_area") && err.contains("--max-memory"),
        "{err}"
    );
    assert!(err.contains("2080000 triangles"), "{err}");
    // the refusal is an estimate, not a build that failed
    assert!(t.elapsed().as_secs_f64() < 5.0);
    // a limit that allows it is taken (the estimate, 12.48 GB, is under 20)
    let sheet: fixel_host::sheet::SheetFile = serde_json::from_value(v).unwrap();
    let poly = sheet.polygon().unwrap();
    let mut roomy = sheet.clone();
    roomy.search.max_memory = 20.0;
    assert!(fixel_host::sheet::check_size(&roomy, &poly).is_ok());
    assert!(fixel_host::sheet::check_size(&sheet, &poly).is_err());
    std::fs::remove_file(&f).ok();
}

/// Issue 21.1: loads act, and are checked, where the sheet file writes
/// them. Each load point is a node of the plate mesh (it used to go to the
/// nearest node, up to half an element away), its tolerance circle has
/// nodes on it, `loads` reports every written load at its written point,
/// and a load outside the sheet or in a hole is an error, not moved.
#[test]
fn loads_act_and_are_checked_where_they_are_written() {
    let mut sheet = small_sheet();
    // points no mesh would have by chance, one on the free edge
    sheet.loads[0].p = [12.3456, 12.789];
    sheet.loads[1].p = [187.654, 107.321];
    let mut edge = sheet.loads[0].clone();
    edge.p = [101.234, 0.0];
    edge.tolerance = None;
    edge.radius = None;
    sheet.loads.push(edge);
    let mesh = sheet_mesh(&sheet).unwrap();
    let dist = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    for l in &sheet.loads {
        let d = mesh
            .nodes
            .iter()
            .map(|&n| dist(n, l.p))
            .fold(f64::INFINITY, f64::min);
        assert!(d <= 1e-9, "no node at {:?}: nearest {d}", l.p);
        if let Some(r) = l.radius {
            let on_circle = mesh
                .nodes
                .iter()
                .filter(|&&n| (dist(n, l.p) - r).abs() <= 1e-9 * r)
                .count();
            assert!(
                on_circle >= 4,
                "{on_circle} nodes on the zone circle of {:?}",
                l.p
            );
        }
    }
    let fx = plan(&sheet, &|_| {}, &|_| {}).unwrap();
    assert_eq!(fx.loads.len(), sheet.loads.len());
    for (c, l) in fx.loads.iter().zip(&sheet.loads) {
        assert_eq!(c.at.point, l.p);
        assert!(
            (c.at.ratio - c.at.deflection / c.at.tolerance).abs() <= 1e-12 * c.at.ratio.max(1.0)
        );
        if let Some(z) = &c.zone_worst {
            assert!(z.ratio >= c.at.ratio);
            assert!(dist(z.point, l.p) <= l.radius.unwrap() * (1.0 + 1e-12));
        }
        if fx.tolerance_met {
            assert!(
                c.at.ratio <= 1.0 && c.zone_worst.is_none_or(|z| z.ratio <= 1.0),
                "{c:?}"
            );
        }
    }
    // the JSON names them as issue 21 asks
    let v = serde_json::to_value(&fx).unwrap();
    for k in [
        "point",
        "deflection",
        "tolerance",
        "ratio",
        "zone_worst",
        "kind",
    ] {
        assert!(
            v["loads"][1].get(k).is_some(),
            "loads[1].{k}: {}",
            v["loads"][1]
        );
    }
    // outside the sheet, and inside a hole (40..80 × 40..80): errors
    for p in [[-5.0, 50.0], [60.0, 60.0]] {
        let mut bad = small_sheet();
        bad.loads[0].p = p;
        let e = plan(&bad, &|_| {}, &|_| {}).unwrap_err().to_string();
        assert!(
            e.contains("loads[0].p") && e.contains("outside the sheet"),
            "{e}"
        );
    }
}

/// Issue 21.3: pruning ends with a set from which no single support can be
/// removed. Pushing-only supports are not monotone (removing one can free
/// another), so the old single pass could leave a removable support: on
/// random valid supersets of the small bracket's sites it did (counted
/// here with that pass written out), and `prune` never does.
#[test]
fn pruned_support_sets_are_minimal() {
    use rand::seq::IndexedRandom;
    use rand::{Rng, SeedableRng};
    let sheet = small_sheet();
    let p2 = small_phase2(&sheet);
    let r0 = p2
        .free_deflection
        .iter()
        .zip(p2.tolerance.iter())
        .fold(0.0f64, |m, (u, t)| m.max(u.abs() / t));
    let (mut tried, mut old_left_removable) = (0, 0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    for scale in [0.1, 0.2, 0.4, 0.8] {
        let p = Phase2 {
            tolerance: p2.tolerance.iter().map(|t| t * scale * r0).collect(),
            sites: p2.sites.clone(),
            free_deflection: p2.free_deflection.clone(),
            compliance: p2.compliance.clone(),
            jaw_nodes: p2.jaw_nodes.clone(),
            positions: p2.positions.clone(),
        };
        let valid = |s: &[usize]| !s.is_empty() && p.evaluate(s, false).is_some_and(|e| e.ok());
        let one_pass = |set: &[usize]| {
            let mut cur = set.to_vec();
            let mut k = 0;
            while k < cur.len() {
                let mut t = cur.clone();
                t.remove(k);
                if valid(&t) {
                    cur = t;
                } else {
                    k += 1;
                }
            }
            cur
        };
        let removable = |s: &[usize]| {
            (0..s.len()).any(|k| {
                let mut t = s.to_vec();
                t.remove(k);
                valid(&t)
            })
        };
        let all: Vec<usize> = (0..p.sites.len()).collect();
        for _ in 0..200 {
            let n = rng.random_range(3..=16);
            let set: Vec<usize> = all.choose_multiple(&mut rng, n).copied().collect();
            if !valid(&set) {
                continue;
            }
            tried += 1;
            let pruned = prune(&p, &set);
            assert!(valid(&pruned), "{set:?} -> {pruned:?}");
            assert!(
                !removable(&pruned),
                "{set:?} -> {pruned:?}: a support can go"
            );
            assert_eq!(prune(&p, &pruned), pruned);
            old_left_removable += usize::from(removable(&one_pass(&set)));
        }
    }
    eprintln!("{tried} valid sets; one pass left a removable support in {old_left_removable}");
    assert!(tried >= 10, "{tried}");
    // seeded: the single pass fails on some of these sets
    assert!(old_left_removable > 0);
}

/// Issue 21.2 (part): a fixture found on the plan's mesh is re-solved on
/// two finer meshes (element size halved once and twice) with its supports
/// as nodes, and `tolerance_met` needs all three. On the door panel the
/// three agree, every written load and zone within tolerance; the re-check
/// also says "not met" for the supports less any one (which the minimal
/// set cannot spare on the plan's mesh either).
#[test]
fn fixtures_are_rechecked_on_a_finer_mesh() {
    for name in ["sheet_door_panel.json", "sheet_small_bracket.json"] {
        rechecked_on_finer_meshes(name);
    }
}

/// The checks of [`fixtures_are_rechecked_on_a_finer_mesh`] on one bundled sheet.
fn rechecked_on_finer_meshes(name: &str) {
    let sheet: SheetFile = load(&examples().join(name)).unwrap();
    let fx = plan(&sheet, &|_| {}, &|_| {}).unwrap();
    assert!(fx.tolerance_met && fx.minimal, "{:?}", fx.message);
    // the verdict on the default mesh and on at least two finer ones: the
    // same; and max |w|/tol settled to 5 % between the last two
    assert!(fx.refinement.len() >= 2 && fx.converged, "{:?}", fx.message);
    let n = fx.refinement.len();
    let (a, b) = (
        if n > 1 {
            fx.refinement[n - 2].max_ratio
        } else {
            fx.max_ratio
        },
        fx.refinement[n - 1].max_ratio,
    );
    assert!((a - b).abs() <= fixel_host::sheet::CONVERGED * b, "{a} {b}");
    let mut prev = fx.mesh;
    for (level, r) in fx.refinement.iter().enumerate() {
        assert!(r.tolerance_met && r.max_ratio <= 1.0, "{r:?}");
        assert_eq!(r.max_area, sheet.max_area() / 4f64.powi(level as i32 + 1));
        assert!(r.mesh[0] > prev[0] && r.mesh[1] > prev[1]);
        prev = r.mesh;
        assert_eq!(r.loads.len(), sheet.loads.len());
        for (c, l) in r.loads.iter().zip(&sheet.loads) {
            assert_eq!(c.at.point, l.p);
            assert!(c.at.ratio <= 1.0 && c.zone_worst.is_none_or(|z| z.ratio <= 1.0));
        }
    }
    let pr = fx.primary.as_ref().unwrap();
    let recheck = |s: &[[f64; 2]]| {
        fixel_host::sheet::recheck(&sheet, pr, s, 1)
            .unwrap()
            .unwrap()
    };
    assert_eq!(recheck(&fx.supports), fx.refinement[0]);
    for k in 0..fx.supports.len() {
        let mut less = fx.supports.clone();
        less.remove(k);
        assert!(
            !recheck(&less).tolerance_met,
            "support {k} of {} can go on the finer mesh",
            fx.supports.len()
        );
    }
}

/// Issue 21.2: the search breaks ties by where the sites are, never by
/// their order: the same sites listed in reverse give the same fixture, at
/// several tolerances (a symmetric plate makes exact ties).
#[test]
fn the_search_does_not_depend_on_the_order_of_the_sites() {
    let mut sheet = small_sheet();
    sheet.search.max_sites = 16;
    let p2 = small_phase2(&sheet);
    let m = p2.sites.len();
    let n = p2.free_deflection.len();
    let r0 = p2
        .free_deflection
        .iter()
        .zip(p2.tolerance.iter())
        .fold(0.0f64, |a, (u, t)| a.max(u.abs() / t));
    let reversed = |p: &Phase2| {
        let mut cm = vec![0.0; n * m];
        for i in 0..n {
            for c in 0..m {
                cm[i * m + c] = p.compliance[i * m + (m - 1 - c)];
            }
        }
        Phase2 {
            sites: p.sites.iter().rev().copied().collect(),
            free_deflection: p.free_deflection.clone(),
            compliance: cm,
            tolerance: p.tolerance.clone(),
            jaw_nodes: p.jaw_nodes.clone(),
            positions: p.positions.clone(),
        }
    };
    let mut found = 0;
    for scale in [0.05, 0.1, 0.2, 0.5] {
        let p = Phase2 {
            sites: p2.sites.clone(),
            free_deflection: p2.free_deflection.clone(),
            compliance: p2.compliance.clone(),
            tolerance: p2.tolerance.iter().map(|t| t * scale * r0).collect(),
            jaw_nodes: p2.jaw_nodes.clone(),
            positions: p2.positions.clone(),
        };
        let q = reversed(&p);
        let opts = SearchOpts {
            max_supports: 4,
            branching: 3,
            max_nodes: 100_000,
            max_seconds: 1e9,
            ..SearchOpts::default()
        };
        let places = |p: &Phase2| {
            let mut s = Search::new(p, opts, &|_| {});
            s.run().map(|set| {
                let mut xy: Vec<[f64; 2]> = set.iter().map(|&k| p.positions[p.sites[k]]).collect();
                xy.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
                xy
            })
        };
        let (a, b) = (places(&p), places(&q));
        assert_eq!(a, b, "tolerance scale {scale}");
        found += usize::from(a.is_some());
    }
    assert!(found >= 2, "{found}");
}

/// Issue 21.5: a point load and a point support at written points (no
/// grid's nodes) on a simply supported square plate, against the Navier
/// series: the support's reaction R makes w(s) = 0, so w(p) = P G(p, p) +
/// R G(p, s) with R = −P G(s, p) / G(s, s). The mesh has both points as
/// nodes (mesh_polygon_with, as the sheet's loads are); stated bound: < 3 %
/// on the finest of three meshes, the error falling.
#[test]
fn written_point_load_and_support_match_navier() {
    let (e, nu, t, load) = (1.0e4, 0.3, 0.1, 1.0);
    let d = e * t * t * t / (12.0 * (1.0 - nu * nu));
    let (p, s) = ([0.3137, 0.6421], [0.7102, 0.2893]);
    let g = |x: [f64; 2], y: [f64; 2]| navier_point(1.0, 1.0, 1.0, d, x, y, 301);
    let r = -load * g(s, p) / g(s, s);
    let exact = load * g(p, p) + r * g(p, s);
    let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mut errs = Vec::new();
    for max_area in [4e-3, 1e-3, 2.5e-4] {
        let mesh = mesh_polygon_with(&square, &[], &[p, s], max_area, 25.0).unwrap();
        let node = |q: [f64; 2]| mesh.nodes.iter().position(|&n| n == q).expect("a node");
        let (kp, ks) = (node(p), node(s));
        let plate = Plate::new(&mesh, e, nu, t);
        let mut f = vec![0.0; plate.ndof()];
        f[kp] = load;
        let mut fixed = plate.boundary_nodes();
        fixed.push(ks);
        let u = plate.factor(&fixed).unwrap().solve(&f);
        assert_eq!(u[ks], 0.0);
        errs.push(((u[kp] - exact) / exact).abs());
    }
    eprintln!("point load + point support at written points: relative errors {errs:?}");
    assert!(errs[2] < 0.03, "{errs:?}");
    assert!(errs[2] < errs[0], "{errs:?}");
}

/// A load a hair from the sheet's edge (1e-5 and 1.5e-4 mm on a 200 mm
/// bracket) is put onto the edge (a move under 1e-4 of the part's size)
/// instead of making sliver triangles that the mesh check refused.
#[test]
fn a_load_a_hair_from_the_edge_is_on_the_edge() {
    for y in [1e-5, 1.5e-4, 1e-3] {
        let mut sheet = small_sheet();
        sheet.loads[0].p = [100.0, y];
        let mesh = sheet_mesh(&sheet).unwrap_or_else(|e| panic!("{y}: {e}"));
        let d = mesh
            .nodes
            .iter()
            .map(|n| (n[0] - 100.0).hypot(n[1] - y))
            .fold(f64::INFINITY, f64::min);
        assert!(d <= y, "{y}: nearest node {d} away");
        let fx = plan(&sheet, &|_| {}, &|_| {}).unwrap();
        assert_eq!(fx.loads[0].at.point, [100.0, y]);
    }
}

/// Issue 21.5: a load between the nodes of the mesh the sheet would have
/// without it. Resolved where it is written, the plan puts a support under
/// it and meets the tolerance on every finer mesh; the same supports with
/// the load snapped to the nearest node of that mesh (what fixel did
/// before, up to half an element away) do not meet it, so the verdict
/// really comes from the written point.
#[test]
fn a_load_between_nodes_is_held_only_where_it_is_written() {
    let mut sheet = small_sheet();
    let mut bare = sheet.clone();
    bare.loads.truncate(1);
    let coarse = sheet_mesh(&bare).unwrap();
    let near = |q: [f64; 2]| {
        coarse
            .nodes
            .iter()
            .copied()
            .min_by(|a, b| {
                let d = |n: [f64; 2]| (n[0] - q[0]).hypot(n[1] - q[1]);
                d(*a).total_cmp(&d(*b))
            })
            .unwrap()
    };
    // the centroid of the triangle nearest (150, 100)
    let t = coarse
        .tris
        .iter()
        .map(|t| {
            t.iter().fold([0.0, 0.0], |s, &i| {
                [
                    s[0] + coarse.nodes[i][0] / 3.0,
                    s[1] + coarse.nodes[i][1] / 3.0,
                ]
            })
        })
        .min_by(|a, b| {
            let d = |n: [f64; 2]| (n[0] - 150.0).hypot(n[1] - 100.0);
            d(*a).total_cmp(&d(*b))
        })
        .unwrap();
    let q = near(t);
    let gap = (t[0] - q[0]).hypot(t[1] - q[1]);
    assert!(gap > 3.0, "{t:?} is {gap} from a node");
    sheet.loads[1].p = t;
    sheet.loads[1].tolerance = Some(0.005);
    sheet.loads[1].radius = Some(1.0);
    let fx = plan(&sheet, &|_| {}, &|_| {}).unwrap();
    assert!(fx.tolerance_met && fx.converged, "{:?}", fx.message);
    assert_eq!(fx.loads[1].at.point, t);
    assert!(fx.supports.contains(&t), "{:?}", fx.supports);
    let zone = fx.loads[1].zone_worst.unwrap();
    assert!(zone.ratio <= 1.0, "{zone:?}");
    for r in &fx.refinement {
        assert!(r.tolerance_met && r.loads[1].at.ratio <= 1.0, "{r:?}");
    }
    let mut snapped = sheet.clone();
    snapped.loads[1].p = q;
    let pr = fx.primary.clone().unwrap();
    let r = recheck(&snapped, &pr, &fx.supports, 0).unwrap().unwrap();
    eprintln!(
        "load {gap:.2} mm from a node: ratio {:.3} written, {:.3} snapped",
        fx.loads[1].at.ratio, r.loads[1].at.ratio
    );
    assert!(!r.tolerance_met && r.loads[1].at.ratio > 1.2, "{r:?}");
}

/// Issue 21.2: the worst point of a deflection map, when several are tied
/// (a symmetric part), is the one with the least x then y, whatever the
/// node order.
#[test]
fn tied_worst_points_are_named_by_position_not_node_order() {
    let points = [[5.0, 0.0], [1.0, 2.0], [1.0, 1.0], [3.0, -4.0]];
    let w = [0.5, -0.5, 0.5, 0.25];
    for order in [[0, 1, 2, 3], [2, 1, 0, 3], [3, 2, 1, 0], [1, 3, 0, 2]] {
        let p2 = Phase2 {
            sites: vec![],
            free_deflection: order
                .iter()
                .map(|&i| w[i] * (1.0 + 1e-14 * i as f64))
                .collect(),
            compliance: vec![],
            tolerance: vec![0.5; 4],
            jaw_nodes: vec![],
            positions: order.iter().map(|&i| points[i]).collect(),
        };
        let e = p2.evaluate(&[], true).unwrap();
        assert_eq!(p2.positions[e.worst_node], [1.0, 1.0], "{order:?}");
        assert!((e.ratio - 1.0).abs() <= 1e-12, "{}", e.ratio);
    }
}
