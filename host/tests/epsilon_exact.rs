//! The host's hull epsilon (`rigid::hull`) against an exact reference on
//! 10,000 wrench sets, many of them degenerate or nearly so.
//!
//! The reference is independent of the hull: every d-subset of integer
//! points spans a candidate plane whose integer normal comes from exact
//! cofactors (i128, fraction-free elimination), a plane is a facet plane
//! when no point is strictly on both sides (exact signs), and ε is the
//! least distance of the origin to one (zero when the origin is on or
//! outside a facet plane, or the points span less than d dimensions). Only
//! that final distance is rounded, once.
//!
//! Documented tolerance: |ε_hull − ε_exact| ≤ 4 · `hull::TOLERANCE` · s,
//! s the largest |coordinate|, and the reported direction's plane supports
//! the set at the reported distance within the same band.

mod support;

use fixel_host::rigid::hull;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use support::{sphere_contacts, unit};

type P = [i64; 6];

/// det of the top-left n × n of `m` by Bareiss' fraction-free elimination
/// (every intermediate is a minor of `m`, so it stays exact in i128).
fn det(mut m: [[i128; 6]; 6], n: usize) -> i128 {
    let mut sign = 1;
    let mut prev = 1i128;
    for k in 0..n {
        if m[k][k] == 0 {
            let Some(r) = (k + 1..n).find(|&r| m[r][k] != 0) else {
                return 0;
            };
            m.swap(k, r);
            sign = -sign;
        }
        for i in k + 1..n {
            for j in k + 1..n {
                m[i][j] = (m[i][j] * m[k][k] - m[i][k] * m[k][j]) / prev;
            }
        }
        prev = m[k][k];
    }
    sign * m[n - 1][n - 1]
}

/// The normal of the plane through the d points `s` (zero when they are
/// affinely dependent): the cofactors of their difference matrix.
fn normal(pts: &[P], s: &[usize], d: usize) -> [i128; 6] {
    let o = pts[s[0]];
    let rows: Vec<[i128; 6]> = s[1..]
        .iter()
        .map(|&i| std::array::from_fn(|k| (pts[i][k] - o[k]) as i128))
        .collect();
    std::array::from_fn(|j| {
        if j >= d {
            return 0;
        }
        let mut m = [[0i128; 6]; 6];
        for (r, row) in rows.iter().enumerate() {
            let mut c = 0;
            for (k, &x) in row.iter().enumerate().take(d) {
                if k != j {
                    m[r][c] = x;
                    c += 1;
                }
            }
        }
        let v = det(m, d - 1);
        if j % 2 == 0 { v } else { -v }
    })
}

/// The exact epsilon (one rounding at the end) of integer points in d-D.
fn exact_epsilon(pts: &[P], d: usize) -> f64 {
    let m = pts.len();
    let mut best = f64::INFINITY;
    let mut idx: Vec<usize> = (0..d).collect();
    if m < d {
        return 0.0;
    }
    let dot = |a: &[i128; 6], q: &P| (0..d).map(|k| a[k] * q[k] as i128).sum::<i128>();
    loop {
        let a = normal(pts, &idx, d);
        if a.iter().any(|&x| x != 0) {
            let b = dot(&a, &pts[idx[0]]);
            let (mut pos, mut neg) = (false, false);
            for q in pts {
                let s = dot(&a, q) - b;
                pos |= s > 0;
                neg |= s < 0;
            }
            if !pos && !neg {
                return 0.0; // all on one plane: no interior
            }
            if !(pos && neg) {
                // the points on the ≤ side: a·x ≤ b
                let (a, b) = if pos { (a.map(|x| -x), -b) } else { (a, b) };
                if b <= 0 {
                    return 0.0; // the origin is on or beyond a facet plane
                }
                let n2: i128 = a.iter().map(|x| x * x).sum();
                best = best.min(b as f64 / (n2 as f64).sqrt());
            }
        }
        // next combination
        let mut i = d;
        loop {
            if i == 0 {
                return if best.is_finite() { best } else { 0.0 };
            }
            i -= 1;
            if idx[i] < m - d + i {
                idx[i] += 1;
                for j in i + 1..d {
                    idx[j] = idx[j - 1] + 1;
                }
                break;
            }
        }
    }
}

/// The families: a seeded generator of integer wrench sets of dimension 3
/// or 6, each family a kind of degeneracy that real grasps have.
fn family(rng: &mut ChaCha8Rng, kind: usize, d: usize) -> Vec<P> {
    let r = 100;
    let max_m = if d == 6 { 11 } else { 14 };
    let m = rng.random_range(d + 1..=max_m);
    let any = |rng: &mut ChaCha8Rng| -> P {
        std::array::from_fn(|k| if k < d { rng.random_range(-r..=r) } else { 0 })
    };
    let mut pts: Vec<P> = (0..m).map(|_| any(rng)).collect();
    match kind {
        // general position
        0 => {}
        // with mirrored points (closed more often)
        1 => {
            for i in 0..m / 2 {
                let p = pts[i];
                pts[m - 1 - i] = p
                    .map(|x| -x + rng.random_range(-3..=3))
                    .map(|x| x.clamp(-r, r));
                for x in pts[m - 1 - i].iter_mut().skip(d) {
                    *x = 0;
                }
            }
        }
        // several points exactly on one plane: x_0 = c (a flat facet)
        2 => {
            let c = rng.random_range(20..=r);
            let k = rng.random_range(d..=m.min(2 * d));
            for p in pts.iter_mut().take(k) {
                p[0] = c;
            }
            let last = pts.len() - 1;
            pts[last] = pts[last].map(|x| -x.abs());
        }
        // duplicated points
        3 => {
            for i in 0..m / 3 {
                let j = rng.random_range(0..m);
                pts[i] = pts[j];
            }
        }
        // the origin exactly on a facet plane: points on x_1 = 0 and on
        // one side of it
        4 => {
            for (i, p) in pts.iter_mut().enumerate() {
                p[1] = if i < d { 0 } else { p[1].abs() };
            }
        }
        // friction-cone-like groups: edges of a cone about a normal,
        // rounded onto the grid (nearly coplanar groups of 4)
        5 => {
            pts.clear();
            let groups = (m / 4).max(2);
            for _ in 0..groups {
                let c: [f64; 6] = std::array::from_fn(|k| {
                    if k < d {
                        rng.random_range(-60.0..60.0)
                    } else {
                        0.0
                    }
                });
                for e in 0..4 {
                    let a = std::f64::consts::FRAC_PI_2 * e as f64;
                    pts.push(std::array::from_fn(|k| {
                        if k >= d {
                            return 0;
                        }
                        let t = if k % 2 == 0 { a.cos() } else { a.sin() };
                        (c[k] + 20.0 * t * if k < 2 { 1.0 } else { 0.3 }).round() as i64
                    }));
                }
            }
        }
        // all in a plane through the origin: rank deficient, epsilon 0
        6 => {
            for p in pts.iter_mut() {
                p[d - 1] = p[0] - p[1];
            }
        }
        // exact midpoints of other points (on edges and facets)
        _ => {
            for p in pts.iter_mut() {
                *p = p.map(|x| 2 * (x / 2));
            }
            for i in 0..m / 3 {
                let (a, b) = (pts[(i + 1) % m], pts[(i + 2) % m]);
                pts[i] = std::array::from_fn(|k| (a[k] + b[k]) / 2);
            }
        }
    }
    pts
}

#[test]
fn hull_epsilon_matches_exact_rational_hulls_on_10000_sets() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let (mut worst, mut closed, mut zero_exact) = (0.0f64, 0, 0);
    let n = 10_000;
    for case in 0..n {
        let kind = case % 8;
        let d = if case % 3 == 0 { 3 } else { 6 };
        let pts = family(&mut rng, kind, d);
        let want = exact_epsilon(&pts, d);
        let f: Vec<[f64; 6]> = pts.iter().map(|p| p.map(|x| x as f64)).collect();
        let got = hull::epsilon(&f, d, 1 << 20).unwrap();
        let s = f
            .iter()
            .flat_map(|p| p.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let band = 4.0 * hull::TOLERANCE * s;
        let err = (got.value - want).abs();
        worst = worst.max(err / s);
        assert!(
            err <= band,
            "case {case} (family {kind}, d {d}): hull {} exact {want}: {pts:?}",
            got.value
        );
        if got.value > 0.0 {
            closed += 1;
            let u = got.direction;
            let support = f
                .iter()
                .map(|w| (0..d).map(|k| w[k] * u[k]).sum::<f64>())
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (support - got.value).abs() <= band,
                "case {case}: the direction's plane is at {support}, not {}",
                got.value
            );
        }
        zero_exact += usize::from(want == 0.0);
    }
    eprintln!(
        "{n} sets: {closed} with epsilon > 0, {zero_exact} exactly 0; worst |error| / s = {worst:.2e}"
    );
    // both sides of the boundary are well represented
    assert!(
        closed >= n / 5 && zero_exact >= n / 5,
        "{closed} {zero_exact}"
    );
}

/// Coulomb grasps on a sphere: `k` contacts with `edges`-edge cones.
fn cone_grasp(rng: &mut ChaCha8Rng, k: usize, edges: u8) -> fixel_core::Wrenches<f64, 64> {
    let cs = sphere_contacts(rng, k);
    let model = fixel_core::ContactModel::Coulomb { mu: 0.5, edges };
    fixel_core::Wrenches::from_spatial(&cs, model, Default::default()).unwrap()
}

/// On friction grasps (flat facets: a whole cone's edges on one plane),
/// the hull epsilon equals fixel-core's bounded facet enumeration, a
/// different algorithm, to 1e-12; 4 contacts × 8 edges included.
#[test]
fn hull_epsilon_matches_the_facet_enumeration_on_friction_grasps() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut closed = 0;
    for case in 0..160 {
        let (k, edges) = if case < 150 {
            (3, [3u8, 4, 5][case % 3])
        } else {
            (4, 8)
        };
        let g = cone_grasp(&mut rng, k, edges);
        let want = fixel_core::epsilon(&g, 1 << 30).unwrap();
        let got = hull::epsilon(g.columns(), 6, 1 << 20).unwrap();
        closed += usize::from(want.value > 0.0);
        assert!(
            (got.value - want.value).abs() < 1e-12,
            "case {case}: {} vs {}",
            got.value,
            want.value
        );
        if want.value > 0.0 {
            let cos: f64 = (0..6).map(|i| got.direction[i] * want.direction[i]).sum();
            assert!(cos > 1.0 - 1e-9, "case {case}: directions {cos}");
        }
    }
    assert!(closed >= 20, "{closed}");
}

/// Moving the wrenches' order, scaling them (by powers of ten and two,
/// into the float range's ends) and flipping coordinates' signs changes ε
/// only as it should.
#[test]
fn hull_epsilon_is_invariant_under_order_scale_and_reflection() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for case in 0..40 {
        let g = cone_grasp(&mut rng, 4, 6);
        let w: Vec<[f64; 6]> = g.columns().to_vec();
        let e = hull::epsilon(&w, 6, 1 << 20).unwrap().value;
        let mut rev = w.clone();
        rev.reverse();
        rev.rotate_left(case % w.len());
        let flip = case % 6;
        let mirrored: Vec<[f64; 6]> = w
            .iter()
            .map(|x| {
                let mut y = *x;
                y[flip] = -y[flip];
                y
            })
            .collect();
        let same = |v: f64, want: f64, what: &str| {
            assert!(
                (v - want).abs() <= 1e-12 * want.max(1e-300),
                "case {case} {what}: {v} vs {want}"
            );
        };
        same(hull::epsilon(&rev, 6, 1 << 20).unwrap().value, e, "order");
        let mut bad = w.clone();
        bad[case % w.len()][case % 6] = [f64::NAN, f64::INFINITY][case % 2];
        assert_eq!(
            hull::epsilon(&bad, 6, 1 << 20),
            Err(hull::HullError::NonFinite {
                index: case % w.len()
            })
        );
        same(
            hull::epsilon(&mirrored, 6, 1 << 20).unwrap().value,
            e,
            "reflection",
        );
        for s in [1e-300, 1e-5, 25.4, 1e5, 1e300] {
            let scaled: Vec<[f64; 6]> = w.iter().map(|x| x.map(|c| c * s)).collect();
            let v = hull::epsilon(&scaled, 6, 1 << 20).unwrap().value;
            same(v / s, e, "scale");
        }
    }
}

/// No size cliff: `fixel closure` takes 1,000 wrenches (125 Coulomb
/// contacts × 8 edges) and 300 raw 6-D wrenches; over
/// `MAX_WRENCHES` it refuses with the true count, exit 2; a facet budget
/// too small for the hull says so in a warning, with epsilon null.
#[test]
fn closure_takes_a_thousand_wrenches_and_refuses_past_its_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let dir = std::env::temp_dir().join(format!("fixel-eps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, v: serde_json::Value| {
        let p = dir.join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        p
    };
    let contacts: Vec<serde_json::Value> = (0..125)
        .map(|_| {
            let p = unit(&mut rng);
            serde_json::json!({"p": p, "n": p.map(|x| -x)})
        })
        .collect();
    let big = write(
        "big.json",
        serde_json::json!({"contacts": contacts, "model": {"coulomb": {"mu": 0.5, "edges": 8}}}),
    );
    let raw: Vec<[f64; 6]> = (0..300)
        .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
        .collect();
    let raw_file = write("raw.json", serde_json::json!({ "wrenches": raw }));
    let too_many: Vec<[f64; 6]> = (0..fixel_host::rigid::grasp::MAX_WRENCHES + 5)
        .map(|i| std::array::from_fn(|k| ((i * 7 + k) % 11) as f64 - 5.0))
        .collect();
    let over = write("over.json", serde_json::json!({ "wrenches": too_many }));
    let run = |f: &std::path::Path, extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_fixel"))
            .arg("closure")
            .arg(f)
            .arg("--json")
            .args(extra)
            .output()
            .unwrap()
    };
    let json = |o: &std::process::Output| -> serde_json::Value {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let v = json(&run(&big, &[]));
    assert_eq!(v["wrenches"], 1000);
    assert_eq!(v["closure"], "form");
    assert!(v["epsilon"].as_f64().unwrap() > 0.0, "{v}");
    // --wrenches prints the matrix analysed, as a grasp file of its own
    let m = std::process::Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(["closure", "--wrenches"])
        .arg(&big)
        .output()
        .unwrap();
    let rows: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
    assert_eq!(rows["wrenches"].as_array().unwrap().len(), 1000);
    assert_eq!(rows["wrenches"][0].as_array().unwrap().len(), 6);
    let again = json(&run(&write("matrix.json", rows), &[]));
    assert_eq!(again["epsilon"], v["epsilon"]);
    assert_eq!(again["closure"], v["closure"]);
    let v = json(&run(&raw_file, &[]));
    assert_eq!(v["wrenches"], 300);
    let want = hull::epsilon(&raw, 6, 1 << 22).unwrap().value;
    assert_eq!(v["epsilon"].as_f64().unwrap(), want);
    let v = json(&run(&raw_file, &["--epsilon-budget", "100"]));
    assert!(v["epsilon"].is_null());
    assert!(
        v["warnings"][0]
            .as_str()
            .unwrap()
            .contains("past 100 facets"),
        "{v}"
    );
    let o = run(&over, &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains(&format!("{} wrenches", too_many.len())), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--outward-normals` reads normals that point out of the part (Dex-Net's
/// convention): a grasp written that way gives, byte for byte, the report
/// of the same grasp written with inward normals, from a file and from a
/// batch line.
#[test]
fn outward_normals_give_the_inward_grasps_report() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let dir = std::env::temp_dir().join(format!("fixel-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pts: Vec<[f64; 3]> = (0..4).map(|_| unit(&mut rng)).collect();
    let grasp = |sign: f64| {
        let cs: Vec<serde_json::Value> = pts
            .iter()
            .map(|p| serde_json::json!({"p": p, "n": p.map(|x| -sign * x)}))
            .collect();
        serde_json::json!({"contacts": cs, "model": {"coulomb": {"mu": 0.4, "edges": 8}}})
    };
    let (inward, outward) = (grasp(1.0), grasp(-1.0));
    let run = |args: &[&str], input: &serde_json::Value, batch: bool| {
        let f = dir.join(if batch { "g.jsonl" } else { "g.json" });
        std::fs::write(&f, format!("{input}\n")).unwrap();
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_fixel"));
        c.arg("closure");
        if batch {
            c.arg("--batch");
        }
        let o = c.arg(&f).arg("--json").args(args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o.stdout
    };
    for batch in [false, true] {
        let want = run(&[], &inward, batch);
        assert_eq!(
            run(&["--outward-normals"], &outward, batch),
            want,
            "batch {batch}"
        );
        assert_ne!(run(&[], &outward, batch), want, "batch {batch}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `hull` itself, not only `epsilon`, refuses NaN and infinite points
/// (with one, every side test is false and the point would pass for inside).
#[test]
fn hull_refuses_non_finite_points() {
    let mut pts: Vec<[f64; 6]> = (0..10)
        .map(|i| std::array::from_fn(|k| ((i * 5 + k * 3) % 7) as f64 - 3.0))
        .collect();
    assert!(hull::hull(&pts, 6, 1 << 20).is_ok());
    pts[4][2] = f64::NAN;
    assert_eq!(
        hull::hull(&pts, 6, 1 << 20).unwrap_err(),
        hull::HullError::NonFinite { index: 4 }
    );
}
