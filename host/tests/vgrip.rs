//! v-grips of whole parts: every LP-confirmed grip listed and nothing else,
//! both enumerations agree, the ranking follows the LP quality, the CLI, DXF.

use fixel_core::vgrip::{contacts, test};
use fixel_core::{ContactModel, Frame, Verdict, Wrenches, closure};
use fixel_host::geom::Polygon;
use fixel_host::vgrip::{Method, all_grips, concave_vertices};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;
use std::f64::consts::PI;
use std::process::Command;

fn star(rng: &mut ChaCha8Rng, n: usize, rlo: f64, rhi: f64, c: [f64; 2]) -> Vec<[f64; 2]> {
    let mut angles: Vec<f64> = (0..n)
        .map(|k| (k as f64 + rng.random_range(0.1..0.9)) * 2.0 * PI / n as f64)
        .collect();
    angles.sort_by(f64::total_cmp);
    angles
        .iter()
        .map(|a| {
            let r = rng.random_range(rlo..rhi);
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect()
}

fn random_part(rng: &mut ChaCha8Rng) -> Polygon {
    let n = rng.random_range(6..40);
    let outer = star(rng, n, 0.5, 1.0, [0.0, 0.0]);
    let mut holes = Vec::new();
    if rng.random_bool(0.7) {
        let m = rng.random_range(3..12);
        holes.push(star(rng, m, 0.1, 0.3, [0.0, 0.0]));
    }
    Polygon::new(outer, holes)
}

fn lp_form(a: &fixel_core::vgrip::Notch<f64>, b: &fixel_core::vgrip::Notch<f64>) -> bool {
    let cs = contacts(a, b);
    let g =
        Wrenches::<f64, 4>::from_planar(&cs, ContactModel::Frictionless, Frame::default()).unwrap();
    closure(&g).unwrap().verdict == Verdict::Form
}

#[test]
fn part_without_concavities_has_no_vgrip_and_says_so() {
    let poly = Polygon {
        outer: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]],
        holes: vec![],
        ..Default::default()
    };
    let (report, cv, grips) = fixel_host::vgrip::report::analyse(&poly, 0.0, Method::Auto);
    assert!(cv.is_empty() && grips.is_empty());
    assert!(report.message.unwrap().contains("no concave vertices"));
    // A convex regular polygon, either orientation.
    let mut hexa: Vec<[f64; 2]> = (0..6)
        .map(|k| [(k as f64 * PI / 3.0).cos(), (k as f64 * PI / 3.0).sin()])
        .collect();
    hexa.reverse();
    let poly = Polygon {
        outer: hexa,
        holes: vec![],
        ..Default::default()
    };
    assert!(concave_vertices(&poly, 0.1).is_empty());
}

#[test]
fn every_lp_confirmed_grip_is_listed_and_nothing_else() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut total, mut pairs_checked) = (0, 0);
    for _ in 0..60 {
        let poly = random_part(&mut rng);
        let r = if rng.random_bool(0.5) {
            0.0
        } else {
            rng.random_range(0.0..0.03)
        };
        let cv = concave_vertices(&poly, r);
        let grips = all_grips(&cv, Method::Brute);
        let listed: HashSet<(usize, usize)> = grips.iter().map(|g| (g.a, g.b)).collect();
        assert_eq!(listed.len(), grips.len(), "duplicates");
        // The wedge enumeration lists the same grips in the same order.
        let wedge = all_grips(&cv, Method::Wedge);
        assert_eq!(wedge, grips);
        for i in 0..cv.len() {
            for j in i + 1..cv.len() {
                let (a, b) = (&cv[i].notch, &cv[j].notch);
                let t = test(a, b).unwrap();
                if t.margin.abs() < 1e-6 {
                    continue; // a tie: either answer is within rounding
                }
                pairs_checked += 1;
                let d = (a.centre[0] - b.centre[0]).hypot(a.centre[1] - b.centre[1]);
                let expect = cv[i].clear && cv[j].clear && d >= 2.0 * r && lp_form(a, b);
                assert_eq!(listed.contains(&(i, j)), expect, "pair {i},{j} of {poly:?}");
            }
        }
        // Ranked by the LP quality, which matches the closed form.
        for w in grips.windows(2) {
            assert!(w[0].quality <= w[1].quality);
        }
        for g in &grips {
            assert!((g.quality - g.quality_closed_form).abs() <= 1e-7 * g.quality_closed_form);
        }
        total += grips.len();
    }
    assert!(total > 200, "only {total} grips in the sample");
    assert!(pairs_checked > 2000);
}

#[test]
fn jaw_clearance_rejects_jaws_that_do_not_fit() {
    // A slot 0.2 wide: its inner corners are concave; a jaw of radius 0.15
    // cannot seat in them (the slot's far wall is within r of the centre).
    let poly = Polygon {
        outer: vec![
            [0.0, 0.0],
            [3.0, 0.0],
            [3.0, 1.0],
            [1.0, 1.0],
            [1.0, 1.2],
            [3.0, 1.2],
            [3.0, 2.0],
            [0.0, 2.0],
        ],
        holes: vec![],
        ..Default::default()
    };
    let small = concave_vertices(&poly, 0.05);
    assert_eq!(small.len(), 2);
    assert!(small.iter().all(|c| c.clear));
    let big = concave_vertices(&poly, 0.15);
    assert!(big.iter().all(|c| !c.clear));
}

#[test]
fn two_holes_plate_has_expanding_grips_in_the_holes() {
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64| vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    let poly = Polygon {
        outer: rect(0.0, 0.0, 10.0, 6.0),
        holes: vec![rect(1.0, 1.0, 4.0, 3.5), rect(6.0, 2.0, 9.0, 5.0)],
        ..Default::default()
    };
    let cv = concave_vertices(&poly, 0.2);
    assert_eq!(cv.len(), 8);
    let grips = all_grips(&cv, Method::Auto);
    assert!(!grips.is_empty());
    for g in &grips {
        assert_eq!(g.kind, fixel_core::vgrip::Kind::Expanding);
    }
    // The diagonal pairs of each hole are grips.
    let has = |p: [f64; 2], q: [f64; 2]| {
        grips.iter().any(|g| {
            let (a, b) = (cv[g.a].notch.vertex, cv[g.b].notch.vertex);
            (a == p && b == q) || (a == q && b == p)
        })
    };
    assert!(has([1.0, 1.0], [4.0, 3.5]));
    assert!(has([4.0, 1.0], [1.0, 3.5]));
    assert!(has([6.0, 2.0], [9.0, 5.0]));
    // Same-side corners are not (the jaw line lies on an edge normal).
    assert!(!has([1.0, 1.0], [4.0, 1.0]));
}

fn fixel(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn cli_vgrip_json_has_the_contract_fields() {
    let (code, out, err) = fixel(&["vgrip", "examples/parts/vgrip_two_holes.json", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["concave_vertices"].as_array().unwrap().len(), 8);
    let grips = v["grips"].as_array().unwrap();
    assert!(!grips.is_empty());
    let q: Vec<f64> = grips
        .iter()
        .map(|g| g["quality"].as_f64().unwrap())
        .collect();
    assert!(q.windows(2).all(|w| w[0] <= w[1]));
    for g in grips {
        assert_eq!(g["kind"], "expanding");
        assert!(g["a"].is_array() && g["b"].is_array() && g["jaw_centres"].is_array());
    }
    // TOML input and the radius option.
    let (code, out, err) = fixel(&[
        "vgrip",
        "examples/parts/vgrip_star.toml",
        "--jaw-radius",
        "0.0",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["concave_vertices"].as_array().unwrap().len(), 7);
    // No concavities: exit 0, empty list, a message.
    let (code, out, _) = fixel(&["vgrip", "examples/parts/vgrip_convex_square.json", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["grips"].as_array().unwrap().is_empty());
    assert!(v["message"].as_str().unwrap().contains("no concave"));
    // Bad input names the field, exit 2.
    let dir = std::env::temp_dir().join("fixel-vgrip-test");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"outer": [[0,0],[1,0]]}"#).unwrap();
    let (code, _, err) = fixel(&["vgrip", bad.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2);
    assert!(err.contains("outer"), "{err}");
    // The file's jaw radius is named as a field, the option as an option.
    let nan = dir.join("nan_radius.toml");
    std::fs::write(
        &nan,
        "outer = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]\njaw_radius = nan\n",
    )
    .unwrap();
    let (code, _, err) = fixel(&["vgrip", nan.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("nan_radius.toml") && err.contains("field `jaw_radius`"),
        "{err}"
    );
    let (code, _, err) = fixel(&[
        "vgrip",
        "examples/parts/vgrip_star.toml",
        "--jaw-radius",
        "-1",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--jaw-radius: must be a finite number >= 0"),
        "{err}"
    );
    // SVG output.
    let svg = dir.join("grips.svg");
    let (code, _, err) = fixel(&[
        "vgrip",
        "examples/parts/vgrip_bracket.json",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
}

/// A minimal ASCII DXF (ENTITIES section only), as many CAD exporters write.
const DXF_PLATE: &str = "0\nSECTION\n2\nENTITIES\n\
0\nLWPOLYLINE\n8\n0\n90\n4\n70\n1\n10\n0.0\n20\n0.0\n10\n10.0\n20\n0.0\n10\n10.0\n20\n6.0\n10\n0.0\n20\n6.0\n\
0\nLINE\n8\n0\n10\n1.0\n20\n1.0\n30\n0.0\n11\n4.0\n21\n1.0\n31\n0.0\n\
0\nLINE\n8\n0\n10\n4.0\n20\n1.0\n30\n0.0\n11\n4.0\n21\n3.5\n31\n0.0\n\
0\nLINE\n8\n0\n10\n1.0\n20\n3.5\n30\n0.0\n11\n4.0\n21\n3.5\n31\n0.0\n\
0\nLINE\n8\n0\n10\n1.0\n20\n3.5\n30\n0.0\n11\n1.0\n21\n1.0\n31\n0.0\n\
0\nCIRCLE\n8\n0\n10\n7.5\n20\n3.0\n30\n0.0\n40\n1.0\n\
0\nENDSEC\n0\nEOF\n";

#[test]
fn dxf_outline_with_lines_and_circle_is_read_as_polygon_with_holes() {
    let p = fixel_host::io::dxf::outline_from_str(DXF_PLATE, None)
        .unwrap()
        .polygon()
        .unwrap();
    assert_eq!(p.outer.len(), 4);
    assert_eq!(p.holes.len(), 2);
    let area = |r: &[[f64; 2]]| fixel_host::geom::polygon_area(r).abs();
    assert!((area(&p.outer) - 60.0).abs() < 1e-9);
    let mut ha: Vec<f64> = p.holes.iter().map(|h| area(h)).collect();
    ha.sort_by(f64::total_cmp);
    // The circle (r = 1) is inscribed with chord sagitta ≤ s = ARC_SAGITTA ×
    // drawing diagonal: each chord loses at most chord·s, so the area lies in
    // [π − 2π s, π).
    let s = fixel_host::geom::outline::ARC_SAGITTA * 10.0f64.hypot(6.0);
    assert!(ha[0] < PI && ha[0] > PI - 2.0 * PI * s, "{}", ha[0]);
    assert!((ha[1] - 7.5).abs() < 1e-9);
    // Same grips as the JSON version of the rectangle hole part.
    let cv = concave_vertices(&p, 0.2);
    let grips = all_grips(&cv, Method::Brute);
    assert!(grips.iter().any(|g| {
        let (a, b) = (cv[g.a].notch.vertex, cv[g.b].notch.vertex);
        (a == [1.0, 1.0] && b == [4.0, 3.5]) || (b == [1.0, 1.0] && a == [4.0, 3.5])
    }));
    // Through the CLI.
    let dir = std::env::temp_dir().join("fixel-vgrip-test");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("plate.dxf");
    std::fs::write(&f, DXF_PLATE).unwrap();
    let (code, out, err) = fixel(&[
        "vgrip",
        f.to_str().unwrap(),
        "--jaw-radius",
        "0.2",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(!v["grips"].as_array().unwrap().is_empty());
    // An open outline is an input error.
    let open = DXF_PLATE.replace(
        "0\nLINE\n8\n0\n10\n1.0\n20\n3.5\n30\n0.0\n11\n1.0\n21\n1.0\n31\n0.0\n",
        "",
    );
    assert!(fixel_host::io::dxf::outline_from_str(&open, None).is_err());
}

/// The ranking of v-grips tied by a symmetry of the part (the two holes of
/// the plate, the star's rotations) does not depend on where the part is
/// drawn or in what units: the grips are listed in the same order, by
/// their vertices, at every scale and offset.
#[test]
fn tied_grips_keep_their_order_under_scaling_and_translation() {
    for file in ["vgrip_two_holes.json", "vgrip_star.toml"] {
        let path = format!("{}/../examples/parts/{file}", env!("CARGO_MANIFEST_DIR"));
        let (poly, r) = fixel_host::io::part_file::load_polygon(path.as_ref(), None).unwrap();
        let r = r.unwrap_or(0.0);
        let order = |s: f64, t: [f64; 2]| {
            let map = |ring: &Vec<[f64; 2]>| -> Vec<[f64; 2]> {
                ring.iter()
                    .map(|p| [s * p[0] + t[0], s * p[1] + t[1]])
                    .collect()
            };
            let moved = Polygon::new(map(&poly.outer), poly.holes.iter().map(map).collect());
            let cv = concave_vertices(&moved, s * r);
            all_grips(&cv, Method::Brute)
                .iter()
                .map(|g| (g.a, g.b))
                .collect::<Vec<_>>()
        };
        let want = order(1.0, [0.0, 0.0]);
        assert!(want.len() >= 2, "{file}: {want:?}");
        for (s, t) in [
            (25.4, [0.0, 0.0]),
            (1e3, [0.0, 0.0]),
            (1.0, [0.1, 0.3]),
            (0.7, [1e3, -2e3]),
        ] {
            assert_eq!(order(s, t), want, "{file} scaled {s}, moved {t:?}");
        }
    }
}
