//! A triangle soup made a closed, consistently oriented solid, or refused
//! with what is wrong and where.
//!
//! Repairs that cannot change the part are made and stated: exact duplicate
//! vertices welded (STL repeats every vertex), collapsed and repeated
//! triangles dropped, triangles turned to agree with their neighbours,
//! everything turned when the volume comes out negative (normals inward).
//! Open edges, edges of more than two triangles and several shells are
//! refused: filling a hole or choosing a shell would be a guess.

use super::{SolidError, Soup, V3, cross, norm, sub};
use std::collections::HashMap;

/// What [`check`] changed (all zero and `false` for a clean mesh).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Repairs {
    /// Vertices merged into an identical one.
    pub welded_vertices: usize,
    /// Triangles dropped because two of their corners are the same vertex.
    pub collapsed_triangles: usize,
    /// Triangles dropped because another has the same three vertices.
    pub duplicate_triangles: usize,
    /// Triangles turned to agree with their neighbours' orientation.
    pub reoriented_triangles: usize,
    /// Every triangle turned: the mesh's normals pointed inward.
    pub inverted: bool,
    /// Triangles of (near) zero area: kept for the topology, never sampled.
    pub zero_area_triangles: usize,
}

/// A checked mesh: closed, manifold, one shell, normals outward.
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    /// The mesh after the repairs.
    pub soup: Soup,
    /// What was repaired.
    pub repairs: Repairs,
}

/// Checks and repairs `soup` (see the module doc).
pub fn check(soup: Soup) -> Result<Checked, SolidError> {
    finite(&soup)?;
    let mut repairs = Repairs::default();
    let mut soup = weld(soup, &mut repairs);
    drop_bad_triangles(&mut soup, &mut repairs);
    if soup.triangles.is_empty() {
        return Err(SolidError::NotSolid(
            "no triangle is left once collapsed ones are dropped".into(),
        ));
    }
    let edges = edge_faces(&soup)?;
    repairs.reoriented_triangles = orient(&mut soup, &edges)?;
    if signed_volume(&soup) < 0.0 {
        for t in &mut soup.triangles {
            t.swap(1, 2);
        }
        repairs.inverted = true;
    }
    repairs.zero_area_triangles = zero_area(&soup).count();
    Ok(Checked { soup, repairs })
}

fn finite(soup: &Soup) -> Result<(), SolidError> {
    match soup
        .vertices
        .iter()
        .position(|v| v.iter().any(|x| !x.is_finite()))
    {
        Some(i) => Err(SolidError::NotSolid(format!(
            "vertex {i} has a coordinate that is not a finite number: {:?}",
            soup.vertices[i]
        ))),
        None => Ok(()),
    }
}

fn weld(soup: Soup, repairs: &mut Repairs) -> Soup {
    let mut ids: HashMap<[u64; 3], u32> = HashMap::with_capacity(soup.vertices.len());
    let mut vertices = Vec::with_capacity(soup.vertices.len());
    // -0.0 and 0.0 are the same point
    let key = |v: &V3| v.map(|x| (x + 0.0).to_bits());
    let map: Vec<u32> = soup
        .vertices
        .iter()
        .map(|v| {
            *ids.entry(key(v)).or_insert_with(|| {
                vertices.push(*v);
                (vertices.len() - 1) as u32
            })
        })
        .collect();
    repairs.welded_vertices = soup.vertices.len() - vertices.len();
    let triangles = soup
        .triangles
        .iter()
        .map(|t| t.map(|i| map[i as usize]))
        .collect();
    Soup {
        vertices,
        triangles,
    }
}

fn drop_bad_triangles(soup: &mut Soup, repairs: &mut Repairs) {
    let mut seen = std::collections::HashSet::with_capacity(soup.triangles.len());
    soup.triangles.retain(|t| {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            repairs.collapsed_triangles += 1;
            return false;
        }
        let mut k = *t;
        k.sort_unstable();
        if !seen.insert(k) {
            repairs.duplicate_triangles += 1;
            return false;
        }
        true
    });
}

/// The two triangles of every edge (by sorted vertex pair); refuses open
/// and non-manifold edges, naming how many and one of them.
fn edge_faces(soup: &Soup) -> Result<HashMap<(u32, u32), [u32; 2]>, SolidError> {
    let mut edges: HashMap<(u32, u32), ([u32; 2], u8)> =
        HashMap::with_capacity(soup.triangles.len() * 3 / 2);
    let mut crowded = Vec::new();
    for (f, t) in soup.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let e = edges.entry((a.min(b), a.max(b))).or_insert(([0; 2], 0));
            match e.1 {
                0 | 1 => e.0[usize::from(e.1)] = f as u32,
                _ => crowded.push((a, b)),
            }
            e.1 = e.1.saturating_add(1);
        }
    }
    let at = |(a, b): (u32, u32)| {
        let p = |i: u32| soup.vertices[i as usize];
        format!("between {:?} and {:?}", p(a), p(b))
    };
    if let Some(&e) = crowded.first() {
        crowded.sort_unstable_by_key(|&(a, b)| (a.min(b), a.max(b)));
        crowded.dedup_by_key(|&mut (a, b)| (a.min(b), a.max(b)));
        return Err(SolidError::NotSolid(format!(
            "not manifold: {} edges are shared by more than two triangles, one {}",
            crowded.len(),
            at(e)
        )));
    }
    let mut open: Vec<(u32, u32)> = edges
        .iter()
        .filter(|(_, v)| v.1 == 1)
        .map(|(k, _)| *k)
        .collect();
    if !open.is_empty() {
        open.sort_unstable();
        return Err(SolidError::NotSolid(format!(
            "not watertight: {} edges belong to one triangle only (holes), one {}",
            open.len(),
            at(open[0])
        )));
    }
    Ok(edges.into_iter().map(|(k, v)| (k, v.0)).collect())
}

/// Turns triangles to agree with the first one, across shared edges (a
/// breadth-first walk); returns how many were turned. Refuses a mesh of
/// several shells and one that cannot be oriented.
fn orient(soup: &mut Soup, edges: &HashMap<(u32, u32), [u32; 2]>) -> Result<usize, SolidError> {
    let n = soup.triangles.len();
    let mut state = vec![0u8; n]; // 0 unseen, 1 kept, 2 turned
    let mut queue = std::collections::VecDeque::from([0usize]);
    state[0] = 1;
    let (mut turned, mut reached) = (0, 1);
    while let Some(f) = queue.pop_front() {
        let t = soup.triangles[f];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let pair = edges[&(a.min(b), a.max(b))];
            let g = if pair[0] as usize == f {
                pair[1]
            } else {
                pair[0]
            } as usize;
            // consistent neighbours run the shared edge the other way: b → a
            let agrees = runs(soup.triangles[g], b, a);
            match state[g] {
                0 => {
                    if !agrees {
                        soup.triangles[g].swap(1, 2);
                        turned += 1;
                        state[g] = 2;
                    } else {
                        state[g] = 1;
                    }
                    reached += 1;
                    queue.push_back(g);
                }
                _ if !agrees => {
                    return Err(SolidError::NotSolid(
                        "cannot be oriented: its triangles cannot all face one side (a self-intersecting or one-sided surface)".into(),
                    ));
                }
                _ => {}
            }
        }
    }
    if reached < n {
        return Err(SolidError::NotSolid(format!(
            "{} triangles are not connected to the first {reached}: the mesh has several shells (fixel grasps one solid; voids and assemblies are not supported)",
            n - reached
        )));
    }
    Ok(turned)
}

/// Whether triangle `t` runs the directed edge a → b.
fn runs(t: [u32; 3], a: u32, b: u32) -> bool {
    (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b)
}

/// The signed volume (positive for outward normals), by the divergence
/// theorem about the first vertex (as parry3d takes its mass properties
/// about the vertices' centre): about the origin, the terms of a part far
/// from it are large and cancel.
pub fn signed_volume(soup: &Soup) -> f64 {
    let o = soup.vertices.first().copied().unwrap_or([0.0; 3]);
    soup.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| sub(soup.vertices[i as usize], o));
            super::dot(a, cross(b, c)) / 6.0
        })
        .sum()
}

/// The triangles whose area is below 1e-12 of the squared bounding-box diagonal.
pub fn zero_area(soup: &Soup) -> impl Iterator<Item = usize> + '_ {
    let tiny = 1e-12 * diagonal(soup).powi(2);
    soup.triangles.iter().enumerate().filter_map(move |(i, t)| {
        let [a, b, c] = t.map(|i| soup.vertices[i as usize]);
        (norm(cross(sub(b, a), sub(c, a))) / 2.0 <= tiny).then_some(i)
    })
}

/// The length of the bounding box's diagonal.
pub fn diagonal(soup: &Soup) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in &soup.vertices {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    norm(sub(hi, lo))
}
