//! `fixel closure` input handling. `--batch`: one result per line in input order, whatever the
//! thread count; the same report as for a single file; bad lines reported per
//! line with the field and the line number; blank lines and CRLF endings.

use std::path::PathBuf;
use std::process::{Command, Output};

fn fixel(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(args)
        .output()
        .expect("fixel runs")
}

fn temp(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("fixel-batch-{}-{name}", std::process::id()));
    std::fs::write(&p, text).expect("write");
    p
}

const GOOD: [&str; 4] = [
    r#"{"wrenches":[[1,0,0],[0,1,0],[0,0,1],[-1,-1,-1]]}"#,
    r#"{"contacts": [{"p": [0.5, 0, 0], "n": [-1, 0, 0]}, {"p": [-0.5, 0, 0], "n": [1, 0, 0]}], "model": {"coulomb": {"mu": 0.5, "edges": 8}}}"#,
    r#"{"wrenches":[[1,0],[0,1],[-1,-1]]}"#,
    r#"{"contacts":[{"p":[1,0],"n":[-1,0]}],"description":"free text, as in the other inputs"}"#,
];

#[test]
fn batch_lines_match_single_files_in_order_for_any_thread_count() {
    // Many lines, so that several threads really share them.
    let mut lines = Vec::new();
    for k in 0..1500 {
        lines.push(GOOD[k % GOOD.len()]);
    }
    let text = lines.join("\n") + "\n";
    let batch = temp("good.jsonl", &text);
    let b = batch.to_str().unwrap();
    let one = fixel(&["closure", "--batch", b, "--json", "--threads", "1"]);
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    for t in ["2", "3"] {
        let many = fixel(&["closure", "--batch", b, "--json", "--threads", t]);
        assert!(many.status.success());
        assert_eq!(one.stdout, many.stdout, "--threads {t}");
    }
    let out = String::from_utf8(one.stdout).unwrap();
    let rows: Vec<&str> = out.lines().collect();
    assert_eq!(rows.len(), lines.len());
    for (k, g) in GOOD.iter().enumerate() {
        let f = temp(&format!("g{k}.json"), g);
        let single = fixel(&["closure", f.to_str().unwrap(), "--json"]);
        assert!(single.status.success());
        assert_eq!(
            String::from_utf8(single.stdout).unwrap().trim_end(),
            rows[k],
            "grasp {k}"
        );
        let _ = std::fs::remove_file(f);
    }
    let first: serde_json::Value = serde_json::from_str(rows[0]).unwrap();
    assert_eq!(first["closure"], "form");
    let second: serde_json::Value = serde_json::from_str(rows[1]).unwrap();
    assert_eq!(second["closure"], "relative");
    let _ = std::fs::remove_file(batch);
}

#[test]
fn input_of_several_blocks_keeps_order_line_numbers_and_errors() {
    // Many times the 256 KiB block the workers take (host/src/cmd/closure/
    // batch.rs BLOCK_BYTES), so lines straddle block ends and the workers
    // finish blocks out of order. Bad lines sit in the first block, near the
    // end and on the very last line (no trailing newline); every 1000th
    // line is longer than a block (a padded description), so that a block
    // must grow to hold it and block ends fall anywhere.
    let long = format!(
        r#"{{"wrenches":[[1,0],[0,1],[-1,-1]],"description":"{}"}}"#,
        "x".repeat(300_000)
    );
    let cheap = [GOOD[0], GOOD[2], GOOD[3]];
    let mut lines: Vec<String> = Vec::new();
    let mut bad = Vec::new();
    for k in 0..60_000usize {
        let l = match k {
            7 | 59_998 => {
                bad.push(k + 1);
                "not json".to_string()
            }
            _ if k % 1000 == 500 => long.clone(),
            _ => cheap[k % cheap.len()].to_string(),
        };
        lines.push(l);
    }
    bad.push(60_001);
    lines.push(r#"{"wrenches":[[1,0],[0,1]],"wrenchs":[]}"#.to_string());
    let text = lines.join("\n");
    assert!(text.len() > 8 << 20, "{} bytes", text.len());
    let batch = temp("blocks.jsonl", &text);
    let b = batch.to_str().unwrap();
    let one = fixel(&["closure", "--batch", b, "--json", "--threads", "1"]);
    assert_eq!(one.status.code(), Some(2));
    let out = String::from_utf8(one.stdout.clone()).unwrap();
    let rows: Vec<&str> = out.lines().collect();
    assert_eq!(rows.len(), lines.len());
    for (k, row) in rows.iter().enumerate() {
        let v: serde_json::Value = serde_json::from_str(row).unwrap();
        if bad.contains(&(k + 1)) {
            assert_eq!(v["line"], k + 1, "{row}");
        } else {
            assert!(v.get("error").is_none(), "line {}: {row}", k + 1);
        }
    }
    // Each distinct grasp gives the same row wherever it sits.
    assert_eq!(rows[0], rows[3]);
    assert_eq!(rows[1], rows[59_998 - 3]);
    assert_eq!(rows[499], rows[502]);
    let stderr = String::from_utf8(one.stderr.clone()).unwrap();
    assert!(stderr.contains("3 line(s)"), "{stderr}");
    for t in ["2", "3"] {
        let many = fixel(&["closure", "--batch", b, "--json", "--threads", t]);
        assert_eq!(many.status.code(), Some(2));
        assert!(
            one.stdout == many.stdout,
            "--threads {t} changed the output"
        );
        assert_eq!(one.stderr, many.stderr, "--threads {t}");
    }
    // The same from stdin (`--batch -`), which is read the same way; the
    // error messages name `-` for the file.
    let from_file = String::from_utf8(one.stdout.clone()).unwrap();
    let expected = from_file.replace(&format!("{b}:"), "-:");
    assert_ne!(expected, from_file);
    for t in ["1", "2"] {
        let piped = Command::new(env!("CARGO_BIN_EXE_fixel"))
            .args(["closure", "--batch", "-", "--json", "--threads", t])
            .stdin(std::fs::File::open(&batch).expect("open"))
            .output()
            .expect("fixel runs");
        assert_eq!(piped.status.code(), Some(2));
        assert!(expected.as_bytes() == piped.stdout, "stdin, --threads {t}");
        let stderr = String::from_utf8(piped.stderr).unwrap();
        assert!(stderr.contains("3 line(s) of -"), "{stderr}");
    }
    // An output that closes early ends the run with an internal error
    // (exit code 1) naming the output, for every thread count: no hang,
    // no silent success.
    for t in ["1", "2"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_fixel"))
            .args(["closure", "--batch", b, "--json", "--threads", t])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("fixel runs");
        drop(child.stdout.take());
        let o = child.wait_with_output().expect("fixel ends");
        assert_eq!(o.status.code(), Some(1), "--threads {t}");
        let stderr = String::from_utf8(o.stderr).unwrap();
        assert!(stderr.contains("cannot write the output"), "{stderr}");
    }
    let _ = std::fs::remove_file(batch);
}

#[test]
fn bad_lines_are_reported_per_line_and_the_rest_analysed() {
    let text = format!(
        "{}\r\n\n   \n{}\n{}\n{}\nnot json\n{}\n{}",
        GOOD[0],
        r#"{"contacts":[{"p":[0,0],"n":[1,0,0]}]}"#,
        r#"{"contacts":[{"p":[1,0],"n":[-2,0]}]}"#,
        r#"{"wrenches":[[1,0],[0,1]],"contacts":[{"p":[1,0],"n":[-1,0]}]}"#,
        GOOD[2],
        r#"{"wrenches":[[1,0],[0,1],[-1,-1]],"wrenchs":[[1,0]]}"#
    );
    let batch = temp("bad.jsonl", &text);
    let b = batch.to_str().unwrap();
    let o = fixel(&["closure", "--batch", b, "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let out = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 7);
    assert_eq!(rows[0]["closure"], "form");
    assert_eq!(rows[5]["closure"], "form");
    let err = |k: usize, line: u64, needle: &str| {
        assert_eq!(rows[k]["line"], line, "{:?}", rows[k]);
        let msg = rows[k]["error"].as_str().unwrap();
        assert!(
            msg.contains(needle) && msg.contains(&format!(":{line}:")),
            "{msg}"
        );
    };
    err(1, 4, "field `contacts[0].n`: has 3 numbers, expected 2");
    err(2, 5, "field `contacts[0].n`: not a unit vector (length 2)");
    err(3, 6, "give either `contacts` or `wrenches`, not both");
    err(4, 7, "expected");
    // A misspelt key is an error, not silently ignored.
    err(6, 9, "field `wrenchs`: unknown field");
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert!(
        stderr.contains("bad.jsonl:4: field `contacts[0].n`"),
        "{stderr}"
    );
    assert!(stderr.contains("5 line(s)"), "{stderr}");
    // --normalize accepts the long normal.
    let o = fixel(&["closure", "--batch", b, "--json", "--normalize"]);
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(!out.lines().nth(2).unwrap().contains("error"));
    let _ = std::fs::remove_file(batch);
}

#[test]
fn only_needs_json_and_leaves_other_fields_null() {
    let batch = temp("only.jsonl", &(GOOD[0].to_string() + "\n"));
    let b = batch.to_str().unwrap();
    let o = fixel(&["closure", "--batch", b, "--only", "closure"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--only without --json must be refused"
    );
    let o = fixel(&["closure", "--batch", b, "--json", "--only", "epsilon"]);
    assert!(o.status.success());
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(r["closure"].is_null() && r["sigma_min"].is_null());
    assert!(r["epsilon"].as_f64().unwrap() > 0.0);
    let o = fixel(&[
        "closure",
        "--batch",
        b,
        "--json",
        "--only",
        "epsilon",
        "--no-epsilon",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_file(batch);
}

#[test]
fn a_misspelt_key_in_a_grasp_file_is_an_error_naming_it() {
    let json = temp(
        "typo.json",
        r#"{"wrenches":[[1,0],[-1,0]],"torque_scal":2}"#,
    );
    let toml = temp(
        "typo.toml",
        "wrenches = [[1, 0], [-1, 0]]\nmodle = \"frictionless\"\n",
    );
    for (p, key) in [(&json, "torque_scal"), (&toml, "modle")] {
        let o = fixel(&["closure", p.to_str().unwrap(), "--json"]);
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8(o.stderr).unwrap();
        assert!(
            err.contains(&format!("field `{key}`: unknown field")),
            "{err}"
        );
        assert!(err.contains(p.to_str().unwrap()), "{err}");
    }
    // `description` is the free-text key.
    let ok = temp(
        "desc.json",
        r#"{"wrenches":[[1,0],[-1,0]],"description":"a pinch"}"#,
    );
    assert!(fixel(&["closure", ok.to_str().unwrap()]).status.success());
    for p in [json, toml, ok] {
        let _ = std::fs::remove_file(p);
    }
}

/// A run of more than 16 MiB without a newline (not a JSON-lines file) is
/// refused with exit 2 and the line it starts on, instead of being read
/// into memory whole (issue 15.7); the lines before it are still answered.
#[test]
fn a_line_longer_than_the_bound_is_refused_by_number() {
    let mut text = format!("{}\n", GOOD[0]);
    text.push_str(&" ".repeat((1 << 24) + 10));
    let batch = temp("long.jsonl", &text);
    let o = fixel(&["closure", "--batch", batch.to_str().unwrap(), "--json"]);
    let _ = std::fs::remove_file(&batch);
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert!(
        stderr.contains("long.jsonl:2: a line longer than 16 MiB"),
        "{stderr}"
    );
    let out = String::from_utf8(o.stdout).unwrap();
    assert_eq!(out.lines().count(), 1, "{out}");
    assert!(out.contains("\"form\""), "{out}");
}
