//! The v-grip report of a polygon as a library call: [`analyse`] finds the
//! concave vertices, every v-grip among them, and why there is none when
//! there is none (the fields `fixel vgrip --json` prints).

use crate::geom::P2;
use crate::geom::Polygon;
use crate::vgrip::{Concave, Grip, Method, all_grips, concave_vertices};
use fixel_core::vgrip::Kind;
use serde::Serialize;

/// One grip in the JSON report.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct GripOut {
    /// Vertex of jaw a.
    pub a: P2,
    /// Vertex of jaw b.
    pub b: P2,
    /// Jaw centres [c_a, c_b].
    pub jaw_centres: [P2; 2],
    /// "contracting" | "expanding".
    pub kind: &'static str,
    /// Orientation sensitivity R_z by LP (rad per unit relaxation; lower is better).
    pub quality: f64,
    /// Closed form 1/(d tan φ_min).
    pub quality_closed_form: f64,
    /// d · R_z (scale-invariant).
    pub quality_scaled: f64,
    /// Jaw-centre distance.
    pub distance: f64,
    /// Indices into `concave_vertices`.
    pub vertices: [usize; 2],
    /// Free-space regions of the jaws ("outside" or "hole k").
    pub regions: [String; 2],
}

/// The v-grips of a part (the JSON report of `fixel vgrip`).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Report {
    /// The concave vertices.
    pub concave_vertices: Vec<P2>,
    /// Jaw centres (same order).
    pub jaw_centres: Vec<P2>,
    /// Whether each jaw fits.
    pub jaw_clear: Vec<bool>,
    /// Grips, best first.
    pub grips: Vec<GripOut>,
    /// Jaw radius used.
    pub jaw_radius: f64,
    /// Enumeration used.
    pub method: &'static str,
    /// Why there are no grips, when there are none.
    pub message: Option<String>,
}

fn region_name(r: Option<usize>) -> String {
    match r {
        Some(0) => "outside".into(),
        Some(k) => format!("hole {}", k - 1),
        None => "material".into(),
    }
}

/// The name of a grip kind in the report: "contracting" or "expanding".
pub fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Contracting => "contracting",
        Kind::Expanding => "expanding",
    }
}

/// The v-grips of `poly` for jaws of radius `r`, with the concave vertices
/// and grips they came from (for pictures).
pub fn analyse(poly: &Polygon, r: f64, method: Method) -> (Report, Vec<Concave>, Vec<Grip>) {
    let cv = concave_vertices(poly, r);
    let grips = all_grips(&cv, method);
    let clear = cv.iter().filter(|c| c.clear).count();
    let message = if cv.is_empty() {
        Some("the part has no concave vertices, so it has no v-grip".to_string())
    } else if clear < 2 {
        Some(format!(
            "only {clear} of {} concave vertices can seat a jaw of radius {r}: no v-grip",
            cv.len()
        ))
    } else if grips.is_empty() {
        Some(format!(
            "no pair of the {clear} seatable concave vertices gives form closure: no v-grip"
        ))
    } else {
        None
    };
    let report = Report {
        concave_vertices: cv.iter().map(|c| c.notch.vertex).collect(),
        jaw_centres: cv.iter().map(|c| c.notch.centre).collect(),
        jaw_clear: cv.iter().map(|c| c.clear).collect(),
        grips: grips
            .iter()
            .map(|g| GripOut {
                a: cv[g.a].notch.vertex,
                b: cv[g.b].notch.vertex,
                jaw_centres: [cv[g.a].notch.centre, cv[g.b].notch.centre],
                kind: kind_name(g.kind),
                quality: g.quality,
                quality_closed_form: g.quality_closed_form,
                quality_scaled: g.quality_scaled,
                distance: g.distance,
                vertices: [g.a, g.b],
                regions: [region_name(cv[g.a].region), region_name(cv[g.b].region)],
            })
            .collect(),
        jaw_radius: r,
        method: match method {
            Method::Brute => "brute",
            Method::Wedge => "wedge",
            Method::Auto => "auto",
        },
        message,
    };
    (report, cv, grips)
}
