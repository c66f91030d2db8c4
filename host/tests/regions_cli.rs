//! The `fixel regions` command line: JSON fields of CLI.md, SVG output, and
//! the error conventions (exit code 2 naming the file and field).

use std::path::PathBuf;
use std::process::Command;

fn fixel() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fixel"))
}

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/parts")
        .join(name)
}

fn run_json(args: &[&str]) -> serde_json::Value {
    let out = fixel().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn ellipse_json_has_the_contract_fields() {
    let dir = std::env::temp_dir().join(format!("fixel-regions-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("part.svg");
    let hk = dir.join("hk.svg");
    let part = example("ellipse.json");
    let v = run_json(&[
        "regions",
        part.to_str().unwrap(),
        "--start",
        "0.8,2.3",
        "--half-width",
        "0.2",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
        "--hk-svg",
        hk.to_str().unwrap(),
    ]);
    let a = v["antipodal"].as_array().unwrap();
    assert_eq!(a.len(), 4);
    assert_eq!(v["fc_cells"].as_array().unwrap().len(), 8);
    for key in ["h", "k", "i", "j"] {
        assert!(v["start"][key].is_f64());
        let r = v["regions"][key].as_array().unwrap();
        assert_eq!(r.len(), 2);
        assert!(v["arc_lengths"][key].as_f64().unwrap() > 0.0);
    }
    assert!((v["start"]["h"].as_f64().unwrap() - 0.8).abs() < 1e-12);
    assert!((v["regions"]["h"][0].as_f64().unwrap() - 0.6).abs() < 1e-12);
    assert!(v["limits"]["lower"].is_f64() && v["limits"]["upper"].is_f64());
    assert!(!v["critical"].as_array().unwrap().is_empty());
    assert_eq!(v["certified"], serde_json::Value::Bool(true));
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.contains("polyline") && s.trim_end().ends_with("</svg>"));
    let s = std::fs::read_to_string(&hk).unwrap();
    assert!(s.starts_with("<svg") && s.matches("<rect").count() > 8);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn maximize_is_certified_and_not_smaller() {
    let part = example("ellipse.json");
    let p = part.to_str().unwrap();
    let fixed = run_json(&["regions", p, "--start", "0.8,2.3", "--json"]);
    let max = run_json(&["regions", p, "--start", "0.8,2.3", "--maximize", "--json"]);
    assert_eq!(max["certified"], serde_json::Value::Bool(true));
    assert_eq!(max["method"], "maximize");
    for key in ["h", "k", "i", "j"] {
        let (a, b) = (&max["regions"][key], &fixed["regions"][key]);
        assert!(a[0].as_f64().unwrap() <= b[0].as_f64().unwrap() + 1e-12);
        assert!(a[1].as_f64().unwrap() >= b[1].as_f64().unwrap() - 1e-12);
    }
}

#[test]
fn other_parts_run() {
    for (name, extra) in [
        ("fourier12.json", vec!["--maximize"]),
        ("trefoil.json", vec![]),
        ("superellipse.toml", vec![]),
        ("spline.json", vec![]),
        ("hexagon.json", vec![]),
    ] {
        let part = example(name);
        let mut args = vec!["regions", part.to_str().unwrap(), "--json"];
        args.extend(extra);
        let v = run_json(&args);
        assert!(v["regions"]["h"].is_array(), "{name}: {v}");
        if name == "hexagon.json" {
            assert_eq!(v["kind"], "polygon");
            assert_eq!(v["certified"], serde_json::Value::Bool(true));
        }
    }
    // The human report.
    let out = fixel()
        .args(["regions", example("ellipse.json").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("antipodal points") && s.contains("certified"));
}

#[test]
fn bad_input_exits_2_naming_file_and_field() {
    let dir = std::env::temp_dir().join(format!("fixel-regions-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.json");
    std::fs::write(&f, r#"{"curve": {"ellipse": {"a": "one", "b": 0.6}}}"#).unwrap();
    let out = fixel()
        .args(["regions", f.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("bad.json") && e.contains("curve.ellipse.a"),
        "{e}"
    );
    assert!(out.stdout.is_empty());
    std::fs::write(&f, r#"{"curve": {"ellipse": {"a": 0.0, "b": 0.6}}}"#).unwrap();
    let out = fixel()
        .args(["regions", f.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("ellipse.a"));
    // A circle has no FC cell.
    std::fs::write(&f, r#"{"curve": {"ellipse": {"a": 1.0, "b": 1.0}}}"#).unwrap();
    let out = fixel()
        .args(["regions", f.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // A start outside every FC cell.
    let part = example("ellipse.json");
    let out = fixel()
        .args(["regions", part.to_str().unwrap(), "--start", "0.3,0.5"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = fixel()
        .args(["regions", part.to_str().unwrap(), "--start", "x"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // A negative half-width reaches the check (not clap's "unexpected argument").
    let out = fixel()
        .args(["regions", part.to_str().unwrap(), "--half-width", "-1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("--half-width: must be > 0, got -1"), "{e}");
    // The hk-space of a polygon: refused, naming the file.
    let hex = example("hexagon.json");
    let out = fixel()
        .args([
            "regions",
            hex.to_str().unwrap(),
            "--hk-svg",
            dir.join("hk.svg").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("hexagon.json") && e.contains("--hk-svg"), "{e}");
    // A self-intersecting outline (a bow tie) and a hole outside the part:
    // polygon parts get the same checks as every other polygon input.
    for (text, needle) in [
        (
            r#"{"outer": [[0, 0], [2, 2], [2, 0], [0, 2]]}"#,
            "field `outer`: boundary is self-intersecting",
        ),
        (
            r#"{"outer": [[0, 0], [2, 0], [2, 2], [0, 2]], "holes": [[[3, 3], [4, 3], [4, 4]]]}"#,
            "field `holes[0][0]`: hole vertex lies outside the part",
        ),
    ] {
        std::fs::write(&f, text).unwrap();
        let out = fixel()
            .args(["regions", f.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains("bad.json") && e.contains(needle), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A spline through points drawn as a figure eight crosses itself: not a
/// part's boundary, so bad input naming the field and where it crosses
/// (issue 15.8; it used to pass and get regions). Fourier curves are
/// checked the same way (one 4096-point sampling of every curve).
#[test]
fn a_self_intersecting_curve_is_refused() {
    let dir = std::env::temp_dir().join(format!("fixel-regions-eight-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, curve) in [
        (
            "spline",
            r#"{"spline": {"points": [[0,0],[3,3],[3,0],[0,1]]}}"#,
        ),
        // x = cos u, y = sin 2u + 0.3 sin u: a figure eight with unequal lobes
        (
            "fourier",
            r#"{"fourier": {"x0": 0, "y0": 0, "x_cos": [1], "x_sin": [], "y_cos": [], "y_sin": [0.3, 1]}}"#,
        ),
    ] {
        let f = dir.join(format!("{name}.json"));
        std::fs::write(&f, format!(r#"{{"curve": {curve}}}"#)).unwrap();
        let out = fixel().arg("regions").arg(&f).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(&format!("field `curve.{name}`")) && err.contains("crosses itself"),
            "{err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
