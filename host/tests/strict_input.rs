//! Strict input (issue 15.8) through the command line: trailing garbage after
//! a JSON document is an error in every subcommand, and every input file is
//! read once, so a pipe works where a file does.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn fixel() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fixel"))
}

fn example(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(rel)
}

/// Each subcommand with a bundled JSON input and the options that keep it quick.
const CASES: &[(&str, &str, &[&str])] = &[
    ("closure", "grasps/xiong_planar_p1_p4.json", &[]),
    ("elastic", "elastic/planar4.json", &[]),
    ("design", "design/box.json", &[]),
    ("regions", "parts/ellipse.json", &[]),
    ("vgrip", "parts/vgrip_two_holes.json", &[]),
    (
        "deform",
        "parts/foam_block.json",
        &["--pair", "2,5,12,5", "--size", "1", "--no-refine"],
    ),
    ("unilateral", "parts/sheet_small_bracket.json", &["--quiet"]),
];

#[test]
fn trailing_garbage_after_the_document_is_an_error() {
    let dir = std::env::temp_dir().join(format!("fixel-strict-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (cmd, file, opts) in CASES {
        let text = std::fs::read_to_string(example(file)).unwrap();
        for tail in ["}", "{}", "[1]", "x"] {
            let bad = dir.join(format!("{cmd}.json"));
            std::fs::write(&bad, format!("{text}\n{tail}\n")).unwrap();
            let out = fixel()
                .arg(cmd)
                .arg(&bad)
                .args(*opts)
                .arg("--json")
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{cmd} + {tail:?}: {err}");
            assert!(
                err.contains("after the JSON document") && err.contains(&*bad.to_string_lossy()),
                "{cmd} + {tail:?}: {err}"
            );
        }
        // white space after the document is fine
        let ok = dir.join(format!("{cmd}-ok.json"));
        std::fs::write(&ok, format!("{text}\n \t\n")).unwrap();
        let out = fixel()
            .arg(cmd)
            .arg(&ok)
            .args(*opts)
            .arg("--json")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn inputs_are_read_once_so_a_pipe_works() {
    for (cmd, file, opts) in CASES {
        let text = std::fs::read(example(file)).unwrap();
        let mut child = fixel()
            .arg(cmd)
            .arg("/dev/stdin")
            .args(*opts)
            .arg("--json")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        child.stdin.take().unwrap().write_all(&text).unwrap();
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{cmd} from a pipe: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let from_file = fixel()
            .arg(cmd)
            .arg(example(file))
            .args(*opts)
            .arg("--json")
            .output()
            .unwrap();
        assert!(from_file.status.success(), "{cmd}");
        let (a, b) = (timeless(&out.stdout), timeless(&from_file.stdout));
        assert_eq!(a, b, "{cmd}: the pipe and the file give different reports");
    }
}

/// The JSON report without the fields that hold wall or CPU times.
fn timeless(out: &[u8]) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| {
                    !(k.contains("time") || k.contains("second") || k.contains("secs"))
                });
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v: serde_json::Value = serde_json::from_slice(out).unwrap();
    strip(&mut v);
    v
}

/// A jaw point off the boundary, or a negative size, is an error naming the
/// option, not snapped or clamped silently.
#[test]
fn bad_deform_options_name_the_option() {
    let foam = example("parts/foam_block.json");
    for (opts, name) in [
        (&["--pair", "2,5.3,12,5"][..], "--pair"),
        (&["--pair", "2,5,12,5", "--size", "-1"][..], "--size"),
        (&["--pair", "2,5,12,5", "--pad", "-0.5"][..], "--pad"),
        (
            &["--pair", "2,5,12,5", "--strain-radius", "-1"][..],
            "--strain-radius",
        ),
        (
            &["--pair", "2,5,12,5", "--max-memory", "-1"][..],
            "--max-memory",
        ),
        // a model over the memory limit is refused with its size
        (
            &["--pair", "2,5,12,5", "--max-memory", "0.001"][..],
            "needs about",
        ),
    ] {
        let out = fixel()
            .arg("deform")
            .arg(&foam)
            .args(opts)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{opts:?}: {err}");
        assert!(err.contains(name), "{opts:?}: {err}");
    }
}

/// `--threads` is bounded (it was accepted up to 2^64).
#[test]
fn threads_are_bounded() {
    let g = example("grasps/xiong_planar_p1_p4.json");
    for t in ["0", "257", "18446744073709551615"] {
        let out = fixel()
            .args(["closure", "--batch"])
            .arg(&g)
            .args(["--threads", t])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--threads {t}: {err}");
        assert!(err.contains("--threads"), "{err}");
    }
}

/// A modulus or thickness whose stiffness would overflow (E = 1e308 made
/// the Cholesky factorization fail: exit 1, "internal error") is bad input
/// naming the field, exit 2; 1e100 and 1e-100 still solve, with the
/// stiffness scaling as E (issue 15.8).
#[test]
fn extreme_moduli_are_bad_input_naming_the_field() {
    let dir = std::env::temp_dir().join(format!("fixel-moduli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let part = |e: &str, t: &str| {
        let p = dir.join(format!("e{e}-t{t}.json"));
        std::fs::write(
            &p,
            format!(
                r#"{{"outer": [[0,0],[10,0],[10,5],[0,5]], "mesh": {{"size": 1}},
                   "material": {{"youngs_modulus": {e}, "poisson_ratio": 0.3, "thickness": {t},
                                 "elastic_limit_strain": 0.01}}}}"#
            ),
        )
        .unwrap();
        p
    };
    let run = |p: &Path| {
        fixel()
            .args([
                "deform",
                p.to_str().unwrap(),
                "--pair",
                "0,2.5,10,2.5",
                "--no-refine",
                "--json",
            ])
            .output()
            .unwrap()
    };
    for (e, t, field) in [
        ("1e308", "1", "youngs_modulus"),
        ("1", "1e200", "thickness"),
    ] {
        let o = run(&part(e, t));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "E {e} t {t}: {err}");
        assert!(err.contains(&format!("field `material.{field}`")), "{err}");
    }
    let k = |e: &str| {
        let o = run(&part(e, "1"));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["stiffness"].as_f64().unwrap()
    };
    let (k1, hi, lo) = (k("1"), k("1e100"), k("1e-100"));
    assert!((hi / k1 / 1e100 - 1.0).abs() < 1e-12, "{hi} vs {k1}");
    assert!((lo / k1 / 1e-100 - 1.0).abs() < 1e-12, "{lo} vs {k1}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `fixel demo` with a scenario the planner would refuse says why, exit 2;
/// it used to start the planner and report "internal error: the planner
/// exited before it was ready", exit 1 (issue 15.8).
#[test]
fn demo_with_a_bad_scenario_is_bad_input() {
    let p = std::env::temp_dir().join(format!("fixel-demo-bad-{}.json", std::process::id()));
    std::fs::write(&p, r#"{"name": "no part"}"#).unwrap();
    let o = fixel()
        .args(["demo", "--scenario", p.to_str().unwrap()])
        .output()
        .unwrap();
    std::fs::remove_file(&p).unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no `part` or `parts` field"), "{err}");
    assert!(!err.contains("internal error"), "{err}");
}

/// A controller that never finishes is stopped at the demo's deadline
/// (twice the run plus 10 s) with an error, instead of hanging the demo
/// forever (issue 15.9).
#[cfg(unix)]
#[test]
fn demo_stops_a_hung_controller() {
    use std::os::unix::fs::PermissionsExt;
    let fw = std::env::temp_dir().join(format!("fixel-hung-fw-{}.sh", std::process::id()));
    std::fs::write(&fw, "#!/bin/sh\nexec sleep 600\n").unwrap();
    std::fs::set_permissions(&fw, std::fs::Permissions::from_mode(0o755)).unwrap();
    let t0 = std::time::Instant::now();
    let o = fixel()
        .args([
            "demo",
            "--run-ms",
            "100",
            "--firmware",
            fw.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let secs = t0.elapsed().as_secs_f64();
    std::fs::remove_file(&fw).unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the controller did not finish in 10 s"),
        "{err}"
    );
    assert!(secs < 60.0, "{secs} s");
}

/// What the bad-input corpus (tests/bad_input_corpus.rs) found, one case
/// each: every one used to panic, abort, hang or exit 1 (issue 15.10).
#[test]
fn what_the_corpus_found_is_bad_input() {
    let dir = std::env::temp_dir().join(format!("fixel-found-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let elastic = std::fs::read_to_string(example("elastic/cylinder_auto.json")).unwrap();
    let mut cases: Vec<(Vec<String>, &str)> = vec![];
    for (field, value, names) in [
        ("stiffness", "1e308", "stiffness[0]"),
        ("limit", "1e308", "field `limit`"),
        ("limit", "5e-324", "field `limit`"),
    ] {
        let mut v: serde_json::Value = serde_json::from_str(&elastic).unwrap();
        v[field] = serde_json::from_str(value).unwrap();
        let f = dir.join(format!("{field}-{value}.json"));
        std::fs::write(&f, v.to_string()).unwrap();
        cases.push((vec!["elastic".into(), f.display().to_string()], names));
    }
    let foam = example("parts/foam_block.json").display().to_string();
    let deform = |extra: &[&str]| {
        let mut a: Vec<String> = [
            "deform",
            &foam,
            "--pair",
            "2,5,12,5",
            "--size",
            "1",
            "--no-refine",
        ]
        .map(String::from)
        .to_vec();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    // --converge 12 needs 4^11 times this mesh's bytes: refused up front
    cases.push((deform(&["--converge", "12"]), "--converge 12"));
    cases.push((deform(&["--converge", "13"]), "--converge"));
    cases.push((deform(&["--curve", "18446744073709551615"]), "--curve"));
    cases.push((deform(&["--samples", "18446744073709551615"]), "--samples"));
    cases.push((
        deform(&["--svg", "/nonexistent-dir/a.svg"]),
        "--svg /nonexistent-dir/a.svg",
    ));
    cases.push((deform(&["--vtu", "/"]), "--vtu /"));
    let ellipse = example("parts/ellipse.json").display().to_string();
    cases.push((
        ["regions", &ellipse, "--edges", "nan,0,1,1"]
            .map(String::from)
            .to_vec(),
        "--edges",
    ));
    let hexagon = example("parts/hexagon.json").display().to_string();
    cases.push((
        ["regions", &hexagon, "--start", "0.1,0.2"]
            .map(String::from)
            .to_vec(),
        "--start",
    ));
    for (args, names) in &cases {
        let t = std::time::Instant::now();
        let o = fixel().args(args).arg("--json").output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(names), "{args:?}: {err}");
        assert!(t.elapsed().as_secs_f64() < 10.0, "{args:?}");
    }
    // a strain radius of 1e-320 is element strain, not an overflow
    let o = fixel()
        .args(deform(&["--strain-radius", "1e-320", "--json"]))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}
