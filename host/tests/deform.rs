//! Deformable-part tests: CST patch tests, perimeter compliance vs per-pair
//! solves, bottleneck Dijkstra vs union-find, exact vs sampled optimum, the
//! local-minimum precheck, frame invariance, form ⇒ deform closure.

use fixel_host::deform::dspace;
use fixel_host::deform::{Graph, Kind, Model, Options};
use fixel_host::fem::mesh::{Mesh, mesh_polygon, structured_rectangle};
use fixel_host::fem::{Fem, max_abs_principal};
use fixel_host::part::Material;

fn mat() -> Material {
    Material {
        youngs_modulus: 1.0,
        poisson_ratio: 0.3,
        thickness: Some(1.0),
        elastic_limit_strain: Some(0.1),
    }
}

fn rect_model(nx: usize, ny: usize, opts: Options) -> Model {
    let mut m = structured_rectangle(20.0, 10.0, nx, ny);
    m.validate().unwrap();
    Model::new(m, mat(), opts).unwrap().0
}

fn pair_at(m: &Model, a: [f64; 2], b: [f64; 2]) -> usize {
    let (i, j) = (m.nearest_perimeter(a), m.nearest_perimeter(b));
    assert!(dist(m.pos(i), a) < 1e-9 && dist(m.pos(j), b) < 1e-9);
    i * m.p() + j
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn unstructured() -> Mesh {
    let outer = vec![[0.0, 0.0], [6.0, 0.0], [6.0, 3.0], [2.5, 4.0], [0.0, 3.0]];
    let hole = vec![[2.0, 1.0], [3.0, 1.0], [3.0, 2.0], [2.0, 2.0]];
    mesh_polygon(&outer, &[hole], 0.08, 30.0).unwrap()
}

/// Patch test 1: a linear displacement field gives the exact constant strain in
/// every element, and zero nodal force at every interior node (unstructured mesh with a hole).
#[test]
fn patch_linear_field_exact_strain_and_interior_equilibrium() {
    let mesh = unstructured();
    let fem = Fem::new(&mesh, &mat());
    let (a, b, c, d) = (0.013, -0.004, 0.007, 0.021);
    let u: Vec<f64> = mesh
        .nodes
        .iter()
        .flat_map(|p| [0.1 + a * p[0] + b * p[1], -0.2 + c * p[0] + d * p[1]])
        .collect();
    for e in &fem.elements {
        let s = fem.strain(e, &u);
        assert!(
            (s[0] - a).abs() < 1e-12 && (s[1] - d).abs() < 1e-12 && (s[2] - (b + c)).abs() < 1e-12,
            "{s:?}"
        );
    }
    let f = fem.apply(&u);
    let loops = mesh.boundary_loops().unwrap();
    let on_boundary: std::collections::HashSet<usize> = loops.iter().flatten().copied().collect();
    let fmax = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(fmax > 1e-4);
    for i in 0..mesh.nodes.len() {
        if !on_boundary.contains(&i) {
            assert!(
                f[2 * i].abs() < 1e-12 && f[2 * i + 1].abs() < 1e-12,
                "node {i}: {:?}",
                &f[2 * i..2 * i + 2]
            );
        }
    }
    // a rigid motion (infinitesimal rotation + translation) costs no energy
    let r: Vec<f64> = mesh
        .nodes
        .iter()
        .flat_map(|p| [0.3 - 0.01 * p[1], -0.1 + 0.01 * p[0]])
        .collect();
    assert!(fem.energy(&r).abs() < 1e-14);
}

/// Patch test 2: uniform tension T on the ends of a (refined, unstructured)
/// rectangle solved through the grounded factor: uniform stress (T, 0, 0) and
/// strain (T/E, −νT/E, 0) in every element.
#[test]
fn patch_uniform_tension_solve() {
    let outer = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]];
    let mesh = mesh_polygon(&outer, &[], 0.05, 30.0).unwrap();
    let material = Material {
        youngs_modulus: 3.0,
        ..mat()
    };
    let fem = Fem::new(&mesh, &material);
    let tension = 0.2;
    let mut f = vec![0.0; fem.ndof()];
    for l in mesh.boundary_loops().unwrap() {
        let n = l.len();
        for k in 0..n {
            let (a, b) = (l[k], l[(k + 1) % n]);
            let (pa, pb) = (mesh.nodes[a], mesh.nodes[b]);
            for (x, s) in [(4.0, 1.0), (0.0, -1.0)] {
                if (pa[0] - x).abs() < 1e-12 && (pb[0] - x).abs() < 1e-12 {
                    let len = (pa[1] - pb[1]).abs();
                    f[2 * a] += s * tension * len / 2.0;
                    f[2 * b] += s * tension * len / 2.0;
                }
            }
        }
    }
    let factor = fem.factor(fem.grounding(0)).unwrap();
    let u = factor.solve(&f);
    for s in fem.stresses(&u) {
        assert!(
            (s[0] - tension).abs() < 1e-9 && s[1].abs() < 1e-9 && s[2].abs() < 1e-9,
            "{s:?}"
        );
    }
    let e = fem.strains(&u)[0];
    assert!((e[0] - tension / 3.0).abs() < 1e-9 && (e[1] + 0.3 * tension / 3.0).abs() < 1e-9);
    // principal strain measure
    assert!((max_abs_principal(e) - tension / 3.0).abs() < 1e-9);
}

/// The perimeter compliance and the ring-element strains taken from the
/// factor's dense trailing block (Schur complement on the ring DOFs) equal
/// unit-load solves through a plain AMD factorization with the same grounding
/// (an unstructured mesh with a hole: two boundary loops).
#[test]
fn trailing_block_compliance_matches_unit_load_solves() {
    let m = Model::new(unstructured(), mat(), Options::default())
        .unwrap()
        .0;
    let (p, np) = (m.p(), 2 * m.p());
    let plain = m.fem.factor(m.fem.grounding(m.perim[0])).unwrap();
    let on_perim: std::collections::HashSet<usize> = m.perim.iter().copied().collect();
    let ring: Vec<usize> = (0..m.fem.elements.len())
        .filter(|&e| m.fem.elements[e].nodes.iter().any(|n| on_perim.contains(n)))
        .collect();
    assert_eq!(m.ring_strain.len(), ring.len() * np);
    let scale = m.compliance.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let (mut worst_c, mut worst_s, mut s_scale) = (0.0f64, 0.0f64, 0.0f64);
    for gc in (0..np).step_by(7) {
        let mut f = vec![0.0; m.fem.ndof()];
        f[2 * m.perim[gc / 2] + gc % 2] = 1.0;
        let u = plain.solve(&f);
        for row in 0..np {
            let x = u[2 * m.perim[row / 2] + row % 2];
            worst_c = worst_c.max((m.compliance[row * np + gc] - x).abs());
        }
        for (re, &e) in ring.iter().enumerate() {
            let s = m.fem.strain(&m.fem.elements[e], &u);
            for (sq, rq) in s.iter().zip(&m.ring_strain[re * np + gc]) {
                s_scale = s_scale.max(sq.abs());
                worst_s = worst_s.max((rq - sq).abs());
            }
        }
    }
    assert!(p > 50 && m.loops.len() == 2, "{p}");
    assert!(
        worst_c < 1e-10 * scale,
        "compliance: {worst_c:e} of {scale:e}"
    );
    assert!(
        worst_s < 1e-10 * s_scale,
        "ring strain: {worst_s:e} of {s_scale:e}"
    );
}

/// k_ij from the one-factorization perimeter compliance equals one FEM solve per
/// pair, for point jaws and for pads; and it is independent of the grounding.
#[test]
fn compliance_matches_per_pair_solves() {
    for pad in [None, Some(2.0)] {
        let m = rect_model(
            16,
            8,
            Options {
                pad,
                ..Options::default()
            },
        );
        assert_eq!(m.p(), 48);
        let k = m.per_pair_stiffness(|_, _| {});
        let mut worst = 0.0f64;
        let mut count = 0;
        for ((&valid, &kv), &mk) in m.valid.iter().zip(&k).zip(&m.stiffness) {
            if valid {
                worst = worst.max((kv - mk).abs() / mk);
                count += 1;
            }
        }
        assert!(count > 500, "{count}");
        assert!(
            worst < 1e-9,
            "pad {pad:?}: worst relative difference {worst:e}"
        );
    }
    // grounding independence: another anchor gives the same compliance
    let m = rect_model(16, 8, Options::default());
    let other = m.fem.factor(m.fem.grounding(m.perim[17])).unwrap();
    let p = m.p();
    for (i, j) in [(0, 24), (5, 30), (12, 40)] {
        let f = m.pair_load_full(i, j);
        let u = other.solve(&f);
        let c: f64 = f.iter().zip(&u).map(|(a, b)| a * b).sum();
        let v = i * p + j;
        if m.valid[v] {
            assert!((1.0 / c - m.stiffness[v]).abs() < 1e-9 * m.stiffness[v]);
        }
    }
}

/// Union-find formulation of the bottleneck value: add vertices in increasing
/// energy; B(v) = the energy at which v's component first contains a release vertex.
fn union_find_bottleneck(m: &Model, t: f64) -> Vec<f64> {
    let n = m.valid.len();
    let mut order: Vec<usize> = (0..n).filter(|&v| m.valid[v]).collect();
    order.sort_by(|&a, &b| m.energy_t(a, t).partial_cmp(&m.energy_t(b, t)).unwrap());
    let mut parent: Vec<usize> = (0..n).collect();
    let mut released = vec![false; n];
    let mut added = vec![false; n];
    let mut members: Vec<Vec<usize>> = (0..n).map(|v| vec![v]).collect();
    let mut out = vec![f64::INFINITY; n];
    fn find(p: &mut [usize], mut a: usize) -> usize {
        while p[a] != a {
            p[a] = p[p[a]];
            a = p[a];
        }
        a
    }
    let mut nb = Vec::new();
    for &v in &order {
        let u = m.energy_t(v, t);
        added[v] = true;
        if u == 0.0 {
            released[v] = true;
            out[v] = 0.0;
        }
        m.neighbours(v, &mut nb);
        let mut roots = vec![find(&mut parent, v)];
        for &w in &nb {
            if added[w] {
                roots.push(find(&mut parent, w));
            }
        }
        roots.sort_unstable();
        roots.dedup();
        let r0 = roots[0];
        for &r in &roots[1..] {
            parent[r] = r0;
            let mv = std::mem::take(&mut members[r]);
            members[r0].extend(mv);
            released[r0] |= released[r];
        }
        if released[r0] {
            for &x in &members[r0] {
                if out[x].is_infinite() {
                    out[x] = u;
                }
            }
        }
    }
    out
}

#[test]
fn bottleneck_dijkstra_matches_union_find() {
    for graph in [Graph::Four, Graph::Eight] {
        let m = rect_model(
            16,
            8,
            Options {
                graph,
                ..Options::default()
            },
        );
        for sigma in [4.0, 8.0, 12.5, 17.0] {
            let t = m.to_t(sigma);
            let b = m.bottleneck_all_t(t);
            let uf = union_find_bottleneck(&m, t);
            for v in 0..b.len() {
                if m.valid[v] {
                    assert!(
                        (b[v] - uf[v]).abs() <= 1e-12 * (1.0 + uf[v]),
                        "σ {sigma} v {v}: {} vs {}",
                        b[v],
                        uf[v]
                    );
                }
            }
            // single-source agrees with the super-source pass
            let v0 = pair_at(&m, [0.0, 5.0], [20.0, 5.0]);
            assert!((m.bottleneck_from_t(v0, t) - b[v0]).abs() <= 1e-12 * (1.0 + b[v0]));
        }
    }
}

/// The §6.8 case: exact optimum ≥ every dense sample, and within the paper's
/// bound Δ·max(σ0·k) of the sampled optimum; Q at σ* is the crossing U_A = U_L
/// or the U_A maximum.
#[test]
fn exact_optimum_vs_sampling() {
    let m = rect_model(16, 8, Options::default());
    let v0 = pair_at(&m, [0.0, 5.0], [20.0, 5.0]);
    let mut d = m.pair_data(v0).unwrap();
    for e_l in [0.05, 0.1, 0.3, 1.0] {
        d.limit_compression = e_l / d.strain_per_compression;
        let exact = m.optimum_exact(&d);
        assert!(exact.quality > 0.0, "e_L {e_l}: no closure?");
        // the reported value is Q at σ*
        let at = m.at(&d, exact.sigma);
        assert!(
            (at.quality - exact.quality).abs() <= 1e-9 * exact.quality,
            "{at:?} vs {exact:?}"
        );
        for n in [11, 41] {
            let (s, _delta, bound, tight) = m.optimum_sampled(&d, n);
            assert!(
                s.quality <= exact.quality * (1.0 + 1e-12),
                "sampled {s:?} exceeds exact {exact:?}"
            );
            assert!(
                exact.quality - s.quality <= tight + 1e-12,
                "gap {} > bound {tight}",
                exact.quality - s.quality
            );
            assert!(tight <= bound * (1.0 + 1e-12));
        }
        let dense = m.curve(&d, 801);
        let top = dense.iter().map(|a| a.quality).fold(0.0, f64::max);
        assert!(
            top <= exact.quality * (1.0 + 1e-9),
            "dense {top} > exact {}",
            exact.quality
        );
        assert!(
            exact.quality - top < 0.01 * exact.quality,
            "dense {top} vs exact {}",
            exact.quality
        );
    }
}

/// Where the start pair is not a local minimum of U among its neighbours, U_A = 0
/// (both passes) and there is no closure.
#[test]
fn not_local_minimum_has_no_closure() {
    let m = rect_model(16, 8, Options::default());
    // right jaw one node above the middle: moving it back down lowers U
    let v = pair_at(&m, [0.0, 5.0], [20.0, 8.75]);
    let d = m.pair_data(v).unwrap();
    let sigma = 0.8 * d.rest_separation;
    let t = m.to_t(sigma);
    assert!(!m.strict_local_min_t(v, t));
    assert_eq!(m.u_a_t(v, t), 0.0);
    assert_eq!(m.u_a_all_t(t)[v], 0.0);
    assert_eq!(m.optimum_exact(&d).quality, 0.0);
    // while the symmetric pair is a strict local minimum with U_A > 0
    let v0 = pair_at(&m, [0.0, 5.0], [20.0, 5.0]);
    assert!(m.strict_local_min_t(v0, t));
    assert!(m.u_a_t(v0, t) > 0.0);
    assert!((m.u_a_all_t(t)[v0] - m.u_a_t(v0, t)).abs() < 1e-12);
}

/// Theorem (frame invariance): rotating and translating the part changes no
/// stiffness, energy, U_A, U_L or optimum.
#[test]
fn frame_invariance() {
    let mut base = structured_rectangle(20.0, 10.0, 16, 8);
    base.validate().unwrap();
    let (c, s) = (0.6f64.cos(), 0.6f64.sin());
    let mut moved = base.clone();
    for p in &mut moved.nodes {
        *p = [c * p[0] - s * p[1] + 7.0, s * p[0] + c * p[1] - 3.0];
    }
    let a = Model::new(base.clone(), mat(), Options::default())
        .unwrap()
        .0;
    let b = Model::new(moved.clone(), mat(), Options::default())
        .unwrap()
        .0;
    // perimeter orders may start at different nodes: match by mesh node ids
    let p = a.p();
    let idx_b: std::collections::HashMap<usize, usize> =
        b.perim.iter().enumerate().map(|(k, &n)| (n, k)).collect();
    let map = |v: usize| idx_b[&a.perim[v / p]] * p + idx_b[&a.perim[v % p]];
    for v in 0..a.valid.len() {
        let w = map(v);
        assert_eq!(a.valid[v], b.valid[w]);
        if a.valid[v] {
            assert!((a.stiffness[v] - b.stiffness[w]).abs() < 1e-9 * a.stiffness[v]);
            assert!((a.rest_separation[v] - b.rest_separation[w]).abs() < 1e-9);
        }
    }
    let v0 = pair_at(&a, [0.0, 5.0], [20.0, 5.0]);
    let (da, db) = (a.pair_data(v0).unwrap(), b.pair_data(map(v0)).unwrap());
    assert!(
        (da.strain_per_compression - db.strain_per_compression).abs()
            < 1e-9 * da.strain_per_compression
    );
    for sigma in [15.0, 18.0] {
        let (x, y) = (a.at(&da, sigma), b.at(&db, sigma));
        assert!(
            (x.escape_energy - y.escape_energy).abs() < 1e-9 * (1.0 + x.escape_energy)
                && (x.limit_energy - y.limit_energy).abs() < 1e-9 * (1.0 + x.limit_energy)
        );
    }
    let (oa, ob) = (a.optimum_exact(&da), b.optimum_exact(&db));
    assert!(
        (oa.quality - ob.quality).abs() < 1e-9 * oa.quality && (oa.sigma - ob.sigma).abs() < 1e-7
    );
    // energy of a deformation and of its rotated copy
    let fa = Fem::new(&base, &mat());
    let fb = Fem::new(&moved, &mat());
    let ua: Vec<f64> = da.u_unit.clone();
    let ub: Vec<f64> = ua
        .chunks(2)
        .flat_map(|x| [c * x[0] - s * x[1], s * x[0] + c * x[1]])
        .collect();
    assert!((fa.energy(&ua) - fb.energy(&ub)).abs() < 1e-9 * fa.energy(&ua));
    // ½ k c² = U of the FEM field at unit compression
    assert!((fa.energy(&ua) - 0.5 * da.stiffness).abs() < 1e-9 * da.stiffness);
}

/// Theorem (form ⇒ deform closure): four jaws touching a square in first-order
/// form closure hold it in deform closure; without one jaw they do not. Also
/// D-space membership: an inverted element and a jaw penetration are detected.
#[test]
fn form_closure_implies_deform_closure() {
    let mut mesh = structured_rectangle(4.0, 4.0, 4, 4);
    mesh.validate().unwrap();
    let fem = Fem::new(&mesh, &mat());
    let q = mesh.nodes.clone();
    // wedge jaws whose tips touch the part at (0,1), (4,3), (1,0), (3,4)
    let jaws = vec![
        vec![[-1.0, 0.0], [0.0, 1.0], [-1.0, 2.0]],
        vec![[5.0, 4.0], [4.0, 3.0], [5.0, 2.0]],
        vec![[2.0, -1.0], [1.0, 0.0], [0.0, -1.0]],
        vec![[2.0, 5.0], [3.0, 4.0], [4.0, 5.0]],
    ];
    let r = dspace::deform_closure(&fem, &mesh, &q, &jaws, 1e-9);
    assert!(r.in_free.is_ok(), "{:?}", r.in_free);
    assert_eq!(r.contacts.len(), 4);
    assert!(r.equilibrium && r.strict && r.closed, "{r:?}");
    assert_eq!(r.energy, 0.0);
    let r3 = dspace::deform_closure(&fem, &mesh, &q, &jaws[..3], 1e-9);
    assert!(r3.equilibrium && !r3.strict && !r3.closed);
    // a jaw pushed into the part: not in D_free
    let deep = vec![vec![[-1.0, 0.0], [0.5, 1.0], [-1.0, 2.0]]];
    assert!(matches!(
        dspace::in_free(&mesh, &q, &deep),
        Err(dspace::Violation::Obstacle(_, 0))
    ));
    // an inverted element: not in D_T
    let mut bad = q.clone();
    bad[6] = [3.5, 3.5];
    assert!(matches!(
        dspace::in_dt(&mesh, &bad),
        Err(dspace::Violation::Inverted(_))
    ));
    // a deformed, loaded configuration that is not in equilibrium
    let mut sq = q.clone();
    sq[1][1] += 0.01;
    let r4 = dspace::deform_closure(&fem, &mesh, &sq, &jaws, 1e-9);
    assert!(!r4.equilibrium && !r4.closed && r4.energy > 0.0);
}

/// Expanding grasps: jaws inside a slot push outward; U uses (σ − σ0)₊².
#[test]
fn expanding_grasp_in_a_hole() {
    let outer = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0]];
    let hole = vec![[3.0, 2.0], [7.0, 2.0], [7.0, 4.0], [3.0, 4.0]];
    let mesh = mesh_polygon(&outer, &[hole], 0.3, 30.0).unwrap();
    let m = Model::new(
        mesh,
        Material {
            elastic_limit_strain: Some(0.05),
            ..mat()
        },
        Options {
            kind: Kind::Expanding,
            ..Options::default()
        },
    )
    .unwrap()
    .0;
    let (i, j) = (
        m.nearest_perimeter([3.0, 3.0]),
        m.nearest_perimeter([7.0, 3.0]),
    );
    let v = i * m.p() + j;
    assert!(
        m.valid[v],
        "jaws inside the hole pushing outward are admissible"
    );
    // contracting-style pair across the outer boundary is not admissible for expanding
    let (a, b) = (
        m.nearest_perimeter([0.0, 3.0]),
        m.nearest_perimeter([10.0, 3.0]),
    );
    assert!(!m.valid[a * m.p() + b]);
    let d = m.pair_data(v).unwrap();
    assert!(
        (m.energy(v, d.rest_separation + 0.1) - 0.5 * d.stiffness * 0.01).abs()
            < 1e-12 * d.stiffness
    );
    assert_eq!(m.energy(v, d.rest_separation - 0.1), 0.0);
    let exact = m.optimum_exact(&d);
    assert!(
        exact.sigma >= d.rest_separation - 1e-12
            && exact.sigma <= d.rest_separation + d.limit_compression + 1e-12
    );
    let (s, _, _, tight) = m.optimum_sampled(&d, 101);
    assert!(
        s.quality <= exact.quality * (1.0 + 1e-12) && exact.quality - s.quality <= tight + 1e-12
    );
}

/// Bad geometry gets an error naming what is wrong.
#[test]
fn bad_geometry_errors() {
    let bow = vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
    let e = mesh_polygon(&bow, &[], 0.1, 30.0).unwrap_err().to_string();
    assert!(e.contains("self-intersecting"), "{e}");
    let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let out = vec![[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]];
    let e = mesh_polygon(&sq, &[out], 0.1, 30.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("holes[0]") && e.contains("outside"), "{e}");
    let flat = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
    let e = mesh_polygon(&flat, &[], 0.1, 30.0).unwrap_err().to_string();
    assert!(e.contains("zero area"), "{e}");
    let mut m = Mesh {
        nodes: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]],
        tris: vec![[0, 1, 2], [1, 2, 3]],
    };
    let e = m.validate().unwrap_err().to_string();
    assert!(e.contains("triangle 1") && e.contains("inverted"), "{e}");
    let mut m = Mesh {
        nodes: vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]],
        tris: vec![[0, 1, 2], [0, 1, 3]],
    };
    let e = m.validate().unwrap_err().to_string();
    assert!(e.contains("triangle 0") && e.contains("degenerate"), "{e}");
}

/// Gmsh 2.2 and 4.1 ASCII files give the same mesh as the inline JSON form.
#[test]
fn gmsh_import() {
    let v2 = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n$EndNodes\n$Elements\n3\n1 1 2 0 1 1 2\n2 2 2 0 1 1 2 3\n3 2 2 0 1 1 3 4\n$EndElements\n";
    let v4 = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n$EndNodes\n$Elements\n2 3 1 3\n1 1 1 1\n1 1 2\n2 1 2 2\n2 1 2 3\n3 1 3 4\n$EndElements\n";
    for text in [v2, v4] {
        let mut m = fixel_host::io::gmsh::parse_msh(text).unwrap();
        m.validate().unwrap();
        assert_eq!(m.nodes.len(), 4);
        assert_eq!(m.tris.len(), 2);
        assert!((m.area() - 1.0).abs() < 1e-12);
    }
}

/// Gmsh files that would lose part of the part, or whose sections
/// contradict their headers, are errors naming the line (issue 15.6): a
/// quadrangle is not skipped, a count must match, versions are named.
#[test]
fn gmsh_files_that_lose_elements_are_refused() {
    let v2 = |elements: &str| {
        format!(
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n$EndNodes\n$Elements\n{elements}$EndElements\n"
        )
    };
    let err = |text: &str| {
        fixel_host::io::gmsh::parse_msh(text)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    // a mixed mesh: one triangle and one quadrangle
    let e = err(&v2("2\n1 2 2 0 1 1 2 3\n2 3 2 0 1 1 2 3 4\n"));
    assert!(e.contains("line 14") && e.contains("quadrangle"), "{e}");
    // the header counts 3 elements, 2 follow
    let e = err(&v2("3\n1 2 2 0 1 1 2 3\n2 2 2 0 1 1 3 4\n"));
    assert!(e.contains("$EndElements"), "{e}");
    // the header counts 1 element, 2 follow
    let e = err(&v2("1\n1 2 2 0 1 1 2 3\n2 2 2 0 1 1 3 4\n"));
    assert!(e.contains("expected `$EndElements`"), "{e}");
    let e = err("$MeshFormat\n4 0 8\n$EndMeshFormat\n");
    assert!(e.contains("version 4 is not supported"), "{e}");
    let e = err("$MeshFormat\n4.1 1 8\n$EndMeshFormat\n");
    assert!(e.contains("binary"), "{e}");
    let e = err(&v2("1\n1 2 2 0 1 1 2 -3\n"));
    assert!(e.contains("not a non-negative integer: `-3`"), "{e}");
    let v4 = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 5 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n$EndNodes\n";
    let e = err(v4);
    assert!(e.contains("counts 5 nodes") && e.contains("hold 4"), "{e}");
}

/// ALGORITHMS.md §6.8 mesh sensitivity [VER]: on the 32 × 16 refinement of the
/// 20 × 10 rectangle, k01 = 0.18314 and the largest strain per unit
/// compression is 0.22062 (point jaws at mid-left and mid-right).
#[test]
fn paper_rectangle_mesh_sensitivity() {
    let m = rect_model(32, 16, Options::default());
    let v0 = pair_at(&m, [0.0, 5.0], [20.0, 5.0]);
    let d = m.pair_data(v0).unwrap();
    eprintln!(
        "32x16: k01 {} s_max {}",
        d.stiffness, d.strain_per_compression
    );
    assert!((d.stiffness - 0.18314).abs() < 5e-5, "k01 {}", d.stiffness);
    assert!(
        (d.strain_per_compression - 0.22062).abs() < 5e-5,
        "s_max {}",
        d.strain_per_compression
    );
    // the strain lower bound used by the all-pairs search is a lower bound, and
    // tight at a point jaw (the largest strain is at a contact element)
    let lb = m.s_max_lower_bound(v0);
    assert!(
        lb <= d.strain_per_compression * (1.0 + 1e-12) && lb >= 0.999 * d.strain_per_compression,
        "{lb} vs {}",
        d.strain_per_compression
    );
    let m16 = rect_model(16, 8, Options::default());
    let d16 = m16
        .pair_data(pair_at(&m16, [0.0, 5.0], [20.0, 5.0]))
        .unwrap();
    eprintln!(
        "16x8: k01 {} s_max {}",
        d16.stiffness, d16.strain_per_compression
    );
    assert!(
        d16.stiffness > d.stiffness && d16.strain_per_compression < d.strain_per_compression,
        "point jaws soften and concentrate under refinement"
    );
}

/// The branch-and-bound all-pairs optimum is certified and equals the best
/// exact optimum over every admissible pair by brute force (one FEM solve and
/// one kinetic sweep per pair), on a rectangle (parallel sides: many pairs
/// with near-equal bounds) and on the bundled C-shaped part.
#[test]
fn all_pairs_optimum_matches_brute_force() {
    let rect = rect_model(16, 8, Options::default());
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/parts/c_shape.json");
    let part = fixel_host::io::part_file::load_mesh(&path, Some(2.0), &[]).unwrap();
    let c_shape = Model::new(part.mesh, part.material, Options::default())
        .unwrap()
        .0;
    for m in [rect, c_shape] {
        let p = m.p();
        let mut brute = 0.0f64;
        for v in (0..p * p).filter(|&v| m.valid[v] && v / p < v % p) {
            let d = m.pair_data(v).unwrap();
            brute = brute.max(m.optimum_exact(&d).quality);
        }
        let all = m.optimum_all_pairs(64, 200, |_, _, _| {});
        let (_, o) = all.best.clone().unwrap();
        assert!(
            all.certified,
            "not certified: {} exact, next bound {}",
            all.exact_solved, all.next_bound
        );
        assert!(all.next_bound <= o.quality * (1.0 + 1e-12));
        assert!(brute > 0.0);
        assert!(
            (o.quality - brute).abs() <= 1e-12 * brute,
            "all-pairs {} vs brute force {brute}",
            o.quality
        );
    }
}

/// The verdict of `fixel_host::deform::grasp::grasp_checked` (the grasp
/// and its refinement check at h/2 in one library call) for jaws at `pair`.
fn part_grasp(
    file: &str,
    h: f64,
    pair: [[f64; 2]; 2],
    graph: Graph,
) -> fixel_host::deform::grasp::Verdict {
    use fixel_host::deform::grasp::{Jaws, grasp_checked};
    use fixel_host::io::part_file::load_mesh;
    let path = std::path::Path::new(file);
    let opts = Options {
        graph,
        ..Options::default()
    };
    let coarse = load_mesh(path, Some(h), &pair).unwrap();
    let c = grasp_checked(
        coarse.mesh,
        coarse.material,
        opts,
        Jaws::Pair(pair),
        Some((&coarse.part, h)),
        |_, _, _| {},
    )
    .unwrap();
    let (u_a, fine) = (c.solved.exact.escape_energy, c.refinement);
    eprintln!("{file} h {h} {graph:?}: U_A {u_a:.3e}, at h/2 {fine:?}");
    if let Some(r) = fine {
        assert_eq!(r.size, Some(0.5 * h));
        assert!(r.nodes > c.solved.model.mesh.nodes.len());
        assert_eq!(r.ratio, r.u_a / u_a);
    }
    c.verdict
}

/// Issue 15.1: two frictionless point jaws on the parallel faces of a plain
/// rectangle let it slide out; the barrier the one-jaw-at-a-time graph finds
/// there shrinks under refinement. At no mesh size, with either graph, is
/// that deform closure, while the foam block's V-notches hold (their barrier
/// keeps ~0.88 of its height when h is halved).
#[test]
fn parallel_faces_do_not_hold_but_v_notches_do() {
    use fixel_host::deform::grasp::Verdict;
    let rect = std::env::temp_dir().join(format!("fixel-rect-40x20-{}.json", std::process::id()));
    std::fs::write(
        &rect,
        r#"{"outer": [[0,0],[40,0],[40,20],[0,20]],
            "material": {"youngs_modulus": 1, "poisson_ratio": 0.3,
                         "thickness": 1, "elastic_limit_strain": 0.5}}"#,
    )
    .unwrap();
    for h in [4.0, 2.0, 1.0] {
        for graph in [Graph::Eight, Graph::Four] {
            let v = part_grasp(
                rect.to_str().unwrap(),
                h,
                [[20.0, 0.0], [20.0, 20.0]],
                graph,
            );
            assert_ne!(v, Verdict::Closure, "rectangle h {h} {graph:?}");
        }
    }
    std::fs::remove_file(&rect).unwrap();
    let foam = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/parts/foam_block.json"
    );
    for h in [0.4, 0.2] {
        let v = part_grasp(foam, h, [[2.0, 5.0], [12.0, 5.0]], Graph::Eight);
        assert_eq!(v, Verdict::Closure, "foam block h {h}");
    }
}

/// Issue 15.5: the displacement per unit compression moves squeezing jaws
/// towards each other and spreading jaws apart, and under either jaw (a
/// pushing contact) the part is compressed along the jaw line.
#[test]
fn unit_compression_moves_the_jaws_the_right_way() {
    let outer = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0]];
    let hole = vec![[3.0, 2.0], [7.0, 2.0], [7.0, 4.0], [3.0, 4.0]];
    // (kind, left jaw, right jaw, inside direction at the left jaw, closing)
    for (kind, a, b, inside, closing) in [
        (Kind::Contracting, [0.0, 1.0], [10.0, 1.0], 1.0, 1.0),
        (Kind::Expanding, [3.0, 3.0], [7.0, 3.0], -1.0, -1.0),
    ] {
        let mesh = mesh_polygon(&outer, std::slice::from_ref(&hole), 0.3, 30.0).unwrap();
        let opts = Options {
            kind,
            ..Options::default()
        };
        let m = Model::new(mesh, mat(), opts).unwrap().0;
        let (i, j) = (m.nearest_perimeter(a), m.nearest_perimeter(b));
        let d = m.pair_data(i * m.p() + j).unwrap();
        let (ni, nj) = (m.perim[i], m.perim[j]);
        let du = d.u_unit[2 * nj] - d.u_unit[2 * ni];
        assert!(
            (du + closing).abs() < 1e-9,
            "{kind:?}: jaws move {du} along the line"
        );
        let strains = m.fem.strains(&d.u_unit);
        let centroid = |t: &[usize; 3]| {
            t.iter().fold([0.0, 0.0], |s, &n| {
                let p = m.mesh.nodes[n];
                [s[0] + p[0] / 3.0, s[1] + p[1] / 3.0]
            })
        };
        let under = [a[0] + 0.4 * inside, a[1]];
        let e = m
            .mesh
            .tris
            .iter()
            .map(|t| dist(centroid(t), under))
            .enumerate()
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap()
            .0;
        assert!(
            strains[e][0] < 0.0,
            "{kind:?}: ε_xx {} under the jaw",
            strains[e][0]
        );
    }
}

/// The all-pairs search looks past optima whose barrier is the mesh's:
/// on the plate with a hole, its best pairs on parallel outer faces
/// collapse when the element size is halved (ratio 0) and used to be the
/// reported answer (`mesh_dependent`); the search now skips their pair of
/// boundary runs and finds a pair whose barrier persists. Every rejected
/// pair's refinement ratio is below PERSISTS and the chosen pair is re-checked
/// independently here on the finer mesh with `refine`.
#[test]
fn all_pairs_finds_a_barrier_that_persists() {
    use fixel_host::deform::grasp::{Jaws, MAX_TRIES, PERSISTS, Verdict, grasp_checked, refine};
    use fixel_host::io::part_file::load_mesh;
    use fixel_host::part::size_area;
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/parts/plate_with_hole.json"
    );
    let h = 1.0;
    let coarse = load_mesh(std::path::Path::new(file), Some(h), &[]).unwrap();
    let jaws = Jaws::AllPairs {
        samples: 64,
        max_exact: 200,
    };
    let c = grasp_checked(
        coarse.mesh.clone(),
        coarse.material,
        Options::default(),
        jaws,
        Some((&coarse.part, h)),
        |_, _, _| {},
    )
    .unwrap();
    assert_eq!(c.verdict, Verdict::Closure);
    assert!(!c.rejected.is_empty() && c.rejected.len() < MAX_TRIES);
    for r in &c.rejected {
        assert!(r.refinement.ratio < PERSISTS, "{r:?}");
        // they were better on this mesh: that is why they were tried first
        assert!(r.quality >= c.solved.exact.quality, "{r:?}");
    }
    let fine = coarse
        .part
        .mesh_outline(size_area(0.5 * h), &c.solved.jaw_points())
        .unwrap();
    let again = refine(&c.solved, fine, Some(0.5 * h)).unwrap();
    assert_eq!(Some(again), c.refinement);
    assert!(again.ratio >= PERSISTS, "{again:?}");
    // without the refinement check there is nothing to look past
    let unchecked = grasp_checked(
        coarse.mesh,
        coarse.material,
        Options::default(),
        jaws,
        None,
        |_, _, _| {},
    )
    .unwrap();
    assert!(unchecked.rejected.is_empty());
    assert_eq!(unchecked.verdict, Verdict::Unrefined);
    assert_eq!(
        unchecked.solved.jaw_points(),
        c.rejected[0].points,
        "the first rejected pair is the plain all-pairs optimum"
    );
}
