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
            "--threads",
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
