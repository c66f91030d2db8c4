//! Fixture design (Xiong §5): C-determinacy, the clamp test, D-optimal
//! locators against brute force, supports by rank-1 updates against full
//! recomputation, and the CLI on the bundled example parts.

use fixel_core::elastic::Elastic;
use fixel_core::{Verdict, Wrenches, closure};
use fixel_host::elastic::design::{DesignIn, analyse};
use std::process::Command;

fn example(name: &str) -> DesignIn {
    let p = format!("{}/../examples/design/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Candidate wrenches computed here by hand: planar (n, (p − c) × n).
fn planar_wrench(p: &[f64], n: &[f64], c: [f64; 2]) -> Vec<f64> {
    let (x, y) = (p[0] - c[0], p[1] - c[1]);
    vec![n[0], n[1], x * n[1] - y * n[0]]
}

fn det3(a: &[Vec<f64>]) -> f64 {
    a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[1][0] * (a[0][1] * a[2][2] - a[0][2] * a[2][1])
        + a[2][0] * (a[0][1] * a[1][2] - a[0][2] * a[1][1])
}

#[test]
fn planar_box_design_is_d_optimal_c_determinate_and_closed() {
    let inp = example("box.json");
    let r = analyse(&inp, false).unwrap();
    assert!(r.found, "{:?}", r.reason);
    let d = r.design.unwrap();
    let c = [2.0, 1.0];
    let w: Vec<Vec<f64>> = inp
        .candidates
        .iter()
        .map(|k| planar_wrench(&k.p, &k.n, c))
        .collect();
    // Brute force: the largest |det| over all triples (hand-built wrenches).
    let m = w.len();
    let mut best = 0.0f64;
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                best = best.max(det3(&[w[i].clone(), w[j].clone(), w[k].clone()]).abs());
            }
        }
    }
    let chosen = det3(&d.locators.iter().map(|&i| w[i].clone()).collect::<Vec<_>>()).abs();
    assert!((chosen - d.locating_score).abs() < 1e-12);
    // The best score is taken unless that locator set admits no clamp.
    if d.locator_sets_skipped == 0 {
        assert!((chosen - best).abs() < 1e-12, "{chosen} vs {best}");
    }
    assert!(chosen > 0.0 && d.c_determinate);
    // Clamp test: −p = G_L λ with λ > 0, solved by Cramer's rule.
    let gl: Vec<Vec<f64>> = d.locators.iter().map(|&i| w[i].clone()).collect();
    let p: Vec<f64> = w[d.clamp].iter().map(|x| -x).collect();
    let dl = det3(&gl);
    for k in 0..3 {
        let mut t = gl.clone();
        t[k] = p.clone();
        assert!(det3(&t) / dl > 0.0, "clamp coefficient {k}");
    }
    // The fixture is (form) closed, checked by fixel-core's closure LP.
    let cols: Vec<&[f64]> = d.fixture.iter().map(|&i| &w[i][..]).collect();
    let g: Wrenches<f64, 16> = Wrenches::from_raw(&cols).unwrap();
    let cl = closure(&g).unwrap();
    assert_eq!(cl.verdict, Verdict::Form);
    assert_eq!(d.closure, "form");
    // Supports: rank-1 updates equal the full recomputation; supports push
    // under every task load, nothing lifts off, and the motion shrinks.
    assert!(!d.supports.is_empty());
    for s in &d.supports {
        assert!(s.update_residual < 1e-10, "{}", s.update_residual);
        assert!(s.forces.iter().all(|f| *f >= 0.0));
        assert!(s.gain > 0.0);
    }
    for l in &d.loads {
        assert!(l.all_contacts_push);
        assert!(l.motion_norm[1] < l.motion_norm[0]);
    }
    // Independent: total forces = preload + K Gᵀ-response of a fresh Elastic.
    let k = vec![1.0; d.fixture.len()];
    let e: Elastic<f64, 16> = Elastic::new(&g, &k).unwrap();
    for l in &d.loads {
        let ls = e.effective_forces(&l.wrench).unwrap();
        for (i, t) in l.total_forces.iter().enumerate() {
            assert!((d.preload[i] + ls[i] - t).abs() < 1e-10);
        }
        // Equilibrium: G λ = −w.
        for row in 0..3 {
            let s: f64 = l
                .total_forces
                .iter()
                .zip(&cols)
                .map(|(f, c)| f * c[row])
                .sum();
            assert!((s + l.wrench[row]).abs() < 1e-10);
        }
    }
    // The clamp pushes with the requested clamp force.
    assert!((d.preload[3] - 2.0).abs() < 1e-12);
}

#[test]
fn spatial_box_design_is_c_determinate() {
    let r = analyse(&example("box3d.json"), false).unwrap();
    assert!(r.found, "{:?}", r.reason);
    let d = r.design.unwrap();
    assert_eq!(d.dim, 6);
    assert!(d.c_determinate);
    assert!(d.closure == "form" || d.closure == "relative");
    assert_eq!(d.locators.len(), 6);
    assert!(d.exhaustive);
    for s in &d.supports {
        assert!(s.update_residual < 1e-10);
    }
}

#[test]
fn design_says_why_when_no_fixture_exists() {
    // Cylinder: radial frictionless sites span rank 4 < 6.
    let r = analyse(&example("cylinder.json"), false).unwrap();
    assert!(!r.found);
    assert!(r.reason.unwrap().contains("rank 4"));
    // A square with locators only on two sides: rank 3 possible, but no clamp
    // site in −int R(G_L) (every candidate pushes in +x or +y).
    let inp: DesignIn = serde_json::from_str(
        r#"{"candidates": [{"p":[0.2,0],"n":[0,1]},{"p":[0.8,0],"n":[0,1]},{"p":[0,0.3],"n":[1,0]},{"p":[0,0.7],"n":[1,0]}]}"#,
    )
    .unwrap();
    let r = analyse(&inp, false).unwrap();
    assert!(!r.found);
    assert!(r.reason.unwrap().contains("no clamp site"));
}

#[test]
fn cli_design_json_and_svg() {
    let file = format!("{}/../examples/design/box.json", env!("CARGO_MANIFEST_DIR"));
    let svg = std::env::temp_dir().join(format!("fixel-design-{}.svg", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(["design", &file, "--json", "--svg", svg.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["found"], true);
    assert!(v["locators"].as_array().unwrap().len() == 3);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.contains("polygon"));
    let _ = std::fs::remove_file(svg);
}

#[test]
fn normalize_scales_candidate_normals_and_errors_name_the_candidate() {
    let unit = example("box.json");
    let mut scaled = unit.clone();
    for c in &mut scaled.candidates {
        for x in &mut c.n {
            *x *= 3.0;
        }
    }
    let a = analyse(&unit, false).unwrap().design.unwrap();
    let b = analyse(&scaled, true).unwrap().design.unwrap();
    assert_eq!(a.locators, b.locators);
    assert_eq!(a.clamp, b.clamp);
    assert!((a.locating_score - b.locating_score).abs() < 1e-12);
    let e = analyse(&scaled, false).unwrap_err().to_string();
    assert!(
        e.contains("field `candidates[0].n`") && e.contains("--normalize"),
        "{e}"
    );
    let mut short = unit.clone();
    short.stiffness = Some(fixel_host::elastic::analysis::PerWrench::Each(vec![1.0]));
    let e = analyse(&short, false).unwrap_err().to_string();
    assert!(
        e.contains("field `stiffness`") && e.contains("one per candidate"),
        "{e}"
    );
}
