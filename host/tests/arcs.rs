//! Arcs stay arcs (issues 14.2, 15.2, 15.6): round holes, fillets and slots
//! are smooth boundary, so no jaw seats on them however finely they are
//! drawn and in whatever units; DXF arcs, circles, bulges, R12 polylines,
//! mirrored entities and layers read as CAD draws them; bad arcs are errors.

use fixel_host::geom::outline::{ARC_SAGITTA, Loop, Outline};
use fixel_host::geom::{P2, Polygon, PolygonError};
use fixel_host::io::dxf::outline_from_str;
use fixel_host::part::PartFile;
use fixel_host::vgrip::{Method, all_grips, concave_vertices};
use std::f64::consts::PI;

/// The corners that can seat a jaw, and the grips' jaw vertices, sorted.
fn seats_and_grips(p: &Polygon, r: f64) -> (Vec<P2>, Vec<[P2; 2]>) {
    let cv = concave_vertices(p, r);
    let mut seats: Vec<P2> = cv.iter().map(|c| c.notch.vertex).collect();
    seats.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut grips: Vec<[P2; 2]> = all_grips(&cv, Method::Brute)
        .iter()
        .map(|g| {
            let mut ab = [cv[g.a].notch.vertex, cv[g.b].notch.vertex];
            ab.sort_by(|a, b| a.partial_cmp(b).unwrap());
            ab
        })
        .collect();
    grips.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (seats, grips)
}

fn scaled(v: &[P2], s: f64) -> Vec<P2> {
    v.iter().map(|p| [p[0] * s, p[1] * s]).collect()
}

fn close(a: &[P2], b: &[P2], tol: f64) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| (p[0] - q[0]).abs() <= tol && (p[1] - q[1]).abs() <= tol)
}

/// A 100 × 60 plate, a round hole r = 10 at (30, 30) and a square hole.
fn plate_json(s: f64) -> String {
    format!(
        r#"{{"outer": [[0,0],[{a},0],[{a},{b}],[0,{b}]],
            "holes": [{{"circle": [{c}, {c}, {r}]}},
                      [[{x0},{y0}],[{x1},{y0}],[{x1},{y1}],[{x0},{y1}]]]}}"#,
        a = 100.0 * s,
        b = 60.0 * s,
        c = 30.0 * s,
        r = 10.0 * s,
        x0 = 60.0 * s,
        x1 = 80.0 * s,
        y0 = 20.0 * s,
        y1 = 40.0 * s
    )
}

/// The same plate as a DXF drawing, its round hole drawn as `circle` (a
/// CIRCLE, two ARCs, or an LWPOLYLINE of two bulges).
fn plate_dxf(s: f64, circle: &str) -> String {
    let f = |x: f64| format!("{}", x * s);
    let mut d = String::from("0\nSECTION\n2\nENTITIES\n");
    let lw = |pts: &[(f64, f64, f64)], layer: &str| {
        let mut e = format!("0\nLWPOLYLINE\n8\n{layer}\n90\n{}\n70\n1\n", pts.len());
        for (x, y, b) in pts {
            e += &format!("10\n{}\n20\n{}\n", f(*x), f(*y));
            if *b != 0.0 {
                e += &format!("42\n{b}\n");
            }
        }
        e
    };
    d += &lw(
        &[(0., 0., 0.), (100., 0., 0.), (100., 60., 0.), (0., 60., 0.)],
        "PART",
    );
    d += &lw(
        &[
            (60., 20., 0.),
            (80., 20., 0.),
            (80., 40., 0.),
            (60., 40., 0.),
        ],
        "PART",
    );
    match circle {
        "circle" => {
            d += &format!(
                "0\nCIRCLE\n8\nPART\n10\n{}\n20\n{}\n40\n{}\n",
                f(30.),
                f(30.),
                f(10.)
            )
        }
        "arcs" => {
            for (a0, a1) in [(0.0, 180.0), (180.0, 360.0)] {
                d += &format!(
                    "0\nARC\n8\nPART\n10\n{}\n20\n{}\n40\n{}\n50\n{a0}\n51\n{a1}\n",
                    f(30.),
                    f(30.),
                    f(10.)
                );
            }
        }
        _ => d += &lw(&[(20., 30., 1.0), (40., 30., 1.0)], "PART"),
    }
    d + "0\nENDSEC\n0\nEOF\n"
}

#[test]
fn a_round_hole_seats_no_jaw_in_any_drawing_or_unit() {
    let part: PartFile = fixel_host::io::from_json_str(&plate_json(1.0)).unwrap();
    let base = part.polygon().unwrap();
    let (seats, grips) = seats_and_grips(&base, 2.0);
    // only the square hole's four corners seat a jaw; its two diagonals grip
    assert_eq!(
        seats,
        vec![[60.0, 20.0], [60.0, 40.0], [80.0, 20.0], [80.0, 40.0]]
    );
    assert_eq!(grips.len(), 2, "{grips:?}");
    for s in [1.0, 25.4, 1.0 / 25.4, 1e3] {
        let json: PartFile = fixel_host::io::from_json_str(&plate_json(s)).unwrap();
        let mut polys = vec![json.polygon().unwrap()];
        for how in ["circle", "arcs", "bulges"] {
            polys.push(
                outline_from_str(&plate_dxf(s, how), None)
                    .unwrap()
                    .polygon()
                    .unwrap(),
            );
        }
        for p in &polys {
            let (st, gs) = seats_and_grips(p, 2.0 * s);
            assert!(
                close(&st, &scaled(&seats, s), 1e-9 * s),
                "scale {s}: {st:?}"
            );
            assert_eq!(gs.len(), grips.len(), "scale {s}");
            for (g, h) in gs.iter().zip(&grips) {
                assert!(close(g, &scaled(h, s), 1e-9 * s), "scale {s}: {g:?}");
            }
        }
    }
    // however finely the circle is flattened
    let o = part.outline().unwrap();
    for sag in [1e-2, 1e-4, 1e-6] {
        let p = o.polygon_at(sag * o.diagonal(), f64::INFINITY).unwrap();
        assert!(p.holes[0].len() >= 8);
        assert_eq!(
            seats_and_grips(&p, 2.0),
            (seats.clone(), grips.clone()),
            "sag {sag}"
        );
    }
}

/// A rounded-corner slot (lines joined tangentially by quarter arcs, and a
/// slot of two half circles) has no corner at all.
#[test]
fn fillets_and_slots_are_smooth() {
    let t = (PI / 8.0).tan(); // bulge of a quarter circle
    let rounded = Loop {
        points: vec![
            [62.0, 20.0],
            [78.0, 20.0],
            [80.0, 22.0],
            [80.0, 38.0],
            [78.0, 40.0],
            [62.0, 40.0],
            [60.0, 38.0],
            [60.0, 22.0],
        ],
        bulges: vec![0.0, t, 0.0, t, 0.0, t, 0.0, t],
    };
    let slot = Loop {
        points: vec![[20.0, 25.0], [40.0, 25.0], [40.0, 35.0], [20.0, 35.0]],
        bulges: vec![0.0, 1.0, 0.0, 1.0],
    };
    let o = Outline {
        outer: Loop::polygon(vec![[0.0, 0.0], [100.0, 0.0], [100.0, 60.0], [0.0, 60.0]]),
        holes: vec![rounded.clone(), slot.clone()],
    };
    let p = o.polygon().unwrap();
    assert!(concave_vertices(&p, 1.0).is_empty());
    // the areas: the rounded square loses 4 (1 − π/4)·2², the slot is a
    // 20 × 10 rectangle plus a circle of radius 5
    assert!((rounded.area().abs() - (400.0 - 4.0 * (4.0 - PI))).abs() < 1e-9);
    assert!((slot.area().abs() - (200.0 + 25.0 * PI)).abs() < 1e-9);
    // the same square with sharp corners seats four jaws
    let sharp = Outline {
        holes: vec![Loop::polygon(vec![
            [60.0, 20.0],
            [80.0, 20.0],
            [80.0, 40.0],
            [60.0, 40.0],
        ])],
        ..o
    };
    assert_eq!(concave_vertices(&sharp.polygon().unwrap(), 1.0).len(), 4);
}

#[test]
fn flattened_arcs_lie_on_their_circle() {
    let c = Loop::circle([3.0, -2.0], 5.0);
    assert!((c.area() - 25.0 * PI).abs() < 1e-12);
    let o = Outline {
        outer: c,
        holes: vec![],
    };
    let p = o.polygon().unwrap();
    for q in &p.outer {
        assert!(((q[0] - 3.0).hypot(q[1] + 2.0) - 5.0).abs() < 1e-12);
    }
    // the sagitta bound: the inscribed polygon's area is within 2π r s of π r²
    let s = ARC_SAGITTA * o.diagonal();
    let a = fixel_host::geom::polygon_area(&p.outer);
    assert!(a < 25.0 * PI && a > 25.0 * PI - 2.0 * PI * 5.0 * s, "{a}");
}

#[test]
fn bad_arcs_are_errors_not_hangs() {
    let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let with = |b: f64| Outline {
        outer: Loop {
            points: square.clone(),
            bulges: vec![b, 0.0, 0.0, 0.0],
        },
        holes: vec![],
    };
    assert!(matches!(
        with(f64::NAN).polygon(),
        Err(PolygonError::BadArc { .. })
    ));
    assert!(matches!(
        with(f64::INFINITY).polygon(),
        Err(PolygonError::BadArc { .. })
    ));
    // a near-full circle through two close points: a circle of radius ~1e12,
    // refused by its point count before any is made
    let huge = with(1e12).polygon_at(1e-9, f64::INFINITY);
    assert!(
        matches!(huge, Err(PolygonError::TooManyPoints { .. })),
        "{huge:?}"
    );
    // in the part file
    let e = fixel_host::io::from_json_str::<PartFile>(r#"{"outer": [[0,0],[1,0,2,3],[0,1]]}"#)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("vertex 1: expected [x, y] or [x, y, bulge]"),
        "{e}"
    );
    let e = fixel_host::io::from_json_str::<PartFile>(
        r#"{"outer": [[0,0],[9,0],[0,9]], "holes": [{"circle": [1, 1, -1]}]}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("radius > 0"), "{e}");
}

#[test]
fn dxf_as_cad_draws_it() {
    let plate = plate_dxf(1.0, "circle");
    // a border frame and a centre line on their own layers are left out...
    let frame = "0\nLWPOLYLINE\n8\nBORDER\n90\n4\n70\n1\n10\n-50\n20\n-50\n10\n150\n20\n-50\n10\n150\n20\n110\n10\n-50\n20\n110\n\
0\nLINE\n8\n0\n6\nCENTER\n10\n30\n20\n15\n11\n30\n21\n45\n";
    let framed = plate.replace("0\nENDSEC", &format!("{frame}0\nENDSEC"));
    let want = outline_from_str(&plate, None).unwrap();
    assert_eq!(outline_from_str(&framed, None).unwrap(), want);
    // ...and --layer picks a layer
    assert_eq!(outline_from_str(&framed, Some("part")).unwrap(), want);
    let b = outline_from_str(&framed, Some("BORDER")).unwrap();
    assert!((b.outer.area().abs() - 200.0 * 160.0).abs() < 1e-9);
    let e = outline_from_str(&framed, Some("nope"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no outline entities on layer `nope`") && e.contains("BORDER"),
        "{e}"
    );
    // R12 POLYLINE/VERTEX/SEQEND reads as the LWPOLYLINE does
    let r12 = plate.replace(
        "0\nLWPOLYLINE\n8\nPART\n90\n4\n70\n1\n10\n60\n20\n20\n10\n80\n20\n20\n10\n80\n20\n40\n10\n60\n20\n40\n",
        "0\nPOLYLINE\n8\nPART\n66\n1\n70\n1\n0\nVERTEX\n8\nPART\n10\n60\n20\n20\n0\nVERTEX\n8\nPART\n10\n80\n20\n20\n\
0\nVERTEX\n8\nPART\n10\n80\n20\n40\n0\nVERTEX\n8\nPART\n10\n60\n20\n40\n0\nSEQEND\n",
    );
    assert_ne!(r12, plate);
    assert_eq!(outline_from_str(&r12, None).unwrap(), want);
    // an arc with extrusion (0, 0, −1) is mirrored back: the circle at
    // OCS x = −30 is the one at x = 30
    let mirrored = plate.replace(
        "0\nCIRCLE\n8\nPART\n10\n30\n20\n30\n40\n10\n",
        "0\nCIRCLE\n8\nPART\n10\n-30\n20\n30\n40\n10\n230\n-1\n",
    );
    assert_ne!(mirrored, plate);
    let m = outline_from_str(&mirrored, None)
        .unwrap()
        .polygon()
        .unwrap();
    assert_eq!(
        seats_and_grips(&m, 2.0),
        seats_and_grips(&want.polygon().unwrap(), 2.0)
    );
    let hole = m
        .holes
        .iter()
        .find(|h| h.iter().all(|p| p[0] < 45.0))
        .unwrap();
    assert!(
        hole.iter()
            .all(|p| ((p[0] - 30.0).hypot(p[1] - 30.0) - 10.0).abs() < 1e-9)
    );
    // bad numbers are errors naming the entity
    let e = outline_from_str(&plate.replace("10\n100\n20\n0\n", "10\n1OO\n20\n0\n"), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("LWPOLYLINE") && e.contains("1OO"), "{e}");
    let e = outline_from_str(
        &plate.replace("40\n10\n0\nENDSEC", "40\n-10\n0\nENDSEC"),
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("radius > 0"), "{e}");
    let e = outline_from_str(
        &plate_dxf(1.0, "arcs").replace("50\n0\n51\n180\n", "50\ninf\n51\n180\n"),
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("ARC"), "{e}");
}

#[test]
fn binary_dxf_is_refused_by_name() {
    let dir = std::env::temp_dir().join(format!("fixel-arcs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("part.dxf");
    std::fs::write(&f, b"AutoCAD Binary DXF\r\n\x1a\x00\x00\x00").unwrap();
    let e = fixel_host::io::dxf::load_outline(&f, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("binary DXF") && e.contains("part.dxf"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// DXF text of `entities` (already group-code text) with `blocks`, each
/// (name, base point, entity text).
fn dxf_with_blocks(blocks: &[(&str, P2, String)], entities: &str) -> String {
    let mut d = String::from("0\nSECTION\n2\nBLOCKS\n");
    for (name, base, body) in blocks {
        d += &format!(
            "0\nBLOCK\n8\n0\n2\n{name}\n70\n0\n10\n{}\n20\n{}\n{body}0\nENDBLK\n8\n0\n",
            base[0], base[1]
        );
    }
    d += "0\nENDSEC\n0\nSECTION\n2\nENTITIES\n";
    d += entities;
    d += "0\nENDSEC\n0\nEOF\n";
    d
}

/// A closed LWPOLYLINE on `layer` (x, y, bulge per vertex).
fn lwpoly(pts: &[(f64, f64, f64)], layer: &str) -> String {
    let mut e = format!("0\nLWPOLYLINE\n8\n{layer}\n90\n{}\n70\n1\n", pts.len());
    for (x, y, b) in pts {
        e += &format!("10\n{x}\n20\n{y}\n42\n{b}\n");
    }
    e
}

fn insert(block: &str, layer: &str, at: P2, extra: &str) -> String {
    format!(
        "0\nINSERT\n8\n{layer}\n2\n{block}\n10\n{}\n20\n{}\n{extra}",
        at[0], at[1]
    )
}

fn bbox(l: &Loop) -> [f64; 4] {
    let xs = l.points.iter().map(|p| p[0]);
    let ys = l.points.iter().map(|p| p[1]);
    [
        xs.clone().fold(f64::INFINITY, f64::min),
        ys.clone().fold(f64::INFINITY, f64::min),
        xs.fold(f64::NEG_INFINITY, f64::max),
        ys.fold(f64::NEG_INFINITY, f64::max),
    ]
}

/// Block references (issue 15.6): a part drawn as a block, with its round
/// hole a nested block, placed by an INSERT with base point, scale,
/// rotation and mirror, reads as the same part placed there; arrays,
/// layer-0 inheritance and the bounds on nesting and size.
#[test]
fn block_references_are_placed_as_cad_places_them() {
    // 40 × 20 plate with a slot end (bulge) and a hole of radius 3 at (10, 10)
    let plate = lwpoly(
        &[
            (0., 0., 0.),
            (40., 0., 0.),
            (40., 20., 1.),
            (40., 10., 0.),
            (0., 20., 0.),
        ],
        "0",
    );
    let hole = "0\nCIRCLE\n8\n0\n10\n0\n20\n0\n40\n3\n".to_string();
    let blocks = [
        ("HOLE", [0.0, 0.0], hole.clone()),
        (
            "PLATE",
            [20.0, 10.0],
            plate.clone() + &insert("HOLE", "0", [10.0, 10.0], ""),
        ),
    ];
    let direct = outline_from_str(
        &dxf_with_blocks(
            &[],
            &(plate.clone() + &hole.replace("10\n0\n20\n0\n", "10\n10\n20\n10\n")),
        ),
        None,
    )
    .unwrap();
    // plain, scaled 2 and turned 90°, mirrored by a negative scale, and
    // mirrored by a −z extrusion
    for (extra, scale) in [
        ("", 1.0),
        ("41\n2\n42\n2\n50\n90\n", 2.0),
        ("41\n-0.5\n42\n0.5\n50\n30\n", 0.5),
        ("41\n1\n42\n1\n210\n0\n220\n0\n230\n-1\n", 1.0),
    ] {
        let d = dxf_with_blocks(&blocks, &insert("PLATE", "PART", [100.0, 50.0], extra));
        let o = outline_from_str(&d, None).unwrap_or_else(|e| panic!("{extra:?}: {e}"));
        assert_eq!(o.holes.len(), 1, "{extra:?}");
        let (a, a0) = (o.outer.area(), direct.outer.area());
        // area scales with s², and a mirror keeps the outline's orientation
        // as drawn reversed: |area| is what must agree
        assert!(
            (a.abs() - scale * scale * a0.abs()).abs() < 1e-9 * a0.abs(),
            "{extra:?}: {a} vs {a0}"
        );
        let h = o.holes[0].area().abs();
        assert!(
            (h - scale * scale * PI * 9.0).abs() < 1e-9 * h,
            "{extra:?}: hole {h}"
        );
    }
    // no rotation, no scale: the base point (20, 10) goes to (100, 50)
    // (vertex boxes: the slot's arc bulges past them)
    let d = dxf_with_blocks(&blocks, &insert("PLATE", "PART", [100.0, 50.0], ""));
    let o = outline_from_str(&d, None).unwrap();
    let b = bbox(&o.outer);
    assert!(
        close(
            &[[b[0], b[1]], [b[2], b[3]]],
            &[[80.0, 40.0], [120.0, 60.0]],
            1e-9
        ),
        "{b:?}"
    );
    // rotated by 90°: x ↦ −y about the insertion point
    let d = dxf_with_blocks(&blocks, &insert("PLATE", "PART", [0.0, 0.0], "50\n90\n"));
    let o = outline_from_str(&d, None).unwrap();
    let b = bbox(&o.outer);
    assert!(
        close(
            &[[b[0], b[1]], [b[2], b[3]]],
            &[[-10.0, -20.0], [10.0, 20.0]],
            1e-9
        ),
        "{b:?}"
    );

    // an array of 3 × 2 holes, 10 apart, in a 50 × 40 plate
    let big = lwpoly(
        &[(0., 0., 0.), (50., 0., 0.), (50., 40., 0.), (0., 40., 0.)],
        "PART",
    );
    let arr = insert(
        "HOLE",
        "PART",
        [10.0, 10.0],
        "70\n3\n71\n2\n44\n15\n45\n20\n",
    );
    let o = outline_from_str(&dxf_with_blocks(&blocks, &(big.clone() + &arr)), None).unwrap();
    assert_eq!(o.holes.len(), 6);
    // a frame block inserted on a BORDER layer: its layer-0 lines are the
    // border's, left out by default
    let frame = lwpoly(
        &[
            (-10., -10., 0.),
            (60., -10., 0.),
            (60., 50., 0.),
            (-10., 50., 0.),
        ],
        "0",
    );
    let with_frame = dxf_with_blocks(
        &[("FRAME", [0.0, 0.0], frame)],
        &(big.clone() + &insert("FRAME", "BORDER", [0.0, 0.0], "")),
    );
    let o = outline_from_str(&with_frame, None).unwrap();
    assert!((o.outer.area().abs() - 2000.0).abs() < 1e-9);
    assert!(o.holes.is_empty());
    // errors, each naming the block
    let err = |blocks: &[(&str, P2, String)], ents: &str| {
        outline_from_str(&dxf_with_blocks(blocks, ents), None)
            .unwrap_err()
            .to_string()
    };
    let e = err(
        &blocks,
        &insert("PLATE", "PART", [0.0, 0.0], "41\n2\n42\n1\n"),
    );
    assert!(e.contains("`PLATE`") && e.contains("ellipses"), "{e}");
    let e = err(&blocks, &insert("NOPE", "PART", [0.0, 0.0], ""));
    assert!(e.contains("`NOPE`") && e.contains("no such block"), "{e}");
    let selfish = [("LOOP", [0.0, 0.0], insert("LOOP", "0", [1.0, 0.0], ""))];
    let e = err(&selfish, &insert("LOOP", "PART", [0.0, 0.0], ""));
    assert!(e.contains("nest deeper"), "{e}");
    let e = err(
        &blocks,
        &insert("HOLE", "PART", [0.0, 0.0], "70\n100000\n71\n100000\n"),
    );
    assert!(e.contains("more than 1000000"), "{e}");
    // nested arrays multiply: 1000 × (1000 copies) is refused before it is made
    let row = [
        ("HOLE", [0.0, 0.0], hole.clone()),
        (
            "ROW",
            [0.0, 0.0],
            insert("HOLE", "0", [0.0, 0.0], "70\n1000\n44\n7\n"),
        ),
    ];
    let e = err(
        &row,
        &insert("ROW", "PART", [0.0, 0.0], "71\n1001\n45\n7\n"),
    );
    assert!(e.contains("more than 1000000"), "{e}");
    let e = err(&blocks, &insert("HOLE", "PART", [0.0, 0.0], "41\nnan\n"));
    assert!(
        e.contains("`HOLE`") && e.contains("not a finite number"),
        "{e}"
    );
}
