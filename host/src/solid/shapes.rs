//! Meshes made by code, outward-oriented: a box, a cylinder, a UV sphere
//! and a torus, for the bundled examples, the closed-form tests and the
//! benchmarks; and the STL and OBJ writers for them.

use super::{Soup, V3};
use std::f64::consts::TAU;

/// A box of half extents `h`, centred on the origin (12 triangles).
pub fn cuboid(h: V3) -> Soup {
    let vertices = (0..8)
        .map(|i| std::array::from_fn(|k| if (i >> k) & 1 == 1 { h[k] } else { -h[k] }))
        .collect();
    // corners by bits (x, y, z); each face as two triangles, outward
    let quads = [
        [0, 2, 3, 1], // z−
        [4, 5, 7, 6], // z+
        [0, 1, 5, 4], // y−
        [2, 6, 7, 3], // y+
        [0, 4, 6, 2], // x−
        [1, 3, 7, 5], // x+
    ];
    let mut triangles = Vec::with_capacity(12);
    for q in quads {
        triangles.push([q[0], q[1], q[2]]);
        triangles.push([q[0], q[2], q[3]]);
    }
    Soup {
        vertices,
        triangles,
    }
}

/// A box of half extents `h` on the origin with its (+x, +y, +z) corner
/// cut by a chamfer `c` along each edge (a triangle face of normal
/// (1, 1, 1)/√3), 16 triangles.
pub fn chamfered_box(h: V3, c: f64) -> Soup {
    // corners 0..7 by bits (x, y, z) without corner 7, then the chamfer's
    // points on the edges from corner 7 along −x, −y and −z
    let mut vertices: Vec<V3> = (0..7)
        .map(|i| std::array::from_fn(|k| if (i >> k) & 1 == 1 { h[k] } else { -h[k] }))
        .collect();
    let (a, b, cc) = (7, 8, 9);
    vertices.push([h[0] - c, h[1], h[2]]);
    vertices.push([h[0], h[1] - c, h[2]]);
    vertices.push([h[0], h[1], h[2] - c]);
    let polygons: [&[u32]; 7] = [
        &[0, 2, 3, 1],
        &[0, 1, 5, 4],
        &[0, 4, 6, 2],
        &[4, 5, b, a, 6],
        &[2, 6, a, cc, 3],
        &[1, 3, cc, b, 5],
        &[a, b, cc],
    ];
    let mut triangles = Vec::new();
    for p in polygons {
        for k in 1..p.len() - 1 {
            triangles.push([p[0], p[k], p[k + 1]]);
        }
    }
    Soup {
        vertices,
        triangles,
    }
}

/// A cylinder about z of radius `r` and half height `h`, centred on the
/// origin, with `n` sides (the rim's vertices on the circle) and caps
/// fanned from their centres.
pub fn cylinder(r: f64, h: f64, n: u32) -> Soup {
    let mut vertices = vec![[0.0, 0.0, -h], [0.0, 0.0, h]];
    for i in 0..n {
        let a = TAU * f64::from(i) / f64::from(n);
        vertices.push([r * a.cos(), r * a.sin(), -h]);
        vertices.push([r * a.cos(), r * a.sin(), h]);
    }
    let lo = |i: u32| 2 + 2 * (i % n);
    let hi = |i: u32| 3 + 2 * (i % n);
    let mut triangles = Vec::with_capacity(4 * n as usize);
    for i in 0..n {
        triangles.push([0, lo(i + 1), lo(i)]);
        triangles.push([1, hi(i), hi(i + 1)]);
        triangles.push([lo(i), lo(i + 1), hi(i + 1)]);
        triangles.push([lo(i), hi(i + 1), hi(i)]);
    }
    Soup {
        vertices,
        triangles,
    }
}

/// A UV sphere of radius `r` on the origin: `rings` bands of latitude,
/// `segments` of longitude, poles on the z axis.
pub fn sphere(r: f64, rings: u32, segments: u32) -> Soup {
    let mut vertices = vec![[0.0, 0.0, r], [0.0, 0.0, -r]];
    for i in 1..rings {
        let th = std::f64::consts::PI * f64::from(i) / f64::from(rings);
        for j in 0..segments {
            let ph = TAU * f64::from(j) / f64::from(segments);
            vertices.push([
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r * th.cos(),
            ]);
        }
    }
    let at = |i: u32, j: u32| 2 + (i - 1) * segments + j % segments;
    let mut triangles = Vec::new();
    for j in 0..segments {
        triangles.push([0, at(1, j), at(1, j + 1)]);
        triangles.push([1, at(rings - 1, j + 1), at(rings - 1, j)]);
        for i in 1..rings - 1 {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    Soup {
        vertices,
        triangles,
    }
}

/// A torus about z: tube radius `r` around a circle of radius `big`,
/// `n` segments around z and `m` around the tube (2·n·m triangles).
pub fn torus(big: f64, r: f64, n: u32, m: u32) -> Soup {
    let mut vertices = Vec::with_capacity((n * m) as usize);
    for i in 0..n {
        let u = TAU * f64::from(i) / f64::from(n);
        for j in 0..m {
            let v = TAU * f64::from(j) / f64::from(m);
            let rho = big + r * v.cos();
            vertices.push([rho * u.cos(), rho * u.sin(), r * v.sin()]);
        }
    }
    let at = |i: u32, j: u32| (i % n) * m + j % m;
    let mut triangles = Vec::with_capacity(2 * (n * m) as usize);
    for i in 0..n {
        for j in 0..m {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    Soup {
        vertices,
        triangles,
    }
}

/// The mesh as a binary STL (vertices rounded to f32, as the format holds them).
pub fn to_stl(soup: &Soup) -> std::io::Result<Vec<u8>> {
    let tris = soup.triangles.iter().map(|t| {
        let [a, b, c] = t.map(|i| soup.vertices[i as usize]);
        let n = super::unit(super::cross(super::sub(b, a), super::sub(c, a)));
        let v = |p: V3| stl_io::Vertex::new(p.map(|x| x as f32));
        stl_io::Triangle {
            normal: stl_io::Normal::new(n.map(|x| x as f32)),
            vertices: [v(a), v(b), v(c)],
        }
    });
    let mut out = Vec::new();
    stl_io::write_stl(&mut out, tris)?;
    Ok(out)
}

/// The mesh as Wavefront OBJ text (`v` and `f` lines; shortest round-trip numbers).
pub fn to_obj(soup: &Soup) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    for v in &soup.vertices {
        let _ = writeln!(s, "v {} {} {}", v[0], v[1], v[2]);
    }
    for t in &soup.triangles {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}
