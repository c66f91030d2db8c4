//! `fixel grasp` as a process: the bundled meshes, the JSON contract,
//! exit code 2 with the reason for bad meshes and options.

use std::process::Command;

fn fixel(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .unwrap()
}

#[test]
fn every_bundled_mesh_gives_ranked_grasps() {
    for (mesh, fingers) in [
        ("box.stl", "2"),
        ("cylinder.stl", "3"),
        ("sphere.obj", "4"),
        ("torus.stl", "2"),
    ] {
        let path = format!("examples/meshes/{mesh}");
        let out = fixel(&[
            "grasp",
            &path,
            "--fingers",
            fingers,
            "--samples",
            "20",
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{mesh}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(r["found"], 20, "{mesh}");
        let g = r["grasps"].as_array().unwrap();
        assert_eq!(g.len(), 20);
        assert_eq!(g[0]["rank"], 1);
        assert_eq!(
            g[0]["contacts"].as_array().unwrap().len(),
            fingers.parse::<usize>().unwrap()
        );
        assert!(g[0]["robustness"].as_f64().unwrap() >= g[19]["robustness"].as_f64().unwrap());
        assert_eq!(r["mesh"]["units"], "mm");
    }
}

#[test]
fn bad_meshes_and_options_exit_2_with_the_reason() {
    let dir = std::env::temp_dir().join(format!("fixel-grasp-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let open = dir.join("open.obj");
    std::fs::write(
        &open,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\n",
    )
    .unwrap();
    let open = open.to_str().unwrap().to_string();
    for (args, wanted) in [
        (vec!["grasp", open.as_str()], "not watertight: 3 edges"),
        (
            vec!["grasp", "examples/meshes/box.stl", "--units", "ft"],
            "--units",
        ),
        (
            vec!["grasp", "examples/meshes/box.stl", "--fingers", "5"],
            "fingers",
        ),
        (
            vec!["grasp", "examples/meshes/box.stl", "--mu", "0"],
            "friction coefficient",
        ),
        (
            vec!["grasp", "examples/meshes/box.stl", "--threads", "0"],
            "threads: must be",
        ),
        (vec!["grasp", "no/such.stl"], "cannot read"),
    ] {
        let out = fixel(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(wanted), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--svg` draws three views and the shown grasps; `--gltf` is a valid
/// binary glTF (read back by the gltf crate) holding the part in metres
/// and an octahedron per shown contact.
#[test]
fn pictures_and_gltf_are_written() {
    let dir = std::env::temp_dir().join(format!("fixel-grasp-pics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (svg, glb) = (dir.join("g.svg"), dir.join("g.glb"));
    let out = fixel(&[
        "grasp",
        "examples/meshes/box.stl",
        "--samples",
        "10",
        "--show",
        "2",
        "--quiet",
        "--svg",
        svg.to_str().unwrap(),
        "--gltf",
        glb.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    for view in ["top", "front", "side"] {
        assert!(text.contains(&format!(">{view} (")), "{view}");
    }
    assert_eq!(
        text.matches("<polygon").count(),
        2 * 3,
        "2 grasps in 3 views"
    );
    let g = gltf::Gltf::from_slice(&std::fs::read(&glb).unwrap()).unwrap();
    let mesh = g.meshes().next().unwrap();
    let prims: Vec<_> = mesh.primitives().collect();
    assert_eq!(prims.len(), 3, "part, contacts, lines");
    let counts: Vec<u64> = prims
        .iter()
        .map(|p| p.get(&gltf::Semantic::Positions).unwrap().count() as u64)
        .collect();
    assert_eq!(counts, vec![8, 2 * 2 * 6, 4]);
    // the box's 80 mm side is 0.08 m
    let b = prims[0].bounding_box();
    assert!((b.max[0] - b.min[0] - 0.08).abs() < 1e-6, "{:?}", b);
    assert_eq!(prims[2].mode(), gltf::mesh::Mode::Lines);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `fixel design MESH`: the 3-2-1 fixture of the chamfered box as JSON,
/// with its pictures; the plain box's refusal is a report, not an error.
#[test]
fn design_on_a_mesh_from_the_command_line() {
    let dir = std::env::temp_dir().join(format!("fixel-design-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (svg, glb) = (dir.join("d.svg"), dir.join("d.glb"));
    let out = fixel(&[
        "design",
        "examples/meshes/chamfered_box.stl",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
        "--gltf",
        glb.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["found"], true);
    assert_eq!(r["layout"], "3-2-1");
    assert_eq!(r["locators"].as_array().unwrap().len(), 6);
    assert_eq!(r["datums"].as_array().unwrap().len(), 3);
    assert!(std::fs::read_to_string(&svg).unwrap().contains(">side ("));
    assert!(gltf::Gltf::from_slice(&std::fs::read(&glb).unwrap()).is_ok());
    let out = fixel(&["design", "examples/meshes/box.stl", "--json"]);
    assert!(out.status.success());
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["found"], false);
    let out = fixel(&[
        "design",
        "examples/meshes/box.stl",
        "--sites",
        "sample",
        "--site-count",
        "65",
    ]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}
