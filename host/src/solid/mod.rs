//! Solid parts as closed triangle meshes: read from STL or OBJ
//! ([`read`]), checked and repaired ([`check`]), then held as a [`Solid`]
//! with its mass properties and the surface queries the grasp samplers use
//! (area sampling, ray casts, closest points), on parry3d's BVH.
//!
//! Lengths stay in the file's units ([`Units`] only names them, for the
//! report and for defaults given in metres such as Dex-Net's 5 mm finger
//! radius), so a part drawn in inches gives the same grasps, in inches.

pub mod check;
pub mod read;
pub mod shapes;
mod surface;

pub use check::{Checked, Repairs};
pub use surface::{Hit, Solid};

/// A point or vector in 3-D.
pub type V3 = [f64; 3];

/// A triangle soup as read: vertices and triangles of vertex indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Soup {
    /// Vertex positions.
    pub vertices: Vec<V3>,
    /// Triangles: three indices into `vertices` each.
    pub triangles: Vec<[u32; 3]>,
}

/// The length unit of a mesh file (files carry none: the user states it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Millimetres (most CAD exports).
    #[default]
    Mm,
    /// Centimetres.
    Cm,
    /// Metres (Dex-Net's and most robotics meshes).
    M,
    /// Inches.
    In,
}

impl Units {
    /// Parses `mm`, `cm`, `m` or `in`.
    pub fn parse(s: &str) -> Option<Units> {
        match s {
            "mm" => Some(Units::Mm),
            "cm" => Some(Units::Cm),
            "m" => Some(Units::M),
            "in" => Some(Units::In),
            _ => None,
        }
    }
    /// One unit in metres.
    pub fn metres(self) -> f64 {
        match self {
            Units::Mm => 1e-3,
            Units::Cm => 1e-2,
            Units::M => 1.0,
            Units::In => 0.0254,
        }
    }
    /// The unit's symbol.
    pub fn name(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::Cm => "cm",
            Units::M => "m",
            Units::In => "in",
        }
    }
}

/// Why a mesh cannot be used as a solid part.
#[derive(Debug, Clone, PartialEq)]
pub enum SolidError {
    /// The file cannot be read or parsed: the file and the reader's message.
    Read(String),
    /// The mesh is too large for the stated limit: what it holds and the limit.
    TooLarge(String),
    /// The mesh is not a closed, oriented solid: what is wrong and where.
    NotSolid(String),
}

impl std::fmt::Display for SolidError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolidError::Read(m) | SolidError::TooLarge(m) | SolidError::NotSolid(m) => {
                f.write_str(m)
            }
        }
    }
}

impl std::error::Error for SolidError {}

/// a − b.
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a + b.
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// a·s.
pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// a · b.
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// |a|.
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// `a` scaled to unit length (zero stays zero).
pub fn unit(a: V3) -> V3 {
    let n = norm(a);
    if n > 0.0 { scale(a, 1.0 / n) } else { a }
}
