//! A binary glTF (`.glb`) of a solid and its grasps, for any 3-D viewer:
//! the part in grey, each contact a small red octahedron, each grasp's
//! contacts joined by lines (joined [`Marks`] only). Coordinates are in metres, as glTF requires;
//! normals are left to the viewer (flat shading, by the glTF spec).

use super::views::Marks;
use crate::solid::{Solid, V3};
use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;
use std::borrow::Cow;

/// Why a glTF could not be written.
#[derive(Debug)]
pub struct GltfError(pub String);

impl std::fmt::Display for GltfError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for GltfError {}

/// Geometry of one primitive, appended to the one buffer.
struct Part {
    positions: Vec<[f32; 3]>,
    indices: Vec<u32>,
    mode: json::mesh::Mode,
    colour: [f32; 4],
}

/// The `.glb` bytes of `solid` and the `marks` (lines only for joined ones).
pub fn glb(solid: &Solid, marks: &[Marks]) -> Result<Vec<u8>, GltfError> {
    let m = solid.units.metres();
    let to_m = |p: V3| p.map(|x| (x * m) as f32);
    let (verts, tris) = solid.mesh();
    let part = Part {
        positions: verts.map(to_m).collect(),
        indices: tris.iter().flatten().copied().collect(),
        mode: json::mesh::Mode::Triangles,
        colour: [0.7, 0.72, 0.75, 1.0],
    };
    let size = 0.015 * solid.diagonal;
    let mut dots = Part {
        positions: vec![],
        indices: vec![],
        mode: json::mesh::Mode::Triangles,
        colour: [0.85, 0.1, 0.05, 1.0],
    };
    let mut lines = Part {
        positions: vec![],
        indices: vec![],
        mode: json::mesh::Mode::Lines,
        colour: [0.1, 0.3, 0.9, 1.0],
    };
    for m in marks {
        let contacts = &m.contacts;
        for (p, _) in contacts {
            octahedron(&mut dots, *p, size, &to_m);
        }
        if !m.joined {
            continue;
        }
        let base = lines.positions.len() as u32;
        lines
            .positions
            .extend(contacts.iter().map(|(p, _)| to_m(*p)));
        let n = contacts.len() as u32;
        for i in 0..n {
            if n == 2 && i == 1 {
                break;
            }
            lines.indices.extend([base + i, base + (i + 1) % n]);
        }
    }
    let parts: Vec<Part> = [part, dots, lines]
        .into_iter()
        .filter(|p| !p.indices.is_empty())
        .collect();
    write(&parts)
}

fn octahedron(out: &mut Part, c: V3, s: f64, to_m: &impl Fn(V3) -> [f32; 3]) {
    let base = out.positions.len() as u32;
    for k in 0..6 {
        let mut p = c;
        p[k / 2] += if k % 2 == 0 { s } else { -s };
        out.positions.push(to_m(p));
    }
    // corners: +x 0, −x 1, +y 2, −y 3, +z 4, −z 5; outward faces
    for [a, b, z] in [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ] {
        out.indices.extend([base + a, base + b, base + z]);
    }
}

fn write(parts: &[Part]) -> Result<Vec<u8>, GltfError> {
    let mut root = json::Root::default();
    let mut bin: Vec<u8> = Vec::new();
    let mut primitives = Vec::new();
    for p in parts {
        let (lo, hi) = bounds(&p.positions);
        let pos_at = bin.len();
        bin.extend(p.positions.iter().flatten().flat_map(|x| x.to_le_bytes()));
        let idx_at = bin.len();
        bin.extend(p.indices.iter().flat_map(|x| x.to_le_bytes()));
        let buffer = json::Index::new(0);
        let view = |root: &mut json::Root, at: usize, len: usize, target| {
            root.push(json::buffer::View {
                buffer,
                byte_length: USize64::from(len),
                byte_offset: Some(USize64::from(at)),
                byte_stride: None,
                extensions: None,
                extras: Default::default(),

                target: Some(Valid(target)),
            })
        };
        let pv = view(
            &mut root,
            pos_at,
            idx_at - pos_at,
            json::buffer::Target::ArrayBuffer,
        );
        let iv = view(
            &mut root,
            idx_at,
            bin.len() - idx_at,
            json::buffer::Target::ElementArrayBuffer,
        );
        let accessor =
            |root: &mut json::Root, v, count: usize, ty, ct, mm: Option<([f32; 3], [f32; 3])>| {
                root.push(json::Accessor {
                    buffer_view: Some(v),
                    byte_offset: None,
                    count: USize64::from(count),
                    component_type: Valid(json::accessor::GenericComponentType(ct)),
                    extensions: None,
                    extras: Default::default(),
                    type_: Valid(ty),
                    min: mm.map(|m| json::Value::from(m.0.to_vec())),
                    max: mm.map(|m| json::Value::from(m.1.to_vec())),

                    normalized: false,
                    sparse: None,
                })
            };
        use json::accessor::{ComponentType as C, Type as T};
        let pa = accessor(
            &mut root,
            pv,
            p.positions.len(),
            T::Vec3,
            C::F32,
            Some((lo, hi)),
        );
        let ia = accessor(&mut root, iv, p.indices.len(), T::Scalar, C::U32, None);
        let material = root.push(json::Material {
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(p.colour),
                metallic_factor: json::material::StrengthFactor(0.0),
                ..Default::default()
            },
            double_sided: true,
            ..Default::default()
        });
        primitives.push(json::mesh::Primitive {
            attributes: [(Valid(json::mesh::Semantic::Positions), pa)]
                .into_iter()
                .collect(),
            extensions: None,
            extras: Default::default(),
            indices: Some(ia),
            material: Some(material),
            mode: Valid(p.mode),
            targets: None,
        });
    }
    let len = bin.len();
    root.push(json::Buffer {
        byte_length: USize64::from(len),
        extensions: None,
        extras: Default::default(),
        uri: None,
    });
    let mesh = root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        primitives,
        weights: None,
    });
    let node = root.push(json::Node {
        mesh: Some(mesh),
        ..Default::default()
    });
    root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        nodes: vec![node],
    });
    root.scene = Some(json::Index::new(0));
    let text =
        json::serialize::to_string(&root).map_err(|e| GltfError(format!("glTF JSON: {e}")))?;
    let pad = |n: usize| (n + 3) & !3;
    let length = 12 + 8 + pad(text.len()) + 8 + pad(len);
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: u32::try_from(length)
                .map_err(|_| GltfError(format!("{length} bytes: over glTF's 4 GiB")))?,
        },
        json: Cow::Owned(text.into_bytes()),
        bin: Some(Cow::Owned(bin)),
    };
    glb.to_vec()
        .map_err(|e| GltfError(format!("glTF binary: {e}")))
}

fn bounds(ps: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in ps {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}
