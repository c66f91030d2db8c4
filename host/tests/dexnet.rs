//! Dex-Net's conventions reproduced: `PointGraspMetrics3D.ferrari_canny_L1`
//! (Mahler et al., `dexnet/grasping/quality.py` and `contacts.py`),
//! computed here from its published formulas and compared with fixel's
//! report on the same grasps written in Dex-Net's terms.
//!
//! Dex-Net, for contacts with point p and *outward* normal n_out:
//! * n = −n_out; t1 is the unit tangent nearest the object's x axis (a
//!   search over 1000 angles in an SVD basis of the tangent plane), t2 = n × t1;
//! * edge j of k: f_j = n + μ (cos 2πj/k · t1 + sin 2πj/k · t2) (not normalized);
//! * its column of G is [f_j; s · (p − com) × f_j], s = `torque_scaling`;
//! * soft fingers append, for every contact, [0; +π r² μ s n], then for
//!   every contact [0; −π r² μ s n], r = `finger_radius`;
//! * ε = 0 unless the origin is inside conv G, else the least, over the
//!   facets of qhull's hull of G, of the norm of the nearest point of the
//!   facet (a QP with a 1e-10 ridge, which moves its value up by at most
//!   1e-10 / (2ε), 1.6e-8 for the smallest ε here; the test prints it).
//!
//! Dex-Net returns 0 when its min-norm point of all of G is farther than
//! 1e-3 from the origin or has fewer than 6 weights above 1e-4 (the origin
//! on the boundary); the reference returns 0 exactly when the origin is not
//! strictly inside every facet plane, the condition those gates test.
//!
//! The contacts' normals lie along ±y and ±z: their tangent planes hold the
//! x axis, which then lies on Dex-Net's angle grid in any axis-aligned SVD
//! basis, so its t1 is exactly the x axis and fixel's `axis: [1, 0, 0]`
//! gives the same cones. (For other normals Dex-Net's t1 is within π/1000
//! of the projected axis that fixel uses.)
//!
//! The reference ε below is independent of fixel's hull: every 6-subset of
//! G whose hyperplane has all of G on one side is part of a facet, and the
//! nearest point of its simplex is found face by face (the KKT system of
//! each face's affine hull, kept when its weights are ≥ 0).

use fixel_host::rigid::analysis::{self, Options};
use fixel_host::rigid::grasp::{ContactIn, GraspIn, ModelIn};

type V3 = [f64; 3];
type W6 = [f64; 6];

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A grasp in Dex-Net's terms.
struct DexGrasp {
    /// (point, outward normal)
    contacts: Vec<(V3, V3)>,
    mu: f64,
    faces: usize,
    torque_scaling: f64,
    com: V3,
    /// `Some(finger_radius)` for Dex-Net's soft fingers
    soft: Option<f64>,
}

/// Dex-Net's tangent search: the unit tangent of `d`'s plane, on a grid of
/// 1000 angles in the basis (x, y) (made right-handed about d), with the
/// largest x component; strict `>` from 0, as Dex-Net writes it.
fn dexnet_t1(d: V3, x: V3, y: V3) -> V3 {
    let y = if dot(&cross(x, y), &d) < 0.0 {
        y.map(|v| -v)
    } else {
        y
    };
    let (mut best, mut theta_best) = (0.0, 0.0);
    let step = 2.0 * std::f64::consts::PI / 1000.0;
    let mut theta: f64 = 0.0;
    for _ in 0..1000 {
        let v: V3 = std::array::from_fn(|k| theta.cos() * x[k] + theta.sin() * y[k]);
        if v[0] > best {
            best = v[0];
            theta_best = theta;
        }
        theta += step;
    }
    std::array::from_fn(|k| theta_best.cos() * x[k] + theta_best.sin() * y[k])
}

/// An axis-aligned orthonormal basis of the plane normal to an axis-aligned `d`.
fn axis_basis(d: V3) -> (V3, V3) {
    let i = (0..3)
        .max_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs()))
        .unwrap();
    assert!((d[i].abs() - 1.0).abs() < 1e-15, "test normals lie on axes");
    let e = |k: usize| std::array::from_fn(|j| if j == k { 1.0 } else { 0.0 });
    let others: Vec<usize> = (0..3).filter(|&k| k != i).collect();
    (e(others[0]), e(others[1]))
}

/// Dex-Net's grasp matrix G, one column per entry.
fn dexnet_matrix(g: &DexGrasp) -> Vec<W6> {
    let mut cols = Vec::new();
    let mut normals = Vec::new();
    for &(p, n_out) in &g.contacts {
        let n = n_out.map(|v| -v);
        let (x, y) = axis_basis(n);
        let t1 = dexnet_t1(n, x, y);
        let t2 = cross(n, t1);
        let arm: V3 = std::array::from_fn(|k| p[k] - g.com[k]);
        for j in 0..g.faces {
            let a = 2.0 * std::f64::consts::PI * (j as f64 / g.faces as f64);
            let f: V3 = std::array::from_fn(|k| n[k] + g.mu * (a.cos() * t1[k] + a.sin() * t2[k]));
            let t = cross(arm, f);
            cols.push([
                f[0],
                f[1],
                f[2],
                g.torque_scaling * t[0],
                g.torque_scaling * t[1],
                g.torque_scaling * t[2],
            ]);
        }
        normals.push(n);
    }
    if let Some(r) = g.soft {
        let c = std::f64::consts::PI * r * r * g.mu * g.torque_scaling;
        for sign in [1.0, -1.0] {
            for n in &normals {
                cols.push([
                    0.0,
                    0.0,
                    0.0,
                    sign * c * n[0],
                    sign * c * n[1],
                    sign * c * n[2],
                ]);
            }
        }
    }
    cols
}

/// Gaussian elimination with partial pivoting of `a` (and `b` alongside)
/// to upper-triangular form; returns det a (0 when a pivot is exactly 0).
fn eliminate(a: &mut [Vec<f64>], b: &mut [f64]) -> f64 {
    let n = a.len();
    let mut det = 1.0;
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap();
        if a[p][k] == 0.0 {
            return 0.0;
        }
        if p != k {
            a.swap(k, p);
            b.swap(k, p);
            det = -det;
        }
        det *= a[k][k];
        let (top, rest) = a.split_at_mut(k + 1);
        let pivot = &top[k];
        for (i, row) in rest.iter_mut().enumerate() {
            let f = row[k] / pivot[k];
            row.iter_mut()
                .zip(pivot)
                .skip(k)
                .for_each(|(x, y)| *x -= f * y);
            b[k + 1 + i] -= f * b[k];
        }
    }
    det
}

/// Solves the small dense system `a x = b`; `None` when a pivot is below 1e-13.
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    eliminate(&mut a, &mut b);
    let n = b.len();
    if (0..n).any(|k| a[k][k].abs() < 1e-13) {
        return None;
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| a[k][j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    Some(x)
}

/// The norm of the nearest point to the origin of conv(`pts`): the least
/// over faces whose affine projection of the origin has weights ≥ 0.
fn min_norm_in_simplex(pts: &[W6]) -> f64 {
    let m = pts.len();
    let mut best = f64::INFINITY;
    for mask in 1u32..(1 << m) {
        let face: Vec<&W6> = (0..m)
            .filter(|i| mask >> i & 1 == 1)
            .map(|i| &pts[i])
            .collect();
        let k = face.len();
        // [GᵀG 1; 1ᵀ 0] [α; ν] = [0; 1]
        let mut a = vec![vec![0.0; k + 1]; k + 1];
        for i in 0..k {
            for j in 0..k {
                a[i][j] = dot(face[i], face[j]);
            }
            a[i][k] = 1.0;
            a[k][i] = 1.0;
        }
        let mut b = vec![0.0; k + 1];
        b[k] = 1.0;
        let Some(x) = solve(a, b) else { continue };
        if x[..k].iter().all(|&w| w >= -1e-12) {
            let q: W6 = std::array::from_fn(|c| (0..k).map(|i| x[i] * face[i][c]).sum());
            best = best.min(dot(&q, &q).sqrt());
        }
    }
    best
}

/// The unit normal of the hyperplane through 6 points (cofactors of their
/// 5 differences from the first), or `None` when they are affinely dependent.
fn hyperplane(s: &[W6]) -> Option<W6> {
    let rows: Vec<W6> = s[1..]
        .iter()
        .map(|p| std::array::from_fn(|k| p[k] - s[0][k]))
        .collect();
    let mut a = [0.0; 6];
    for (j, aj) in a.iter_mut().enumerate() {
        let m: Vec<Vec<f64>> = rows
            .iter()
            .map(|r| (0..6).filter(|&k| k != j).map(|k| r[k]).collect())
            .collect();
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        *aj = sign * det5(m);
    }
    let len = dot(&a, &a).sqrt();
    let size: f64 = rows.iter().map(|r| dot(r, r).sqrt()).product();
    (len > 1e-9 * size).then(|| a.map(|x| x / len))
}

fn det5(mut m: Vec<Vec<f64>>) -> f64 {
    let mut b = vec![0.0; m.len()];
    eliminate(&mut m, &mut b)
}

/// Dex-Net's ε of G by its formula, from a brute-force hull: 0 when the
/// origin is not strictly inside every facet plane.
fn dexnet_epsilon(g: &[W6]) -> f64 {
    let scale = g.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let tol = 1e-9 * scale;
    let m = g.len();
    let mut best = f64::INFINITY;
    let mut idx = [0usize, 1, 2, 3, 4, 5];
    loop {
        let s: Vec<W6> = idx.iter().map(|&i| g[i]).collect();
        if let Some(a) = hyperplane(&s) {
            let off = dot(&a, &s[0]);
            let side: Vec<f64> = g.iter().map(|w| dot(&a, w) - off).collect();
            let above = side.iter().any(|&x| x > tol);
            let below = side.iter().any(|&x| x < -tol);
            if above != below {
                // a facet: the origin must be strictly on the points' side
                let inward = if above { 1.0 } else { -1.0 };
                if inward * (0.0 - off) <= tol {
                    return 0.0;
                }
                best = best.min(min_norm_in_simplex(&s));
            }
        }
        // next 6-subset in lexicographic order
        let mut i = 5;
        loop {
            if idx[i] < m - 6 + i {
                idx[i] += 1;
                for j in i + 1..6 {
                    idx[j] = idx[j - 1] + 1;
                }
                break;
            }
            if i == 0 {
                return if best.is_finite() { best } else { 0.0 };
            }
            i -= 1;
        }
    }
}

/// The same grasp in fixel's terms: outward normals flipped, the cones'
/// phase along x, torque_scaling and the reference point at the centre of mass.
fn fixel_grasp(g: &DexGrasp) -> GraspIn {
    let axis = Some([1.0, 0.0, 0.0]);
    let model = match g.soft {
        None => ModelIn::Coulomb {
            mu: g.mu,
            edges: g.faces as u8,
            axis,
        },
        Some(radius) => ModelIn::SoftPatch {
            mu: g.mu,
            edges: g.faces as u8,
            radius,
            axis,
        },
    };
    let mut grasp = GraspIn {
        contacts: Some(
            g.contacts
                .iter()
                .map(|(p, n)| ContactIn {
                    p: p.to_vec(),
                    n: n.to_vec(),
                })
                .collect(),
        ),
        model,
        torque_scaling: Some(g.torque_scaling),
        reference_point: Some(g.com.to_vec()),
        ..Default::default()
    };
    grasp.flip_normals();
    grasp
}

/// A box of half extents (0.05, 0.03, 0.02) m, its centre of mass off centre.
const B: f64 = 0.03;
const C: f64 = 0.02;
const COM: V3 = [0.01, -0.005, 0.002];

fn grasps() -> Vec<(&'static str, DexGrasp)> {
    let four = vec![
        ([0.02, B, 0.005], [0.0, 1.0, 0.0]),
        ([-0.03, -B, -0.004], [0.0, -1.0, 0.0]),
        ([-0.01, 0.01, C], [0.0, 0.0, 1.0]),
        ([0.035, -0.012, -C], [0.0, 0.0, -1.0]),
    ];
    let pairs = vec![
        ([0.02, B, 0.005], [0.0, 1.0, 0.0]),
        ([0.02, -B, 0.005], [0.0, -1.0, 0.0]),
        ([-0.025, 0.01, C], [0.0, 0.0, 1.0]),
        ([-0.025, 0.01, -C], [0.0, 0.0, -1.0]),
    ];
    let jaws = vec![
        ([0.01, B, 0.003], [0.0, 1.0, 0.0]),
        ([0.01, -B, 0.003], [0.0, -1.0, 0.0]),
    ];
    let three = vec![
        ([0.0, B, 0.0], [0.0, 1.0, 0.0]),
        ([0.03, -B, 0.01], [0.0, -1.0, 0.0]),
        ([-0.03, -B, -0.01], [0.0, -1.0, 0.0]),
    ];
    let g = |contacts: &Vec<(V3, V3)>, mu, faces, s, soft| DexGrasp {
        contacts: contacts.clone(),
        mu,
        faces,
        torque_scaling: s,
        com: COM,
        soft,
    };
    vec![
        (
            "2 antipodal pairs, 8 faces",
            g(&pairs, 0.5, 8, 1.0 / 0.05, None),
        ),
        (
            "2 antipodal pairs, 4 faces, s = 1",
            g(&pairs, 0.8, 4, 1.0, None),
        ),
        (
            "4 offset contacts (open)",
            g(&four, 0.5, 8, 1.0 / 0.05, None),
        ),
        ("3 soft fingers", g(&three, 0.4, 8, 1.0 / 0.03, Some(0.01))),
        (
            "parallel jaws, soft",
            g(&jaws, 0.5, 8, 1.0 / 0.05, Some(0.01)),
        ),
        (
            "parallel jaws, hard (open)",
            g(&jaws, 0.5, 8, 1.0 / 0.05, None),
        ),
    ]
}

/// fixel's wrench matrix holds Dex-Net's columns, each once.
fn assert_same_columns(name: &str, dex: &[W6], ours: &[W6]) {
    assert_eq!(dex.len(), ours.len(), "{name}: column count");
    let scale = dex.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut used = vec![false; ours.len()];
    for (j, d) in dex.iter().enumerate() {
        let hit = (0..ours.len()).find(|&i| {
            !used[i]
                && d.iter()
                    .zip(&ours[i])
                    .all(|(a, b)| (a - b).abs() <= 1e-15 * scale)
        });
        let i = hit.unwrap_or_else(|| {
            panic!("{name}: Dex-Net's column {j} {d:?} is not in fixel's matrix")
        });
        used[i] = true;
    }
}

#[test]
fn ferrari_canny_l1_is_reproduced_from_dexnet_conventions() {
    let mut closed = 0;
    for (name, g) in grasps() {
        let dex = dexnet_matrix(&g);
        let grasp = fixel_grasp(&g);
        let ours = grasp.wrenches(false).expect("valid grasp");
        assert_same_columns(name, &dex, ours.columns());
        let want = dexnet_epsilon(&dex);
        let r = analysis::analyse(&grasp, &Options::default()).expect("analysed");
        let got = r.epsilon.expect("epsilon computed");
        assert!(
            (got - want).abs() <= 1e-9 * want.max(1e-300),
            "{name}: fixel ε = {got:e}, Dex-Net's formula {want:e}"
        );
        closed += usize::from(want > 0.0);
        eprintln!(
            "{name}: ε = {got:.12e} (Dex-Net's formula {want:.12e}; its QP ridge adds at most {:.1e})",
            if want > 0.0 {
                1e-10 / (2.0 * want)
            } else {
                0.0
            }
        );
    }
    assert_eq!(closed, 4, "four of the six grasps are closed");
}

#[test]
fn dexnet_grasp_files_give_the_same_epsilon_through_the_cli() {
    let (name, g) = grasps()
        .into_iter()
        .find(|(n, _)| *n == "3 soft fingers")
        .unwrap();
    let want = dexnet_epsilon(&dexnet_matrix(&g));
    let contacts: Vec<serde_json::Value> = g
        .contacts
        .iter()
        .map(|(p, n)| serde_json::json!({"p": p, "n": n}))
        .collect();
    let file = serde_json::json!({
        "contacts": contacts,
        "model": {"soft_patch": {"mu": g.mu, "edges": g.faces, "radius": g.soft, "axis": [1, 0, 0]}},
        "torque_scaling": g.torque_scaling,
        "reference_point": g.com,
    });
    let dir = std::env::temp_dir().join(format!("fixel-dexnet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("grasp.json");
    std::fs::write(&path, file.to_string()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(["closure", "--json", "--outward-normals"])
        .arg(&path)
        .output()
        .unwrap();
    // a file that gives both torque conventions is refused, naming both
    let mut both = file.clone();
    both["torque_scale"] = serde_json::json!(0.03);
    std::fs::write(&path, both.to_string()).unwrap();
    let refused = std::process::Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(["closure", "--json"])
        .arg(&path)
        .output()
        .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let got = v["epsilon"].as_f64().unwrap();
    assert!(
        (got - want).abs() <= 1e-9 * want,
        "{name}: CLI ε = {got:e}, Dex-Net's formula {want:e}"
    );
    assert!((v["torque_scale"].as_f64().unwrap() - 0.03).abs() < 1e-15);
    assert_eq!(refused.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&refused.stderr);
    assert!(
        msg.contains("torque_scale") && msg.contains("torque_scaling"),
        "{msg}"
    );
}

#[test]
fn the_cone_axis_sets_only_the_phase() {
    use fixel_core::{ConePhase, Contact3, ContactModel, Frame, Wrenches};
    let cs = [
        Contact3 {
            p: [0.0, 0.0, 1.0],
            n: [0.0, 0.0, -1.0],
        },
        Contact3 {
            p: [0.3, 0.6, 0.0],
            n: [-0.6, 0.8, 0.0],
        },
    ];
    let model = ContactModel::Coulomb { mu: 0.5, edges: 6 };
    let build = |phase| {
        Wrenches::<f64, 16>::from_spatial_phased(&cs, model, Frame::default(), phase).unwrap()
    };
    // the axis' length does not matter (to rounding)
    let a = build(ConePhase::Axis([1.0, 0.0, 0.0]));
    let b = build(ConePhase::Axis([1e-3, 0.0, 0.0]));
    for (x, y) in a.columns().iter().zip(b.columns()) {
        assert!(x.iter().zip(y).all(|(u, v)| (u - v).abs() < 1e-15));
    }
    // every first edge leans towards the axis: its tangential part is a
    // positive multiple of the axis' projection on the tangent plane
    for (k, c) in cs.iter().enumerate() {
        let f = &a.columns()[6 * k][..3];
        let an = c.n[0];
        let proj = [1.0 - an * c.n[0], -an * c.n[1], -an * c.n[2]];
        let tang: Vec<f64> = (0..3).map(|i| (f[i] - c.n[i]) / 0.5).collect();
        let len = proj.iter().map(|x| x * x).sum::<f64>().sqrt();
        for i in 0..3 {
            assert!((tang[i] - proj[i] / len).abs() < 1e-15, "contact {k}");
        }
    }
    // an axis along a normal falls back to fixel's basis for that contact
    let along = build(ConePhase::Axis([0.0, 0.0, -1.0]));
    let basis = build(ConePhase::Basis);
    assert_eq!(along.columns()[..6], basis.columns()[..6]);
    // a zero or non-finite axis is refused
    for bad in [[0.0; 3], [f64::NAN, 0.0, 1.0]] {
        assert!(
            Wrenches::<f64, 16>::from_spatial_phased(
                &cs,
                model,
                Frame::default(),
                ConePhase::Axis(bad)
            )
            .is_err()
        );
    }
}

/// Grasps sampled on a mesh (a box in metres, jaws on its ±y and ±z
/// faces, whose tangent planes hold the x axis) score the epsilon that
/// Dex-Net's formulas give for the same contacts: its soft fingers of
/// r = 5 mm, torque_scaling = 1 / (farthest vertex from the centre of mass).
#[test]
fn mesh_sampled_grasps_match_dexnet_formulas() {
    use fixel_host::sampling::rank::Stage;
    use fixel_host::sampling::robust::Uncertainty;
    use fixel_host::sampling::{Request, sample};
    use fixel_host::solid::shapes::cuboid;
    use fixel_host::solid::{Solid, Units};
    let s = Solid::new(cuboid([0.04, 0.025, 0.015]), Units::M).unwrap();
    let req = Request {
        fingers: 2,
        samples: 60,
        attempts: 10_000,
        model: ModelIn::SoftPatch {
            mu: 0.5,
            edges: 8,
            radius: 0.005,
            axis: Some([1.0, 0.0, 0.0]),
        },
        max_width: f64::INFINITY,
        torque_scale: s.radius,
        robust: Uncertainty {
            trials: 0,
            position_sigma: 0.0,
            rotation_sigma: 0.0,
            mu_sigma: 0.0,
            epsilon: false,
        },
        seed: 3,
        threads: 2,
    };
    let out = sample(&s, &req, &|_: Stage, _: usize, _: usize| {}).unwrap();
    let mut checked = 0;
    for g in out
        .grasps
        .iter()
        .filter(|g| g.candidate.contacts.iter().all(|(_, n)| n[0] == 0.0))
    {
        let dex = DexGrasp {
            contacts: g
                .candidate
                .contacts
                .iter()
                .map(|&(p, n)| (p, n.map(|x| -x)))
                .collect(),
            mu: 0.5,
            faces: 8,
            torque_scaling: 1.0 / s.radius,
            com: s.com,
            soft: Some(0.005),
        };
        let want = dexnet_epsilon(&dexnet_matrix(&dex));
        assert!(
            (g.epsilon - want).abs() <= 1e-9 * want.max(1e-300),
            "attempt {}: fixel ε = {:e}, Dex-Net's formula {want:e}",
            g.candidate.attempt,
            g.epsilon
        );
        checked += 1;
        if checked == 6 {
            break;
        }
    }
    assert_eq!(checked, 6, "too few grasps on the y and z faces");
}
