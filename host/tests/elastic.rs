//! Host side of elastic grasps: polytopes (vertex enumeration, volume,
//! slices) checked by hand, by Monte Carlo, by a second formula (clipping,
//! vol F = det Ks · vol D), the §4.5 cylinder, and the `fixel elastic` CLI.

use fixel_host::elastic::analysis::{ElasticIn, PerWrench, analyse};
use fixel_host::elastic::polytope::{Polytope, clip, shoelace};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::process::Command;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn input(text: &str) -> ElasticIn {
    serde_json::from_str(text).unwrap()
}

fn example(name: &str) -> ElasticIn {
    let path = format!("{}/../examples/elastic/{name}", env!("CARGO_MANIFEST_DIR"));
    input(&std::fs::read_to_string(path).unwrap())
}

/// Determinant by plain Gaussian elimination (independent of fixel-core).
fn det(mut a: Vec<Vec<f64>>) -> f64 {
    let n = a.len();
    let mut d = 1.0;
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        if a[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            a.swap(p, c);
            d = -d;
        }
        d *= a[c][c];
        let (upper, lower) = a.split_at_mut(c + 1);
        let pivot = &upper[c];
        for row in lower.iter_mut().take(n - c - 1) {
            let f = row[c] / pivot[c];
            for (x, p) in row[c..n].iter_mut().zip(&pivot[c..n]) {
                *x -= f * p;
            }
        }
    }
    d
}

/// Monte Carlo volume of {a·x ≤ b} inside the box [lo, hi]; returns (estimate, 4σ).
fn monte_carlo(
    a: &[Vec<f64>],
    b: &[f64],
    lo: &[f64],
    hi: &[f64],
    n: usize,
    seed: u64,
) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k = lo.len();
    let boxv: f64 = (0..k).map(|i| hi[i] - lo[i]).product();
    let mut hit = 0usize;
    let mut x = vec![0.0; k];
    for _ in 0..n {
        for i in 0..k {
            x[i] = rng.random_range(lo[i]..hi[i]);
        }
        if a.iter()
            .zip(b)
            .all(|(r, bi)| r.iter().zip(&x).map(|(p, q)| p * q).sum::<f64>() <= *bi)
        {
            hit += 1;
        }
    }
    let p = hit as f64 / n as f64;
    (p * boxv, 4.0 * (p * (1.0 - p) / n as f64).sqrt() * boxv)
}

fn bbox(v: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let k = v[0].len();
    let lo = (0..k)
        .map(|i| v.iter().map(|x| x[i]).fold(f64::MAX, f64::min))
        .collect();
    let hi = (0..k)
        .map(|i| v.iter().map(|x| x[i]).fold(f64::MIN, f64::max))
        .collect();
    (lo, hi)
}

const P4: &str =
    r#"{"wrenches": [[0,1,0],[0,1,1],[1,0,0],[-1,-2,-1]], "stiffness": 1.0, "preload": [1,1,1,1]}"#;

#[test]
fn planar_p1_p4_d0_is_the_hand_computed_simplex() {
    // D0 = {d : P_i·d ≤ 1}: vertices solved by hand from three equalities each.
    let r = analyse(&input(P4), false).unwrap();
    let d0 = r.motion_polytope.unwrap();
    let expect = [
        [1.0, 1.0, 0.0],
        [-3.0, 1.0, 0.0],
        [1.0, 1.0, -4.0],
        [1.0, -3.0, 4.0],
    ];
    assert_eq!(d0.vertices.len(), 4);
    for e in expect {
        assert!(
            d0.vertices
                .iter()
                .any(|v| v.iter().zip(e).all(|(a, b)| close(*a, b, 1e-12))),
            "{e:?}"
        );
    }
    // |det[v2−v1, v3−v1, v4−v1]| / 3! = 64/6.
    assert!(close(d0.volume, 32.0 / 3.0, 1e-12), "{}", d0.volume);
    assert_eq!(d0.facets.len(), 4);
    // Each facet is the lift-off of one contact and holds the 3 vertices off its opposite one.
    for f in &d0.facets {
        assert_eq!(f.vertices.len(), 3);
    }
    // F0 = Ks D0: vol F0 = det(Ks) vol D0 (Prop. 8), det by independent elimination.
    let alp = r.load_polytope.unwrap();
    let dks = det(r.stiffness_matrix.clone());
    assert!(
        close(alp.volume, dks * d0.volume, 1e-10),
        "{} vs {}",
        alp.volume,
        dks * d0.volume
    );
    // Every ALP vertex is Ks times a D0 vertex.
    for v in &d0.vertices {
        let w: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| r.stiffness_matrix[i][j] * v[j]).sum())
            .collect();
        assert!(
            alp.vertices
                .iter()
                .any(|u| u.iter().zip(&w).all(|(a, b)| close(*a, *b, 1e-10)))
        );
    }
}

#[test]
fn volumes_agree_with_monte_carlo() {
    // D0 ∩ D1 of the planar grasp with force limit 2.5 (a non-simplex polytope)
    // and the cylinder's 4-D D0, against a sampled estimate.
    let mut inp = input(P4);
    inp.force_limit = Some(fixel_host::elastic::analysis::PerWrench::All(2.5));
    let r = analyse(&inp, false).unwrap();
    let d = r.limited_motion_polytope.unwrap();
    assert!(d.vertices.len() > 4);
    // Half-spaces in the original coordinates (rank 3 = n here): P_i·d ≤ 1, −P_i·d ≤ 1.5.
    let p = [
        [0.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 0.0],
        [-1.0, -2.0, -1.0],
    ];
    let mut a = Vec::new();
    let mut b = Vec::new();
    for q in p {
        a.push(q.to_vec());
        b.push(1.0);
        a.push(q.iter().map(|x| -x).collect());
        b.push(1.5);
    }
    let (lo, hi) = bbox(&d.vertices);
    let (mc, sig) = monte_carlo(&a, &b, &lo, &hi, 400_000, 1);
    assert!((mc - d.volume).abs() <= sig, "{mc} ± {sig} vs {}", d.volume);

    let r = analyse(&example("cylinder_g2.json"), false).unwrap();
    let d0 = r.motion_polytope.unwrap();
    assert_eq!(d0.dim, 4);
    // Cylinder D0 in its own 4 coordinates (fx, fy, mx, my rows of G): raw 4-D twins.
    let g: Vec<Vec<f64>> = (0..5)
        .map(|i| {
            let t = (72.0 * i as f64).to_radians();
            let z = [
                0.0,
                0.6180339887498949 * 2.0,
                0.6180339887498949 * 2.0,
                0.0,
                2.0,
            ][i];
            vec![-t.cos(), -t.sin(), z * t.sin(), -z * t.cos()]
        })
        .collect();
    let raw = serde_json::json!({"wrenches": g, "stiffness": 1.0, "preload": [1,1,1,1,1]});
    let r4 = analyse(&serde_json::from_value(raw).unwrap(), false).unwrap();
    let v4 = r4.motion_polytope.unwrap();
    assert!(
        close(v4.volume, d0.volume, 1e-9),
        "{} vs {}",
        v4.volume,
        d0.volume
    );
    let (lo, hi) = bbox(&v4.vertices);
    let bb: Vec<f64> = vec![1.0; 5];
    let (mc, sig) = monte_carlo(&g, &bb, &lo, &hi, 400_000, 2);
    assert!(
        (mc - v4.volume).abs() <= sig,
        "{mc} ± {sig} vs {}",
        v4.volume
    );
}

#[test]
fn polytope_volume_hand_cases_and_rotation_invariance() {
    // Cube [−1, 1]^k: 2^k; cross-polytope Σ|x_i| ≤ 1: 2^k / k!.
    for k in 1..=5usize {
        let mut a = Vec::new();
        for i in 0..k {
            for s in [1.0, -1.0] {
                let mut r = vec![0.0; k];
                r[i] = s;
                a.push(r);
            }
        }
        let p = Polytope::from_halfspaces(&a, &vec![1.0; 2 * k], k).unwrap();
        assert_eq!(p.vertices.len(), 1 << k);
        assert!(close(p.volume(), 2f64.powi(k as i32), 1e-12));
        let mut a = Vec::new();
        for m in 0..(1usize << k) {
            a.push(
                (0..k)
                    .map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 })
                    .collect::<Vec<f64>>(),
            );
        }
        let p = Polytope::from_halfspaces(&a, &vec![1.0; 1 << k], k).unwrap();
        let fact: f64 = (1..=k).map(|x| x as f64).product();
        assert!(
            close(p.volume(), 2f64.powi(k as i32) / fact, 1e-12),
            "k={k} {}",
            p.volume()
        );
    }
    // Random 3-D polytopes: volume is invariant under a rotation, and matches Monte Carlo.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for trial in 0..3 {
        let a: Vec<Vec<f64>> = (0..9)
            .map(|_| {
                let v: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
                let l = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                v.iter().map(|x| x / l).collect()
            })
            .collect();
        let b: Vec<f64> = (0..9).map(|_| rng.random_range(0.5..1.5)).collect();
        let Ok(p) = Polytope::from_halfspaces(&a, &b, 3) else {
            continue;
        };
        let (c, s) = (0.6f64, 0.8f64);
        let rot = |v: &Vec<f64>| vec![c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]];
        let ar: Vec<Vec<f64>> = a.iter().map(rot).collect();
        let pr = Polytope::from_halfspaces(&ar, &b, 3).unwrap();
        assert!(close(p.volume(), pr.volume(), 1e-10));
        let (lo, hi) = bbox(&p.vertices);
        let (mc, sig) = monte_carlo(&a, &b, &lo, &hi, 200_000, 10 + trial);
        assert!(
            (mc - p.volume()).abs() <= sig,
            "{mc} ± {sig} vs {}",
            p.volume()
        );
    }
}

/// The slice polygon by clipping a large square with every constraint.
fn clipped_area(r: &fixel_host::elastic::analysis::Report, axes: [usize; 2]) -> f64 {
    let big = 1e3;
    let mut poly = vec![[-big, -big], [big, -big], [big, big], [-big, big]];
    let m = r.wrenches;
    for i in 0..m {
        let row = &r.response_rows[i];
        let (ax, ay) = (row[axes[0]], row[axes[1]]);
        poly = clip(&poly, [-ax, -ay], r.preload[i]);
        if let Some(l) = r.force_limits[i] {
            poly = clip(&poly, [ax, ay], l - r.preload[i]);
        }
    }
    shoelace(&poly)
}

#[test]
fn cylinder_alp_slice_two_ways_and_independent_of_z() {
    // §4.5: K = I, λ0 = 1, λ̄ = 4, loads in (fx, fy) at zero moment.
    let r2 = analyse(&example("cylinder_g2.json"), false).unwrap();
    let s2 = r2.load_slice.clone().unwrap();
    let area = s2.area.unwrap();
    assert!(
        close(area, clipped_area(&r2, [0, 1]), 1e-9),
        "{area} vs clip"
    );
    // Monte Carlo on the same slice.
    let mut a = Vec::new();
    let mut b = Vec::new();
    for i in 0..5 {
        let row = &r2.response_rows[i];
        a.push(vec![-row[0], -row[1]]);
        b.push(1.0);
        a.push(vec![row[0], row[1]]);
        b.push(3.0);
    }
    let (lo, hi) = bbox(&s2.vertices);
    let (mc, sig) = monte_carlo(&a, &b, &lo, &hi, 400_000, 3);
    assert!((mc - area).abs() <= sig);
    // Every edge names the contact bound that carries it.
    assert!(s2.edges.iter().all(|e| e.contact.is_some()));
    // Same pattern at half the height: the force slice is identical
    // (ALGORITHMS.md §2.8: z only scales the moment rows).
    let mut inp = example("cylinder_g2.json");
    for c in inp.grasp.contacts.as_mut().unwrap() {
        c.p[2] *= 0.5;
    }
    let r1 = analyse(&inp, false).unwrap();
    let s1 = r1.load_slice.unwrap();
    assert!(close(s1.area.unwrap(), area, 1e-10));
    assert_eq!(s1.vertices.len(), s2.vertices.len());
    // But the 4-D ALP volume scales with z² per moment row: s⁻²… F ⊂ R^4 has
    // moment coordinates scaled by s, so vol F(z/2) = vol F(z) / 4.
    assert!(close(
        r1.load_polytope.unwrap().volume * 4.0,
        r2.load_polytope.unwrap().volume,
        1e-9
    ));
}

#[test]
fn capacity_equals_the_slice_boundary_along_each_direction() {
    // t*(u) from the closed form must be where the ray t·u leaves the slice polygon.
    let r = analyse(&example("cylinder_g2.json"), false).unwrap();
    let s = r.load_slice.unwrap();
    let n = s.vertices.len();
    for c in r
        .load_capacity
        .iter()
        .filter(|c| c.direction[2..].iter().all(|x| *x == 0.0))
    {
        let u = [c.direction[0], c.direction[1]];
        if u == [0.0, 0.0] {
            continue;
        }
        // Ray–polygon exit by edge intersection.
        let mut t_exit = f64::INFINITY;
        for i in 0..n {
            let (p, q) = (&s.vertices[i], &s.vertices[(i + 1) % n]);
            let e = [q[0] - p[0], q[1] - p[1]];
            let den = u[0] * e[1] - u[1] * e[0];
            if den.abs() < 1e-14 {
                continue;
            }
            let t = (p[0] * e[1] - p[1] * e[0]) / den;
            let sp = (u[0] * p[1] - u[1] * p[0]) / -den;
            if t > 0.0 && (-1e-9..=1.0 + 1e-9).contains(&sp) {
                t_exit = t_exit.min(t);
            }
        }
        assert!(
            close(t_exit, c.scale.unwrap(), 1e-9),
            "{t_exit} vs {:?}",
            c.scale
        );
    }
}

#[test]
fn invariances_of_the_report() {
    // Scaling all stiffnesses by s: Ks scales by s, effective forces and ALP do
    // not change, D0 shrinks by 1/s per axis (ε0 = λ0/k).
    let base = analyse(&example("planar4.json"), false).unwrap();
    let mut inp = example("planar4.json");
    inp.stiffness = fixel_host::elastic::analysis::PerWrench::All(3.0);
    let r = analyse(&inp, false).unwrap();
    for (a, b) in base
        .effective_forces
        .unwrap()
        .iter()
        .zip(r.effective_forces.unwrap())
    {
        assert!(close(*a, b, 1e-12));
    }
    assert!(close(
        base.load_polytope.unwrap().volume,
        r.load_polytope.unwrap().volume,
        1e-10
    ));
    assert!(close(
        base.motion_polytope.unwrap().volume / 27.0,
        r.motion_polytope.unwrap().volume,
        1e-10
    ));
    assert!(close(
        base.stiffness_matrix[0][0] * 3.0,
        r.stiffness_matrix[0][0],
        1e-12
    ));
    // Reordering the wrenches permutes the forces and leaves the sets alone.
    let inp = input(
        r#"{"wrenches": [[1,0,0],[0,1,0],[-1,-2,-1],[0,1,1]], "stiffness": 1.0, "preload": [1,1,1,1],
            "force_limit": 4.0, "wrench": [0.2,0.1,0.0], "slice": ["0","1"]}"#,
    );
    let p = analyse(&inp, false).unwrap();
    let b = analyse(&example("planar4.json"), false).unwrap();
    let (fb, fp) = (b.total_forces.unwrap(), p.total_forces.unwrap());
    for (i, j) in [(0, 1), (1, 3), (2, 0), (3, 2)] {
        assert!(close(fb[i], fp[j], 1e-12));
    }
    assert!(close(
        b.load_slice.unwrap().area.unwrap(),
        p.load_slice.unwrap().area.unwrap(),
        1e-12
    ));
}

fn fixel(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

/// A temporary input file, removed when dropped (after the run that read it).
struct Tmp(String);

impl std::ops::Deref for Tmp {
    type Target = str;
    fn deref(&self) -> &str {
        &self.0
    }
}

impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn write_tmp(name: &str, text: &str) -> Tmp {
    let p = std::env::temp_dir().join(format!("fixel-elastic-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    Tmp(p.display().to_string())
}

#[test]
fn cli_reports_the_contract_fields_and_an_svg() {
    let file = format!(
        "{}/../examples/elastic/cylinder_g2.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let svg = std::env::temp_dir().join(format!("fixel-elastic-{}.svg", std::process::id()));
    let (code, out, err) = fixel(&["elastic", &file, "--json", "--svg", svg.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for f in [
        "stiffness_matrix",
        "effective_forces",
        "total_forces",
        "in_tolerable_motion",
        "in_allowable_load",
        "load_capacity",
        "d0",
        "alp_slice",
    ] {
        assert!(!v[f].is_null(), "{f}");
    }
    assert!(v["d0"]["volume"].as_f64().unwrap() > 0.0);
    assert!(v["alp_slice"]["area"].as_f64().unwrap() > 0.0);
    assert!(v["load_capacity"][0]["limiting_contact"].is_u64());
    // Total = preload + effective.
    for i in 0..5 {
        let t = v["total_forces"][i].as_f64().unwrap();
        let e = v["effective_forces"][i].as_f64().unwrap();
        assert!(close(t, 1.0 + e, 1e-12));
    }
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.contains("lift-off"));
    let _ = std::fs::remove_file(svg);
}

#[test]
fn cli_errors_name_the_problem() {
    // Not relatively form closed (two parallel pushes).
    let f = write_tmp(
        "open.json",
        r#"{"wrenches": [[1,0],[1,1]], "stiffness": 1.0, "preload": [1,1]}"#,
    );
    let (code, _, err) = fixel(&["elastic", &f, "--json"]);
    assert_eq!(code, 2);
    assert!(err.contains("not relatively form closed"), "{err}");
    // Preload out of equilibrium.
    let f = write_tmp(
        "unbal.json",
        r#"{"wrenches": [[0,1,0],[0,1,1],[1,0,0],[-1,-2,-1]], "stiffness": 1.0, "preload": [1,2,1,1]}"#,
    );
    let (code, _, err) = fixel(&["elastic", &f, "--json"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("not in equilibrium") && err.contains("preload"),
        "{err}"
    );
    // The paper's printed G1 ratio 0.62 with λ0 = 1 is not in equilibrium either.
    let cols: Vec<Vec<f64>> = (0..5)
        .map(|i| {
            let t = (72.0 * i as f64).to_radians();
            let z = [0.0, 1.0, 0.62, 0.62, 1.0][i];
            vec![t.cos(), t.sin(), -z * t.sin(), z * t.cos()]
        })
        .collect();
    let f = write_tmp(
        "g1.json",
        &serde_json::json!({"wrenches": cols, "stiffness": 1.0, "preload": [1,1,1,1,1]})
            .to_string(),
    );
    let (code, _, err) = fixel(&["elastic", &f, "--json"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not in equilibrium"), "{err}");
    // Singular Ks: stiffnesses spanning ~1e300.
    let f = write_tmp(
        "sing.json",
        r#"{"wrenches": [[1,0],[0,1],[-1,-1]], "stiffness": [1e-300, 1e-300, 1.0], "preload": [1,1,1]}"#,
    );
    let (code, _, err) = fixel(&["elastic", &f, "--json"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("stiffness"), "{err}");
    // A load outside span G (axial force on the cylinder), a bad slice axis.
    let base: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!(
            "{}/../examples/elastic/cylinder_g2.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
    .unwrap();
    let mut v = base.clone();
    v["wrench"] = serde_json::json!([0, 0, 1, 0, 0, 0]);
    let (code, _, err) = fixel(&[
        "elastic",
        &write_tmp("axial.json", &v.to_string()),
        "--json",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("field `wrench`") && err.contains("span"),
        "{err}"
    );
    let mut v = base;
    v["slice"] = serde_json::json!(["fx", "fz"]);
    let (code, _, err) = fixel(&["elastic", &write_tmp("sl.json", &v.to_string()), "--json"]);
    assert_eq!(code, 2);
    assert!(err.contains("field `slice`"), "{err}");
}

#[test]
fn cli_errors_name_the_field_inside_the_grasp_and_reject_unknown_keys() {
    // Behind serde's flatten the grasp's own fields would lose their path.
    let cases = [
        (
            "p.json",
            r#"{"contacts": [{"p": [0, "a"], "n": [1, 0]}], "stiffness": 1}"#,
            "field `contacts[0].p[1]`",
        ),
        (
            "n.json",
            r#"{"contacts": [{"p": [0, 0], "nn": [1, 0]}], "stiffness": 1}"#,
            "field `contacts[0].nn`",
        ),
        (
            "typo.json",
            r#"{"wrenches": [[1,0],[-1,0],[0,1],[0,-1]], "stiffness": 1, "stifness": 2}"#,
            "field `stifness`: unknown field",
        ),
        (
            "kind.json",
            r#"{"wrenches": [[1,0],[-1,0],[0,1],[0,-1]], "stiffness": "stiff"}"#,
            "field `stiffness`: expected a number or a list of numbers",
        ),
        (
            "pre.json",
            r#"{"wrenches": [[1,0],[-1,0],[0,1],[0,-1]], "stiffness": 1, "preload": {"x": 1}}"#,
            "field `preload`: expected a list of forces",
        ),
        (
            "nan.toml",
            "stiffness = 1.0\n[[contacts]]\np = [0.0, nan]\nn = [1.0, 0.0]\n",
            "field `contacts[0]`",
        ),
    ];
    for (name, text, want) in cases {
        let f = write_tmp(name, text);
        let (code, out, err) = fixel(&["elastic", &f, "--json"]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(&*f) && err.contains(want), "{name}: {err}");
        assert!(out.is_empty(), "{name}: {out}");
    }
    // `description` is a field (free text).
    let f = write_tmp(
        "ok.json",
        r#"{"description": "y", "wrenches": [[1,0],[-1,0],[0,1],[0,-1]], "stiffness": 1}"#,
    );
    let (code, _, err) = fixel(&["elastic", &f, "--json"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn the_list_of_known_keys_is_the_list_of_fields() {
    // Every field serializes (options as null), so the keys of a serialized
    // input are exactly its fields: KEYS must name each once.
    let v = serde_json::to_value(input(r#"{"wrenches": [[1]], "stiffness": 1}"#)).unwrap();
    let mut fields: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    let mut keys = fixel_host::elastic::analysis::KEYS.to_vec();
    fields.sort_unstable();
    keys.sort_unstable();
    assert_eq!(fields, keys);
}

/// What limits the load capacity of a symmetric grasp must not depend on
/// the last bits of the arithmetic: the cylinder grasp's contacts lift off
/// or reach their limit together along several axes, and the limit named
/// for each is the same when every stiffness is changed by a few units of
/// rounding (which leaves the mathematical ties in place).
#[test]
fn tied_capacity_limits_do_not_depend_on_rounding() {
    let names = |e: &ElasticIn| {
        let r = analyse(e, true).unwrap();
        r.load_capacity
            .iter()
            .map(|c| (c.limiting_wrench, c.limit, c.scale))
            .collect::<Vec<_>>()
    };
    for file in ["cylinder_auto.json", "cylinder_g2.json"] {
        let base = example(file);
        let want = names(&base);
        for f in [
            1.0 + 2f64.powi(-52),
            1.0 - 2f64.powi(-52),
            1.0 + 3.0 * 2f64.powi(-50),
        ] {
            let mut e = base.clone();
            e.stiffness = match &e.stiffness {
                PerWrench::All(k) => PerWrench::All(k * f),
                PerWrench::Each(v) => PerWrench::Each(v.iter().map(|k| k * f).collect()),
            };
            for (a, b) in want.iter().zip(names(&e)) {
                assert_eq!((a.0, a.1), (b.0, b.1), "{file}, stiffness × {f}");
                let (sa, sb) = (a.2.unwrap_or(0.0), b.2.unwrap_or(0.0));
                assert!(close(sa, sb, 1e-13), "{file}: scale {sa} vs {sb}");
            }
        }
    }
}
