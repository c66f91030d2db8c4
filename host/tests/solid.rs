//! Solid parts on meshes: the bundled meshes are what the shape code makes,
//! readers agree, the checks refuse what is not a solid and state repairs,
//! and mass properties match closed forms.

use fixel_host::solid::shapes::{chamfered_box, cuboid, cylinder, sphere, to_obj, to_stl, torus};
use fixel_host::solid::{Solid, SolidError, Soup, Units};
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/meshes")
}

/// The bundled meshes and the code that makes them.
fn bundled() -> Vec<(&'static str, Soup)> {
    vec![
        ("box.stl", cuboid([40.0, 25.0, 15.0])),
        ("chamfered_box.stl", chamfered_box([40.0, 25.0, 15.0], 12.0)),
        ("cylinder.stl", cylinder(20.0, 30.0, 64)),
        ("sphere.obj", sphere(25.0, 24, 48)),
        ("torus.stl", torus(40.0, 12.0, 64, 32)),
    ]
}

fn bytes(name: &str, soup: &Soup) -> Vec<u8> {
    if name.ends_with(".obj") {
        to_obj(soup).into_bytes()
    } else {
        to_stl(soup).unwrap()
    }
}

/// `FIXEL_UPDATE_MESHES=1` writes them; otherwise they must be current.
#[test]
fn bundled_meshes_are_what_the_code_makes() {
    for (name, soup) in bundled() {
        let path = examples().join(name);
        let want = bytes(name, &soup);
        if std::env::var_os("FIXEL_UPDATE_MESHES").is_some() {
            std::fs::write(&path, &want).unwrap();
        }
        let got = std::fs::read(&path).unwrap_or_default();
        assert!(
            got == want,
            "{name} is stale: FIXEL_UPDATE_MESHES=1 cargo test --test solid"
        );
    }
}

fn load(soup: Soup) -> Result<Solid, SolidError> {
    Solid::new(soup, Units::Mm)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Volume, centre of mass and inertia of a box against m(b² + c²)/12, moved
/// and turned: the centre moves with it, the inertia turns with it.
#[test]
fn box_mass_properties_match_closed_forms_and_move_with_it() {
    let (a, b, c) = (80.0, 50.0, 30.0);
    let s = load(cuboid([a / 2.0, b / 2.0, c / 2.0])).unwrap();
    let m = a * b * c;
    assert!(close(s.volume, m, 1e-12));
    assert!(close(s.area, 2.0 * (a * b + a * c + b * c), 1e-12));
    let want = [
        m * (b * b + c * c) / 12.0,
        m * (a * a + c * c) / 12.0,
        m * (a * a + b * b) / 12.0,
    ];
    for (k, w) in want.iter().enumerate() {
        assert!(close(s.inertia[k][k], *w, 1e-9), "{:?}", s.inertia);
        assert!(s.com[k].abs() < 1e-9);
    }
    assert!(close(s.radius, (a * a + b * b + c * c).sqrt() / 2.0, 1e-12));
    // turned by 90° about z (x → y) and moved
    let mut soup = cuboid([a / 2.0, b / 2.0, c / 2.0]);
    let shift = [1000.0, -250.0, 3.5];
    for v in &mut soup.vertices {
        *v = [-v[1] + shift[0], v[0] + shift[1], v[2] + shift[2]];
    }
    let t = load(soup).unwrap();
    assert!(close(t.volume, m, 1e-9));
    for (c, x) in t.com.iter().zip(shift) {
        assert!(close(*c, x, 1e-9), "{:?}", t.com);
    }
    assert!(close(t.inertia[0][0], want[1], 1e-6));
    assert!(close(t.inertia[1][1], want[0], 1e-6));
}

/// A 64-sided prism: volume n/2 r² sin(2π/n) × height.
#[test]
fn cylinder_volume_matches_the_prism() {
    let s = load(cylinder(20.0, 30.0, 64)).unwrap();
    let n = 64.0;
    let want = n / 2.0 * 400.0 * (std::f64::consts::TAU / n).sin() * 60.0;
    assert!(close(s.volume, want, 1e-12), "{} vs {want}", s.volume);
}

/// The same box read as binary STL, ASCII STL and OBJ is the same solid.
#[test]
fn stl_binary_ascii_and_obj_agree() {
    let dir = std::env::temp_dir().join(format!("fixel-solid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let soup = cuboid([40.0, 25.0, 15.0]);
    let bin = dir.join("b.stl");
    std::fs::write(&bin, to_stl(&soup).unwrap()).unwrap();
    let obj = dir.join("b.obj");
    std::fs::write(&obj, to_obj(&soup)).unwrap();
    let mut ascii = String::from("solid box\n");
    for t in &soup.triangles {
        ascii += "facet normal 0 0 0\nouter loop\n";
        for &i in t {
            let v = soup.vertices[i as usize];
            ascii += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        ascii += "endloop\nendfacet\n";
    }
    ascii += "endsolid box\n";
    let asc = dir.join("a.STL");
    std::fs::write(&asc, ascii).unwrap();
    let all: Vec<Solid> = [&bin, &asc, &obj]
        .iter()
        .map(|p| Solid::load(p, Units::Mm).unwrap())
        .collect();
    for s in &all {
        assert_eq!(s.triangles(), 12);
        assert_eq!(s.volume, all[0].volume);
        assert_eq!(s.com, all[0].com);
        assert_eq!(s.repairs.reoriented_triangles, 0);
    }
    // STL repeats vertices: they are welded (36 corners into 8)
    let raw = fixel_host::solid::read::read_mesh(&bin).unwrap();
    assert_eq!(raw.vertices.len(), 8, "stl_io indexes vertices already");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn not_solid(soup: Soup, wanted: &str) {
    match load(soup) {
        Err(SolidError::NotSolid(m)) => assert!(m.contains(wanted), "{m}"),
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("accepted a mesh that is not a solid ({wanted})"),
    }
}

/// Holes, crowded edges, two shells, bad numbers and flat meshes are
/// refused with what is wrong; repairs are stated.
#[test]
fn checks_refuse_what_is_not_a_solid_and_state_repairs() {
    let mut open = cuboid([1.0, 2.0, 3.0]);
    open.triangles.pop();
    not_solid(open, "not watertight: 3 edges");

    let mut crowded = cuboid([1.0, 2.0, 3.0]);
    crowded.vertices.push([5.0, 5.0, 5.0]);
    let t = crowded.triangles[0];
    crowded.triangles.push([t[0], t[1], 8]);
    not_solid(crowded, "not manifold");

    let mut two = cuboid([1.0, 1.0, 1.0]);
    let far = cuboid([1.0, 1.0, 1.0]);
    let base = two.vertices.len() as u32;
    two.vertices
        .extend(far.vertices.iter().map(|v| [v[0] + 10.0, v[1], v[2]]));
    two.triangles
        .extend(far.triangles.iter().map(|t| t.map(|i| i + base)));
    not_solid(two, "several shells");

    let mut nan = cuboid([1.0, 1.0, 1.0]);
    nan.vertices[3][1] = f64::NAN;
    not_solid(nan, "vertex 3");

    let flat = Soup {
        vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        triangles: vec![[0, 1, 2], [0, 2, 1]],
    };
    assert!(load(flat).is_err());

    // one triangle turned, a duplicate and a collapsed one: repaired
    let mut messy = cuboid([1.0, 2.0, 3.0]);
    messy.triangles[5].swap(0, 1);
    messy.triangles.push(messy.triangles[7]);
    messy.triangles.push([0, 0, 1]);
    let s = load(messy).unwrap();
    assert_eq!(s.repairs.reoriented_triangles, 1);
    assert_eq!(s.repairs.duplicate_triangles, 1);
    assert_eq!(s.repairs.collapsed_triangles, 1);
    assert!(close(s.volume, 48.0, 1e-12));

    // inside out: turned, same volume
    let mut inverted = cuboid([1.0, 2.0, 3.0]);
    for t in &mut inverted.triangles {
        t.swap(1, 2);
    }
    let s = load(inverted).unwrap();
    assert!(s.repairs.inverted);
    assert!(close(s.volume, 48.0, 1e-12));
    let (verts, tris) = s.mesh();
    let verts: Vec<[f64; 3]> = verts.collect();
    for (f, t) in tris.iter().enumerate() {
        let c: f64 = (0..3)
            .map(|k| s.normal(f)[k] * t.iter().map(|&i| verts[i as usize][k]).sum::<f64>())
            .sum();
        assert!(c > 0.0, "triangle {f} faces inward");
    }
}

/// A binary STL whose header states more triangles than the limit is
/// refused before it is read (a sparse file of that size).
#[test]
fn oversized_mesh_refused_before_reading() {
    use std::io::Write;
    let path = std::env::temp_dir().join(format!("fixel-huge-{}.stl", std::process::id()));
    let n: u32 = 20_000_000;
    let mut f = std::fs::File::create(&path).unwrap();
    let mut head = vec![0u8; 80];
    head.extend_from_slice(&n.to_le_bytes());
    f.write_all(&head).unwrap();
    f.set_len(84 + 50 * u64::from(n)).unwrap();
    drop(f);
    let t0 = std::time::Instant::now();
    let e = Solid::load(&path, Units::Mm).err().unwrap();
    let _ = std::fs::remove_file(&path);
    assert!(matches!(e, SolidError::TooLarge(_)), "{e}");
    assert!(e.to_string().contains("20000000 triangles"), "{e}");
    assert!(t0.elapsed().as_secs() < 5, "it read the file");
}

#[test]
fn unknown_format_and_empty_files_are_refused() {
    let dir = std::env::temp_dir();
    let p = dir.join(format!("fixel-x-{}.ply", std::process::id()));
    std::fs::write(&p, "ply\n").unwrap();
    let e = Solid::load(&p, Units::Mm).err().unwrap().to_string();
    assert!(e.contains(".stl or .obj"), "{e}");
    let q = dir.join(format!("fixel-x-{}.obj", std::process::id()));
    std::fs::write(&q, "# nothing\n").unwrap();
    let e = Solid::load(&q, Units::Mm).err().unwrap().to_string();
    assert!(e.contains("no triangles"), "{e}");
    let _ = (std::fs::remove_file(&p), std::fs::remove_file(&q));
}

/// A small part 3e9 from the origin, turned, keeps its orientation and its
/// mass properties.
#[test]
fn a_part_far_from_the_origin_is_oriented_right() {
    for inverted in [false, true] {
        let mut far = cuboid([0.5, 0.25, 0.125]);
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        for v in &mut far.vertices {
            *v = [
                c * v[0] - s * v[1] + 1.234567e9,
                s * v[0] + c * v[1] - 3e9,
                v[2] + 2e9,
            ];
        }
        if inverted {
            for t in &mut far.triangles {
                t.swap(1, 2);
            }
        }
        let s = load(far).unwrap();
        assert_eq!(s.repairs.inverted, inverted);
        assert!(close(s.volume, 0.125, 1e-4), "{}", s.volume);
        assert!((s.com[0] - 1.234567e9).abs() < 1e-4 && (s.com[1] + 3e9).abs() < 1e-4);
    }
}
