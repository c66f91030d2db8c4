//! Candidate fixel sites on a solid's surface, for [`super::design`].
//!
//! The flat faces of the part are found (triangles grouped by plane). For
//! 3-2-1 locating, the largest face is the primary datum, the largest face
//! square to it the secondary, and the largest face square to both the
//! tertiary; spread sites on them may be locators (or supports), sites on
//! every other face are clamps. Parts without three such faces take
//! sites sampled over the whole surface, any role.

use super::design::{CandidateIn, Role};
use crate::sampling::stream;
use crate::solid::{Solid, V3};
use rand::Rng;
use serde::Serialize;
use std::collections::HashMap;

/// A flat face: triangles on one plane.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Face {
    /// Outward unit normal.
    pub normal: V3,
    /// Area.
    pub area: f64,
    /// Its triangles.
    #[serde(skip)]
    pub triangles: Vec<usize>,
}

/// Where the sites come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Layout {
    /// 3-2-1 datums (locators) and clamp sites on the other flat faces.
    ThreeTwoOne,
    /// `n` sites (at most [`MAX_SITES`]) sampled by area over the whole surface, any role.
    Sampled(usize),
    /// Sites spread on surface regions the user gives.
    Regions(Vec<RegionIn>),
}

/// A surface region given by the user: the surface within `radius` of the
/// surface point nearest `point`, on the same side (normals within 45° of
/// that point's), with `sites` spread sites of one role.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RegionIn {
    /// A point on or near the surface.
    pub point: V3,
    /// The region's radius around it (mesh units).
    pub radius: f64,
    /// What its sites may be used for (default any).
    #[serde(default)]
    pub role: Role,
    /// Sites spread on it (1..=16, default 3).
    #[serde(default = "three")]
    pub sites: usize,
}

fn three() -> usize {
    3
}

/// The sites and where they are.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sites {
    /// The candidates, in the design's terms.
    pub candidates: Vec<CandidateIn>,
    /// For 3-2-1: the primary, secondary and tertiary datum faces.
    pub datums: Vec<Face>,
}

/// Cosine under which two faces count as square to each other (about 84°).
const SQUARE: f64 = 0.1;
/// Sites spread on each datum face: primary, secondary, tertiary.
const DATUM_SITES: [usize; 3] = [5, 3, 2];
/// Clamp sites on each other flat face.
const CLAMP_SITES: usize = 2;
/// Faces smaller than this share of the area carry no clamp sites.
const SMALL_FACE: f64 = 0.002;
/// A datum face holds at least this share of the area (a sphere's facets
/// are flat but no datum).
const DATUM_FACE: f64 = 0.01;
/// The most candidate sites: the design's wrench capacity.
pub const MAX_SITES: usize = crate::rigid::grasp::CAPACITY;

/// The flat faces of `solid`, largest first: triangles grouped by their
/// plane (normal and offset rounded to 1e-6 of the part's size).
pub fn flat_faces(solid: &Solid) -> Vec<Face> {
    let q = |x: f64| (x * 1e6).round() as i64;
    let mut by_plane: HashMap<[i64; 4], Face> = HashMap::new();
    for f in (0..solid.triangles()).filter(|&f| solid.has_normal(f)) {
        let n = solid.normal(f);
        let d = crate::solid::dot(n, solid.corners(f)[0]) / solid.diagonal;
        let face = by_plane
            .entry([q(n[0]), q(n[1]), q(n[2]), q(d)])
            .or_insert(Face {
                normal: n,
                area: 0.0,
                triangles: vec![],
            });
        face.area += solid.face_area(f);
        face.triangles.push(f);
    }
    let mut faces: Vec<Face> = by_plane.into_values().collect();
    faces.sort_by(|a, b| {
        b.area
            .total_cmp(&a.area)
            .then(a.triangles[0].cmp(&b.triangles[0]))
    });
    faces
}

/// The candidate sites of `layout` on `solid`; `Err` names why 3-2-1
/// datums cannot be found.
pub fn sites(solid: &Solid, layout: &Layout, seed: u64) -> Result<Sites, String> {
    match layout {
        &Layout::Sampled(n) => {
            let mut rng = stream(seed, 0);
            let candidates = (0..n)
                .filter_map(|_| {
                    let h = solid.sample(rng.random());
                    solid
                        .has_normal(h.face)
                        .then(|| site(h.point, h.normal, Role::Any))
                })
                .collect();
            Ok(Sites {
                candidates,
                datums: vec![],
            })
        }
        Layout::ThreeTwoOne => three_two_one(solid, seed),
        Layout::Regions(regions) => given_regions(solid, regions, seed),
    }
}

fn given_regions(solid: &Solid, regions: &[RegionIn], seed: u64) -> Result<Sites, String> {
    let total: usize = regions.iter().map(|r| r.sites).sum();
    if regions.is_empty() || total > MAX_SITES {
        return Err(format!(
            "regions: give 1 to {MAX_SITES} sites in all, got {total} in {} regions",
            regions.len()
        ));
    }
    let mut candidates = Vec::with_capacity(total);
    for (i, r) in regions.iter().enumerate() {
        let at = |m: String| format!("regions[{i}]: {m}");
        if !(r.radius > 0.0 && r.radius.is_finite()) || r.point.iter().any(|x| !x.is_finite()) {
            return Err(at(
                "`point` must be 3 finite numbers and `radius` a finite number > 0".into(),
            ));
        }
        if !(1..=16).contains(&r.sites) {
            return Err(at(format!("`sites` must be 1..=16, got {}", r.sites)));
        }
        let centre = solid
            .closest(r.point)
            .ok_or_else(|| at("no surface point near it".into()))?;
        let triangles: Vec<usize> = (0..solid.triangles())
            .filter(|&f| {
                let c = solid.corners(f);
                let mid: V3 = std::array::from_fn(|j| (c[0][j] + c[1][j] + c[2][j]) / 3.0);
                solid.has_normal(f)
                    && crate::solid::norm(crate::solid::sub(mid, centre.point)) <= r.radius
                    && crate::solid::dot(solid.normal(f), centre.normal)
                        > std::f64::consts::FRAC_1_SQRT_2
            })
            .collect();
        // a radius below the triangles' size: the nearest point's triangle
        let triangles = if triangles.is_empty() {
            vec![centre.face]
        } else {
            triangles
        };
        let area = triangles.iter().map(|&f| solid.face_area(f)).sum();
        let patch = Face {
            normal: centre.normal,
            area,
            triangles,
        };
        for (p, f) in spread(
            solid,
            &patch,
            r.sites,
            seed + i as u64,
            Some((centre.point, r.radius)),
        ) {
            candidates.push(site(p, solid.normal(f), r.role));
        }
    }
    Ok(Sites {
        candidates,
        datums: vec![],
    })
}

fn three_two_one(solid: &Solid, seed: u64) -> Result<Sites, String> {
    let faces = flat_faces(solid);
    let square = |a: &Face, b: &Face| crate::solid::dot(a.normal, b.normal).abs() < SQUARE;
    let mut datums: Vec<usize> = Vec::new();
    for (i, f) in faces.iter().enumerate() {
        let large = f.area >= DATUM_FACE * solid.area;
        if large && datums.len() < 3 && datums.iter().all(|&d| square(&faces[d], f)) {
            datums.push(i);
        }
    }
    if datums.len() < 3 {
        return Err(format!(
            "no three mutually square flat faces of at least 1 % of the surface for 3-2-1 locating ({} flat faces, {} such): sample sites over the surface or give regions instead",
            faces.len(),
            datums.len()
        ));
    }
    let mut candidates = Vec::new();
    for (k, &d) in datums.iter().enumerate() {
        for (p, _) in spread(solid, &faces[d], DATUM_SITES[k], seed + k as u64, None) {
            candidates.push(site(p, faces[d].normal, Role::Any));
        }
    }
    // the largest other faces first, while the design's capacity lasts
    for (i, f) in faces.iter().enumerate() {
        if candidates.len() + CLAMP_SITES > MAX_SITES {
            break;
        }
        if !datums.contains(&i) && f.area >= SMALL_FACE * solid.area {
            for (p, _) in spread(solid, f, CLAMP_SITES, seed + 3 + i as u64, None) {
                candidates.push(site(p, f.normal, Role::Clamp));
            }
        }
    }
    let datums = datums.iter().map(|&d| faces[d].clone()).collect();
    Ok(Sites { candidates, datums })
}

/// A site at `p` on a face of outward normal `n` (the design takes inward normals).
fn site(p: V3, n: V3, role: Role) -> CandidateIn {
    CandidateIn {
        p: p.to_vec(),
        n: n.iter().map(|x| -x).collect(),
        role,
    }
}

/// `k` points spread over `face`: 64 drawn by area, those clear of its
/// edges kept, then farthest-point picks from the one farthest from their mean.
fn spread(
    solid: &Solid,
    face: &Face,
    k: usize,
    seed: u64,
    within: Option<(V3, f64)>,
) -> Vec<(V3, usize)> {
    let mut rng = stream(seed, 1 << 50);
    let total = face.area;
    let mut cdf = Vec::with_capacity(face.triangles.len());
    let mut acc = 0.0;
    for &f in &face.triangles {
        acc += solid.face_area(f);
        cdf.push(acc);
    }
    let draw = |u: [f64; 3]| {
        let i = cdf
            .partition_point(|&c| c <= u[0] * total)
            .min(cdf.len() - 1);
        let [a, b, c] = solid.corners(face.triangles[i]);
        let (mut s, mut t) = (u[1], u[2]);
        if s + t > 1.0 {
            (s, t) = (1.0 - s, 1.0 - t);
        }
        let p: V3 = std::array::from_fn(|j| a[j] + s * (b[j] - a[j]) + t * (c[j] - a[j]));
        (p, face.triangles[i])
    };
    let inside =
        |p: V3| within.is_none_or(|(c, r)| crate::solid::norm(crate::solid::sub(p, c)) <= r);
    // 64 points inside the ball (if any), from at most 4096 draws
    let pool: Vec<(V3, usize)> = (0..4096)
        .map(|_| draw(rng.random()))
        .filter(|x| inside(x.0))
        .take(64)
        .collect();
    if pool.is_empty() {
        return within
            .map(|(c, _)| solid.closest(c).map(|h| (h.point, h.face)))
            .into_iter()
            .flatten()
            .collect();
    }
    // keep the points with a disc of 8 % of the face's size around them on
    // the face (fixels do not sit on an edge), unless none has one
    let members: std::collections::HashSet<usize> = face.triangles.iter().copied().collect();
    let reach = 0.08 * total.sqrt();
    // a disc point beyond a flat face's edge is off it (an edge's closest
    // point could be given to either side); on a curved patch the disc
    // leaves the surface: a quarter of the reach is allowed
    let flat = face
        .triangles
        .iter()
        .all(|&f| crate::solid::dot(solid.normal(f), face.normal) > 1.0 - 1e-12);
    let off = if flat {
        1e-9 * solid.diagonal
    } else {
        0.25 * reach
    };
    let clear = |&(p, f): &(V3, usize)| {
        let (t1, t2) = crate::sampling::antipodal::tangents(solid.normal(f));
        (0..8).all(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 8.0;
            let q: V3 = std::array::from_fn(|j| p[j] + reach * (a.cos() * t1[j] + a.sin() * t2[j]));
            solid
                .closest(q)
                .is_some_and(|h| h.distance < off && members.contains(&h.face))
        })
    };
    let inner: Vec<(V3, usize)> = pool.iter().copied().filter(clear).collect();
    let pool = if inner.is_empty() { pool } else { inner };
    let mean: V3 =
        std::array::from_fn(|j| pool.iter().map(|p| p.0[j]).sum::<f64>() / pool.len() as f64);
    let dist = |a: V3, b: V3| crate::solid::norm(crate::solid::sub(a, b));
    let mut picked: Vec<(V3, usize)> = Vec::with_capacity(k);
    let score = |p: V3, picked: &[(V3, usize)]| match picked {
        [] => dist(p, mean),
        _ => picked
            .iter()
            .map(|q| dist(p, q.0))
            .fold(f64::INFINITY, f64::min),
    };
    while picked.len() < k.min(pool.len()) {
        let Some(next) = pool
            .iter()
            .copied()
            .max_by(|a, b| score(a.0, &picked).total_cmp(&score(b.0, &picked)))
        else {
            break;
        };
        picked.push(next);
    }
    picked
}

/// What a design on a mesh is asked.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshDesign {
    /// Where the candidate sites come from.
    pub layout: Layout,
    /// Seed of the site sampling.
    pub seed: u64,
    /// Task loads: 6 numbers each (force, then moment about the centre of mass).
    pub loads: Vec<Vec<f64>>,
    /// The clamp's force (default 1).
    pub clamp_force: Option<f64>,
    /// Most supports (default 2).
    pub supports: Option<usize>,
}

/// The report of a design on a mesh (the JSON of `fixel design MESH`).
#[derive(Serialize, Debug)]
pub struct MeshReport {
    /// The design, as `fixel design` reports it (its fields first).
    #[serde(flatten)]
    pub design: super::design::Report,
    /// The mesh.
    pub mesh: crate::sampling::report::MeshInfo,
    /// `"3-2-1"`, `"sampled"` or `"regions"`.
    pub layout: &'static str,
    /// The 3-2-1 datum faces (primary, secondary, tertiary).
    pub datums: Vec<Face>,
    /// The candidate sites the design chose from (the design's indices refer to them).
    pub candidates: Vec<CandidateIn>,
}

/// Designs a fixture on `solid`: sites by `ask.layout`, then Xiong's design
/// (torques about the centre of mass over the farthest vertex's distance).
/// `Err` says why no sites or no valid problem could be made.
pub fn design_on_mesh(solid: &Solid, file: &str, ask: &MeshDesign) -> Result<MeshReport, String> {
    let s = sites(solid, &ask.layout, ask.seed)?;
    let input = super::design::DesignIn {
        candidates: s.candidates.clone(),
        outer: None,
        stiffness: None,
        clamp_force: ask.clamp_force,
        loads: ask.loads.clone(),
        supports: ask.supports,
        torque_scale: Some(solid.radius),
        reference_point: Some(solid.com.to_vec()),
        description: None,
    };
    let mut design = super::design::analyse(&input, true).map_err(|e| e.to_string())?;
    if let (Layout::ThreeTwoOne, Some(why)) = (&ask.layout, design.reason.as_mut()) {
        why.push_str(": one frictionless clamp must push against all three datums at once, which takes a clamp face slanted to all of them (a chamfer, say); with only square faces (a plain box) no single clamp can close a 3-2-1 locating");
    }
    Ok(MeshReport {
        mesh: crate::sampling::report::MeshInfo::of(solid, file),
        layout: match ask.layout {
            Layout::ThreeTwoOne => "3-2-1",
            Layout::Sampled(_) => "sampled",
            Layout::Regions(_) => "regions",
        },
        datums: s.datums,
        candidates: s.candidates,
        design,
    })
}
