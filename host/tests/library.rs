//! Every capability driven through the fixel-host library alone (no clap,
//! no `cmd::`, no subprocess), each checked against a value worked out by
//! hand or by an independent computation in the test.

use fixel_core::wire::{self, ErrorCode, Frame, MAX_FRAME, Message, Request};
use fixel_host::deform::grasp::{Jaws, grasp};
use fixel_host::deform::{Kind, Options as DeformOptions};
use fixel_host::elastic::analysis::{ElasticIn, analyse as elastic};
use fixel_host::elastic::design::{DesignIn, analyse as design};
use fixel_host::fem::mesh::structured_rectangle;
use fixel_host::part::Material;
use fixel_host::part::{PartFile, Shape};
use fixel_host::regions::report::{Options as RegionsOptions, curve_report, polygon_report};
use fixel_host::rigid::analysis::{Options, Verdict, analyse};
use fixel_host::rigid::grasp::{GraspError, GraspIn};
use fixel_host::service::{PartEntry, Planner};
use fixel_host::sheet::{SheetFile, plan};
use fixel_host::vgrip::Method;
use fixel_host::vgrip::report::analyse as vgrip;

/// The square [-1, 1]² held by four frictionless fingers offset along each
/// face (examples/grasps/square_four_planar.toml).
const SQUARE: &str = r#"{"contacts": [
    {"p": [-1, 0.5], "n": [1, 0]}, {"p": [1, -0.5], "n": [-1, 0]},
    {"p": [0.5, -1], "n": [0, 1]}, {"p": [-0.5, 1], "n": [0, -1]}]}"#;

fn example(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(rel)
}

fn json<T: serde::de::DeserializeOwned>(rel: &str) -> T {
    let text = std::fs::read_to_string(example(rel)).expect("example readable");
    serde_json::from_str(&text).expect("example parses")
}

#[test]
fn rigid_closure_by_hand() {
    let g: GraspIn = serde_json::from_str(SQUARE).expect("grasp");
    let r = analyse(&g, &Options::default()).expect("analysis");
    assert_eq!(r.closure, Verdict::Form);
    assert_eq!((r.dim, r.rank, r.wrenches), (3, 3, 4));
    // The four wrenches (±1, 0, ∓½) and (0, ±1, ∓½) (torque ½ about the
    // centre, alternating) balance with equal forces: λ = ¼ each, t* = ¼.
    let t = r.margin.expect("margin");
    assert!((t - 0.25).abs() < 1e-12, "{t}");
    for l in r.forces.expect("forces") {
        assert!((l - 0.25).abs() < 1e-12, "{l}");
    }
    assert!(r.escape_twist.is_none());

    // Drop the last finger, the only one pushing -y: the square can leave
    // along +y. Torques about the origin with L = 1, as in `w` below.
    let mut three = g.clone();
    three.contacts.as_mut().expect("contacts").pop();
    three.reference_point = Some(vec![0.0, 0.0]);
    three.torque_scale = Some(1.0);
    let r = analyse(&three, &Options::default()).expect("analysis");
    assert_eq!(r.closure, Verdict::NotClosed);
    let d = r.escape_twist.expect("an escape twist when not closed");
    // No remaining contact resists d: every wrench does non-negative work.
    let w = [[1.0, 0.0, -0.5], [-1.0, 0.0, -0.5], [0.0, 1.0, 0.5]];
    for wi in w {
        let work: f64 = wi.iter().zip(&d).map(|(a, b)| a * b).sum();
        assert!(work >= -1e-12, "{wi:?}·{d:?} = {work}");
    }
}

#[test]
fn rigid_bad_input_is_a_typed_error_naming_the_field() {
    let g: GraspIn =
        serde_json::from_str(r#"{"contacts": [{"p": [0, 0], "n": [1, 1]}]}"#).expect("grasp");
    match analyse(&g, &Options::default()) {
        Err(GraspError::Invalid(m)) => assert!(m.contains("contacts[0].n"), "{m}"),
        other => panic!("expected Invalid, got {other:?}"),
    }
}

#[test]
fn elastic_stiffness_is_g_k_gt() {
    let mut input: ElasticIn = serde_json::from_str(&format!(
        r#"{{"contacts": {}, "stiffness": [1, 2, 3, 4], "preload": "auto", "limit": 1,
              "torque_scale": 1, "reference_point": [0, 0]}}"#,
        &SQUARE[SQUARE.find('[').expect("list")..SQUARE.rfind('}').expect("end")]
    ))
    .expect("elastic input");
    input.description = Some("square".into());
    let r = elastic(&input, false).expect("analysis");
    // G's columns (torque scale 1 about the origin) and K = diag(1, 2, 3, 4).
    let g = [
        [1.0, 0.0, -0.5],
        [-1.0, 0.0, -0.5],
        [0.0, 1.0, 0.5],
        [0.0, -1.0, 0.5],
    ];
    let k = [1.0, 2.0, 3.0, 4.0];
    for a in 0..3 {
        for b in 0..3 {
            let want: f64 = (0..4).map(|i| g[i][a] * k[i] * g[i][b]).sum();
            let got = r.stiffness_matrix[a][b];
            assert!(
                (got - want).abs() < 1e-12,
                "Ks[{a}][{b}] = {got}, want {want}"
            );
        }
    }
}

#[test]
fn design_finds_the_bundled_box_fixture() {
    let input: DesignIn = json("design/box.json");
    let r = design(&input, false).expect("design");
    assert!(r.found, "{:?}", r.reason);
    let d = r.design.expect("design");
    // 3 locators fix a planar part's position (rank 3), then one clamp.
    assert_eq!(d.locators.len(), 3);
    assert!(!d.locators.contains(&d.clamp));
}

#[test]
fn deform_jaw_pair_on_a_meshed_block() {
    // A 4 × 2 block, jaws in the middle of the two short sides.
    let mesh = structured_rectangle(4.0, 2.0, 16, 8);
    let material = Material {
        youngs_modulus: 1.0,
        poisson_ratio: 0.3,
        thickness: Some(1.0),
        elastic_limit_strain: Some(0.2),
    };
    let opts = DeformOptions {
        kind: Kind::Contracting,
        pad: None,
        graph: fixel_host::deform::Graph::Four,
        check_line: true,
        strain_radius: None,
        memory_limit: fixel_host::deform::MEMORY_LIMIT,
    };
    let s = grasp(
        mesh,
        material,
        opts,
        Jaws::Pair([[0.0, 1.0], [4.0, 1.0]]),
        |_, _, _| {},
    )
    .expect("solved");
    // The jaws sit on mesh nodes, so σ0 is their distance exactly.
    assert!(
        (s.data.rest_separation - 4.0).abs() < 1e-12,
        "{}",
        s.data.rest_separation
    );
    assert!(s.data.stiffness > 0.0);
    assert!(s.exact.sigma > 0.0 && s.exact.sigma <= s.data.rest_separation);
    // Q(σ) = min(U_A, U_L).
    assert!(
        (s.exact.quality - s.exact.escape_energy.min(s.exact.limit_energy)).abs()
            <= 1e-12 * s.exact.limit_energy.abs()
    );
}

#[test]
fn regions_of_an_ellipse_are_certified_and_contain_the_start() {
    let part: PartFile = json("parts/ellipse.json");
    let Shape::Curve(bd) = part.shape().expect("shape") else {
        panic!("the ellipse is a curve");
    };
    let (r, _, _) = curve_report(&bd, "ellipse", &RegionsOptions::default()).expect("regions");
    assert!(r.certified && r.start_form_closed);
    let s = r.start.expect("start");
    for (u, [lo, hi]) in [
        (s.h, r.regions.h),
        (s.k, r.regions.k),
        (s.i, r.regions.i),
        (s.j, r.regions.j),
    ] {
        assert!(lo <= u && u <= hi, "{u} not in [{lo}, {hi}]");
    }
    // Bad input is a typed error: a zero half-width.
    let bad = RegionsOptions {
        half_width: Some(0.0),
        ..RegionsOptions::default()
    };
    assert!(matches!(
        curve_report(&bd, "ellipse", &bad),
        Err(fixel_host::regions::report::RegionsError::HalfWidth(w)) if w == 0.0
    ));
}

#[test]
fn regions_of_a_polygon_lie_on_their_edges() {
    let part: PartFile = json("parts/hexagon.json");
    let Shape::Polygon(poly) = part.shape().expect("shape") else {
        panic!("the hexagon is a polygon");
    };
    let r = polygon_report(&poly, &RegionsOptions::default()).expect("regions");
    let edges = poly.edges();
    let e = r.edges.expect("edges");
    for (k, [lo, hi]) in [r.regions.h, r.regions.k, r.regions.i, r.regions.j]
        .into_iter()
        .enumerate()
    {
        assert!(0.0 <= lo && lo <= hi && hi <= edges[e[k]].len + 1e-12);
    }
}

#[test]
fn vgrip_grips_of_a_plate_with_two_holes_are_form_closed() {
    // examples/parts/vgrip_two_holes.json with point jaws: the concave
    // vertices are the eight hole corners.
    let holes = [[[1.0, 1.0], [4.0, 3.5]], [[6.0, 2.0], [9.0, 5.0]]];
    let corners = |[lo, hi]: [[f64; 2]; 2]| vec![lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]];
    let poly = fixel_host::geom::Polygon {
        outer: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0]],
        holes: holes.iter().map(|h| corners(*h)).collect(),
        ..Default::default()
    };
    let (r, _, _) = vgrip(&poly, 0.0, Method::Auto);
    let mut cv = r.concave_vertices.clone();
    cv.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    let mut want: Vec<[f64; 2]> = holes.iter().flat_map(|h| corners(*h)).collect();
    want.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    assert_eq!(cv, want);
    assert!(!r.grips.is_empty(), "{:?}", r.message);
    // Independent check of every grip: a jaw at a hole corner touches the
    // two hole edges there, pushing away from the hole's centre; the four
    // contacts must be in form closure by the rigid analysis.
    let normals = |p: [f64; 2]| {
        let h = holes
            .iter()
            .find(|[lo, hi]| (lo[0]..=hi[0]).contains(&p[0]) && (lo[1]..=hi[1]).contains(&p[1]))
            .expect("a hole corner");
        let centre = [0.5 * (h[0][0] + h[1][0]), 0.5 * (h[0][1] + h[1][1])];
        [
            [(p[0] - centre[0]).signum(), 0.0],
            [0.0, (p[1] - centre[1]).signum()],
        ]
    };
    for g in &r.grips {
        let contacts: Vec<_> = [g.a, g.b]
            .iter()
            .flat_map(|&p| {
                normals(p).map(|n| fixel_host::rigid::grasp::ContactIn {
                    p: p.to_vec(),
                    n: n.to_vec(),
                })
            })
            .collect();
        let grasp = GraspIn {
            contacts: Some(contacts),
            ..GraspIn::default()
        };
        let c = analyse(&grasp, &Options::default()).expect("analysis");
        assert_eq!(c.closure, Verdict::Form, "grip {:?}–{:?}", g.a, g.b);
    }
    for w in r.grips.windows(2) {
        assert!(w[0].quality <= w[1].quality, "grips are sorted best first");
    }
}

#[test]
fn sheet_fixture_meets_its_tolerance_on_the_small_bracket() {
    let sheet: SheetFile = json("parts/sheet_small_bracket.json");
    let fx = plan(&sheet, &|_| {}, &|_| {}).expect("plan");
    assert!(fx.primary.is_some() && !fx.supports.is_empty());
    assert!(fx.message.is_none(), "{:?}", fx.message);
    // Met: every node within its tolerance (the largest |w| / tolerance ≤ 1).
    assert!(fx.tolerance_met && fx.max_ratio <= 1.0, "{}", fx.max_ratio);
}

#[test]
fn planner_answers_through_the_library() {
    #[derive(serde::Deserialize)]
    struct Scenario {
        part: PartEntry,
    }
    let s: Scenario = json("scenarios/square-block.json");
    let id = s.part.id;
    let mut planner = Planner::new(vec![s.part]);
    let mut buf = [0u8; MAX_FRAME];
    let mut out = [0u8; MAX_FRAME];
    let ask = |planner: &mut Planner,
               msg: Message,
               buf: &mut [u8; MAX_FRAME],
               out: &mut [u8; MAX_FRAME]| {
        let req = wire::encode(&Frame { request_id: 9, msg }, buf)
            .expect("encodes")
            .to_vec();
        let n = planner.handle(&req, out);
        wire::decode(&out[..n]).expect("answer decodes")
    };
    let a = ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id }),
        &mut buf,
        &mut out,
    );
    assert_eq!(a.request_id, 9);
    let Message::Plan(p) = a.msg else {
        panic!("expected a plan, got {:?}", a.msg);
    };
    // The square block's margin is t* = ¼ (see rigid_closure_by_hand).
    assert!(
        (p.planned_margin - 0.25).abs() < 1e-6,
        "{}",
        p.planned_margin
    );
    assert_eq!(p.contacts.len(), 4);
    let a = ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id + 1 }),
        &mut buf,
        &mut out,
    );
    match a.msg {
        Message::Error(e) => assert_eq!(e.code, ErrorCode::UnknownPart),
        other => panic!("expected an error, got {other:?}"),
    }
}

/// One part file, read by what `fixel regions`, `fixel vgrip` and `fixel
/// deform` read it with, in JSON and in TOML: the same polygon for all, and
/// a mesh that covers exactly that polygon.
#[test]
fn one_part_file_gives_every_subcommand_the_same_geometry() {
    let dir = std::env::temp_dir().join(format!("fixel-one-part-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let json_path = dir.join("bracket.json");
    let toml_path = dir.join("bracket.toml");
    std::fs::write(
        &json_path,
        r#"{"outer": [[0, 0], [8, 0], [8, 2], [3, 2], [3, 5], [0, 5]],
            "holes": [[[1, 1], [2, 1], [2, 3], [1, 3]]],
            "material": {"youngs_modulus": 70000, "poisson_ratio": 0.33, "thickness": 2,
                         "elastic_limit_strain": 0.002},
            "mesh": {"max_area": 0.1},
            "jaw_radius": 0.05,
            "note": "unknown top-level keys are ignored"}"#,
    )
    .expect("write json");
    std::fs::write(
        &toml_path,
        "outer = [[0, 0], [8, 0], [8, 2], [3, 2], [3, 5], [0, 5]]\n\
         holes = [[[1, 1], [2, 1], [2, 3], [1, 3]]]\n\
         jaw_radius = 0.05\n\
         [material]\nyoungs_modulus = 70000\npoisson_ratio = 0.33\nthickness = 2\n\
         elastic_limit_strain = 0.002\n[mesh]\nmax_area = 0.1\n",
    )
    .expect("write toml");
    let want = fixel_host::geom::Polygon {
        outer: vec![
            [0.0, 0.0],
            [8.0, 0.0],
            [8.0, 2.0],
            [3.0, 2.0],
            [3.0, 5.0],
            [0.0, 5.0],
        ],
        holes: vec![vec![[1.0, 1.0], [2.0, 1.0], [2.0, 3.0], [1.0, 3.0]]],
        ..Default::default()
    };
    for path in [&json_path, &toml_path] {
        // regions
        let pf: PartFile = fixel_host::io::load(path).expect("part file");
        let Shape::Polygon(regions_poly) = pf.shape().expect("shape") else {
            panic!("a polygonal part");
        };
        assert_eq!(regions_poly, want);
        // vgrip
        let (vgrip_poly, r) =
            fixel_host::io::part_file::load_polygon(path, None).expect("vgrip part");
        assert_eq!(vgrip_poly, want);
        assert_eq!(r, Some(0.05));
        // deform
        let m = fixel_host::io::part_file::load_mesh(path, None, &[]).expect("deform part");
        assert_eq!(m.material, pf.material().expect("material"));
        assert_eq!(m.material.elastic_limit_strain, Some(0.002));
        let area = 8.0 * 2.0 + 3.0 * 3.0 - 1.0 * 2.0;
        assert!((want.area() - area).abs() < 1e-12);
        assert!(
            (m.mesh.area() - area).abs() < 1e-9 * area,
            "{}",
            m.mesh.area()
        );
        let on_boundary: std::collections::HashSet<usize> = m
            .mesh
            .boundary_loops()
            .expect("loops")
            .into_iter()
            .flatten()
            .collect();
        for v in want.outer.iter().chain(want.holes.iter().flatten()) {
            let hit = on_boundary.iter().any(|&i| m.mesh.nodes[i] == *v);
            assert!(hit, "vertex {v:?} is not a boundary node of the mesh");
        }
        // and each planner runs on it
        let (report, _, _) = vgrip(&vgrip_poly, 0.05, Method::Auto);
        // The L's inner corner and the four hole corners are its concave vertices.
        let mut cv = report.concave_vertices.clone();
        cv.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        assert_eq!(
            cv,
            vec![[1.0, 1.0], [1.0, 3.0], [2.0, 1.0], [2.0, 3.0], [3.0, 2.0]]
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
