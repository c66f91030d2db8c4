//! [`Solid`]: a checked mesh with its mass properties (parry3d's, from the
//! divergence theorem) and the surface queries on parry3d's BVH.

use super::check::{Checked, Repairs, check, diagonal};
use super::read::read_mesh;
use super::{SolidError, Soup, Units, V3, cross, dot, norm, sub, unit};
use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::math::Vector;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::{CompositeShapeRef, TriMesh};
use std::path::Path;

/// A closed solid part on a triangle mesh.
pub struct Solid {
    mesh: TriMesh,
    /// Outward unit normal of each triangle (zero for zero-area ones).
    normals: Vec<V3>,
    /// Cumulative triangle areas, for sampling by area.
    cdf: Vec<f64>,
    /// What the check repaired.
    pub repairs: Repairs,
    /// The length unit of the coordinates.
    pub units: Units,
    /// Surface area.
    pub area: f64,
    /// Enclosed volume.
    pub volume: f64,
    /// Centre of mass (uniform density).
    pub com: V3,
    /// Inertia tensor about the centre of mass, per unit density.
    pub inertia: [[f64; 3]; 3],
    /// Bounding-box diagonal.
    pub diagonal: f64,
    /// Farthest vertex from the centre of mass: fixel's torque scale.
    pub radius: f64,
}

/// Where a query met the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The point on the surface.
    pub point: V3,
    /// The triangle's outward unit normal (zero for a zero-area triangle).
    pub normal: V3,
    /// The triangle.
    pub face: usize,
    /// Distance along the ray (rays) or from the query point (closest points).
    pub distance: f64,
}

impl Solid {
    /// Reads, checks and indexes a mesh file.
    pub fn load(path: &Path, units: Units) -> Result<Solid, SolidError> {
        let soup = read_mesh(path)?;
        Solid::new(soup, units).map_err(|e| match e {
            SolidError::NotSolid(m) => SolidError::NotSolid(format!("{}: {m}", path.display())),
            e => e,
        })
    }

    /// Checks and indexes a triangle soup.
    pub fn new(soup: Soup, units: Units) -> Result<Solid, SolidError> {
        let Checked { soup, repairs } = check(soup)?;
        let diagonal = diagonal(&soup);
        let mut normals = Vec::with_capacity(soup.triangles.len());
        let mut cdf = Vec::with_capacity(soup.triangles.len());
        let mut area = 0.0;
        let zero: std::collections::HashSet<usize> = super::check::zero_area(&soup).collect();
        for (i, t) in soup.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| soup.vertices[i as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let zero = zero.contains(&i);
            normals.push(if zero { [0.0; 3] } else { unit(n) });
            area += if zero { 0.0 } else { norm(n) / 2.0 };
            cdf.push(area);
        }
        let verts: Vec<Vector> = soup
            .vertices
            .iter()
            .map(|v| Vector::new(v[0], v[1], v[2]))
            .collect();
        let mp = MassProperties::from_trimesh(1.0, &verts, &soup.triangles);
        let volume = mp.mass();
        if !(volume > 1e-12 * diagonal.powi(3)) {
            return Err(SolidError::NotSolid(format!(
                "it encloses no volume ({volume:e}): a flat or inside-out surface"
            )));
        }
        let com = [mp.local_com.x, mp.local_com.y, mp.local_com.z];
        let m = mp.reconstruct_inertia_matrix();
        let inertia = [
            [m.x_axis.x, m.y_axis.x, m.z_axis.x],
            [m.x_axis.y, m.y_axis.y, m.z_axis.y],
            [m.x_axis.z, m.y_axis.z, m.z_axis.z],
        ];
        let radius = soup
            .vertices
            .iter()
            .map(|v| norm(sub(*v, com)))
            .fold(0.0, f64::max);
        let mesh = TriMesh::new(verts, soup.triangles)
            .map_err(|e| SolidError::NotSolid(format!("cannot index the mesh: {e}")))?;
        Ok(Solid {
            mesh,
            normals,
            cdf,
            repairs,
            units,
            area,
            volume,
            com,
            inertia,
            diagonal,
            radius,
        })
    }

    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.normals.len()
    }

    /// The vertices and triangles (after the check's repairs).
    pub fn mesh(&self) -> (impl Iterator<Item = V3> + '_, &[[u32; 3]]) {
        (
            self.mesh.vertices().iter().map(|v| [v.x, v.y, v.z]),
            self.mesh.indices(),
        )
    }

    /// The outward unit normal of triangle `face`.
    pub fn normal(&self, face: usize) -> V3 {
        self.normals.get(face).copied().unwrap_or([0.0; 3])
    }

    /// The point of the surface that three uniform numbers in [0, 1) pick,
    /// uniformly by area: the first picks the triangle, the others the
    /// point in it.
    pub fn sample(&self, u: [f64; 3]) -> Hit {
        let target = u[0] * self.area;
        let face = self
            .cdf
            .partition_point(|&c| c <= target)
            .min(self.normals.len() - 1);
        let tri = self.mesh.triangle(face as u32);
        let (mut s, mut t) = (u[1], u[2]);
        if s + t > 1.0 {
            (s, t) = (1.0 - s, 1.0 - t);
        }
        let p = tri.a + (tri.b - tri.a) * s + (tri.c - tri.a) * t;
        Hit {
            point: [p.x, p.y, p.z],
            normal: self.normal(face),
            face,
            distance: 0.0,
        }
    }

    /// The first triangle a ray from `origin` along the unit `dir` meets
    /// within `max` (either side of the triangle).
    pub fn ray(&self, origin: V3, dir: V3, max: f64) -> Option<Hit> {
        let ray = Ray::new(
            Vector::new(origin[0], origin[1], origin[2]),
            Vector::new(dir[0], dir[1], dir[2]),
        );
        let hit = self.mesh.cast_local_ray_and_get_normal(&ray, max, false)?;
        let face = hit.subshape as usize;
        let t = hit.time_of_impact;
        Some(Hit {
            point: std::array::from_fn(|k| origin[k] + t * dir[k]),
            normal: self.normal(face),
            face,
            distance: t,
        })
    }

    /// The surface point nearest `p`.
    pub fn closest(&self, p: V3) -> Option<Hit> {
        let (face, proj, _) = CompositeShapeRef(&self.mesh)
            .project_local_point_and_get_feature(Vector::new(p[0], p[1], p[2]), f64::MAX)?;
        let q = [proj.point.x, proj.point.y, proj.point.z];
        Some(Hit {
            point: q,
            normal: self.normal(face as usize),
            face: face as usize,
            distance: norm(sub(q, p)),
        })
    }

    /// The corners of triangle `face`.
    pub fn corners(&self, face: usize) -> [V3; 3] {
        let t = self.mesh.triangle(face as u32);
        [t.a, t.b, t.c].map(|p| [p.x, p.y, p.z])
    }

    /// The area of triangle `face` (0 for a zero-area one).
    pub fn face_area(&self, face: usize) -> f64 {
        let before = face.checked_sub(1).and_then(|i| self.cdf.get(i)).copied();
        self.cdf.get(face).copied().unwrap_or(0.0) - before.unwrap_or(0.0)
    }

    /// Whether a triangle can carry a contact: it has an area (a normal).
    pub fn has_normal(&self, face: usize) -> bool {
        dot(self.normal(face), self.normal(face)) > 0.5
    }
}
