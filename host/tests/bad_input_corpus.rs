//! The bad-input corpus of issue 15.10, generated here rather than checked
//! in: every subcommand against malformed syntax, wrong types, extreme and
//! non-finite numbers, degenerate and huge geometry, and bad options.
//!
//! Each case runs the real `fixel` binary under a 4 GiB address-space limit
//! and a 60 s deadline. It must exit 0 (the input was valid after all) or 2
//! with a message on stderr that names the file or the option; never a
//! panic, an abort, a signal or exit 1 (an internal error). Cases whose
//! input is certainly bad (broken syntax, a number where a string or a
//! table is, non-finite numbers, unparsable option values) must exit 2.
//!
//! The corpus is seeded, so every run tries the same cases. For a bigger
//! one: `FIXEL_CORPUS_SEED=7 FIXEL_CORPUS_MUTATIONS=400 cargo test -p
//! fixel-host --test bad_input_corpus -- --nocapture`.

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand::seq::IndexedRandom;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

/// The bounds every case must stay inside (the "done when").
const MEMORY_LIMIT: u64 = 4 << 30;
const DEADLINE: Duration = Duration::from_secs(60);

/// A subcommand's valid input and the options that keep its run short.
struct Base {
    cmd: &'static str,
    file: &'static str,
    opts: &'static [&'static str],
}

const BASES: &[Base] = &[
    Base {
        cmd: "closure",
        file: "grasps/xiong_planar_p1_p4.json",
        opts: &[],
    },
    Base {
        cmd: "closure",
        file: "grasps/sphere_tetrahedron.json",
        opts: &[],
    },
    Base {
        cmd: "closure",
        file: "grasps/pinch_soft_finger.toml",
        opts: &[],
    },
    Base {
        cmd: "closure",
        file: "grasps/square_four_planar.toml",
        opts: &[],
    },
    Base {
        cmd: "elastic",
        file: "elastic/planar4.json",
        opts: &[],
    },
    Base {
        cmd: "elastic",
        file: "elastic/cylinder_auto.json",
        opts: &[],
    },
    Base {
        cmd: "design",
        file: "design/box.json",
        opts: &[],
    },
    Base {
        cmd: "design",
        file: "design/box3d.json",
        opts: &[],
    },
    Base {
        cmd: "regions",
        file: "parts/ellipse.json",
        opts: &["--budget", "2000"],
    },
    Base {
        cmd: "regions",
        file: "parts/superellipse.toml",
        opts: &["--budget", "2000"],
    },
    Base {
        cmd: "regions",
        file: "parts/spline.json",
        opts: &["--budget", "2000"],
    },
    Base {
        cmd: "regions",
        file: "parts/hexagon.json",
        opts: &["--budget", "2000"],
    },
    Base {
        cmd: "vgrip",
        file: "parts/vgrip_two_holes.json",
        opts: &[],
    },
    Base {
        cmd: "vgrip",
        file: "parts/vgrip_star.toml",
        opts: &[],
    },
    Base {
        cmd: "deform",
        file: "parts/foam_block.json",
        opts: &["--pair", "2,5,12,5", "--size", "1", "--no-refine"],
    },
    Base {
        cmd: "deform",
        file: "parts/c_shape.json",
        opts: &["--size", "1", "--no-refine"],
    },
    Base {
        cmd: "unilateral",
        file: "parts/sheet_small_bracket.json",
        opts: &["--quiet"],
    },
];

/// Options and values that must be refused (exit 2, naming the option),
/// per subcommand, run on the subcommand's first base.
const NUMBERS_BAD: &[&str] = &["nan", "inf", "-inf", "1e309", "abc", "", "1..2", "0x10"];
const NUMBERS_ODD: &[&str] = &["-1", "0", "-0", "1e-320", "1e300", "18446744073709551616"];
const COUNTS_BAD: &[&str] = &["-1", "1.5", "abc", "", "1e3", "18446744073709551616"];
const COUNTS_ODD: &[&str] = &["0", "1", "18446744073709551615"];
const LISTS_BAD: &[&str] = &[
    "nan,0,1,1",
    "1,,2,3",
    ",,,",
    "a,b,c,d",
    "inf,1,2,3",
    "1;2;3;4",
];
const LISTS_ODD: &[&str] = &[
    "1,2,3",
    "1,2,3,4,5",
    "1e308,0,-1e308,0",
    "0,0,0,0",
    "-5,-5,-5,-5",
];

/// The options of each subcommand: (name, kind) with kind one of
/// "number", "count", "list" or "path" (an output file).
const OPTIONS: &[(&str, &[(&str, &str)])] = &[
    (
        "closure",
        &[
            ("--epsilon-budget", "count"),
            ("--threads", "count"),
            ("--only", "word"),
        ],
    ),
    ("elastic", &[("--svg", "path")]),
    ("design", &[("--svg", "path")]),
    (
        "regions",
        &[
            ("--start", "list"),
            ("--half-width", "number"),
            ("--budget", "count"),
            ("--edges", "list"),
            ("--svg", "path"),
            ("--hk-svg", "path"),
        ],
    ),
    (
        "vgrip",
        &[
            ("--jaw-radius", "number"),
            ("--method", "word"),
            ("--svg", "path"),
            ("--svg-grips", "count"),
            ("--layer", "word"),
        ],
    ),
    (
        "deform",
        &[
            ("--pair", "list"),
            ("--at", "list"),
            ("--curve", "count"),
            ("--pad", "number"),
            ("--strain-radius", "number"),
            ("--graph", "word"),
            ("--max-memory", "number"),
            ("--size", "number"),
            ("--samples", "count"),
            ("--max-exact", "count"),
            ("--converge", "count"),
            ("--svg", "path"),
            ("--plot", "path"),
            ("--vtu", "path"),
        ],
    ),
    (
        "unilateral",
        &[
            ("--max-supports", "count"),
            ("--branching", "count"),
            ("--max-nodes", "count"),
            ("--max-memory", "number"),
            ("--svg", "path"),
        ],
    ),
];

/// One run of the binary.
struct Case {
    label: String,
    cmd: &'static str,
    /// The input: a file written into the case directory, or a path.
    input: Input,
    /// Other files the input refers to.
    extra: Vec<(String, Vec<u8>)>,
    args: Vec<String>,
    /// The input is certainly bad: exit 0 is a failure.
    must_fail: bool,
}

enum Input {
    /// The file's extension and bytes (written as `input.EXT`).
    File(String, Vec<u8>),
    /// A path as given; `--batch` passes the case's `batch.jsonl`.
    Path(String),
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn is_toml(file: &str) -> bool {
    file.ends_with(".toml")
}

fn parse_base(file: &str) -> Value {
    let text = std::fs::read_to_string(examples().join(file)).unwrap();
    if is_toml(file) {
        toml::from_str(&text).unwrap()
    } else {
        serde_json::from_str(&text).unwrap()
    }
}

/// A placeholder a mutation writes as a string and [`render`] replaces by
/// raw text, so that numbers JSON cannot hold (1e400, NaN) can be written.
const RAW: &str = "@@raw:";

fn raw(text: &str) -> Value {
    Value::String(format!("{RAW}{text}"))
}

/// The document as text in the base's format, with raw placeholders
/// replaced; `None` where the format cannot hold the value (null in TOML).
fn render(v: &Value, toml_format: bool) -> Option<String> {
    let text = if toml_format {
        toml::to_string(v).ok()?
    } else {
        serde_json::to_string_pretty(v).ok()?
    };
    let mut out = String::with_capacity(text.len());
    let mut rest = text.as_str();
    let open = format!("\"{RAW}");
    while let Some(i) = rest.find(open.as_str()) {
        out.push_str(&rest[..i]);
        let after = &rest[i + open.len()..];
        let end = after.find('"')?;
        out.push_str(&after[..end]);
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Some(out)
}

/// Every path into the document (object keys and array indices), with
/// long arrays represented by their first, second and last element.
fn paths(v: &Value, here: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    out.push(here.clone());
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                here.push(Seg::Key(k.clone()));
                paths(c, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            let mut idx: Vec<usize> = (0..a.len().min(2)).collect();
            if a.len() > 2 {
                idx.push(a.len() - 1);
            }
            for i in idx {
                here.push(Seg::Index(i));
                paths(&a[i], here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Index(usize),
}

fn at<'a>(v: &'a mut Value, path: &[Seg]) -> &'a mut Value {
    path.iter().fold(v, |v, s| match s {
        Seg::Key(k) => &mut v[k.as_str()],
        Seg::Index(i) => &mut v[*i],
    })
}

fn path_label(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => s.push_str(&format!(".{k}")),
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    if s.is_empty() {
        s.push('.');
    }
    s
}

/// One mutation of the node at a path: its label, the new document (or
/// `None` where it does not apply) and whether the result is certainly bad.
type Mutation = (&'static str, fn(&Value, &mut Value, bool) -> Option<bool>);

/// The mutations: each edits the node in place, given its original, and
/// says whether the document is now certainly bad; `None` = not applicable.
const MUTATIONS: &[Mutation] = &[
    ("null", |_, n, _| {
        *n = Value::Null;
        Some(false)
    }),
    ("string", |o, n, _| {
        *n = Value::String("x".into());
        Some(o.is_number() || o.is_array())
    }),
    ("bool", |o, n, _| {
        *n = Value::Bool(true);
        Some(o.is_number() || o.is_array() || o.is_object())
    }),
    ("table", |o, n, _| {
        *n = Value::Object(Default::default());
        Some(o.is_number() || o.is_array())
    }),
    ("empty array", |_, n, _| {
        *n = Value::Array(vec![]);
        Some(false)
    }),
    ("zero", |o, n, _| {
        number(o, n, Value::from(0)).then_some(false)
    }),
    ("minus one", |o, n, _| {
        number(o, n, Value::from(-1)).then_some(false)
    }),
    ("huge", |o, n, _| {
        number(o, n, Value::from(1e308)).then_some(false)
    }),
    ("minus huge", |o, n, _| {
        number(o, n, Value::from(-1e308)).then_some(false)
    }),
    ("subnormal", |o, n, _| {
        number(o, n, Value::from(5e-324)).then_some(false)
    }),
    ("tiny", |o, n, _| {
        number(o, n, Value::from(1e-300)).then_some(false)
    }),
    ("big integer", |o, n, _| {
        number(o, n, Value::from(u64::MAX)).then_some(false)
    }),
    ("fraction", |o, n, _| {
        number(o, n, Value::from(0.5)).then_some(false)
    }),
    ("far", |o, n, _| {
        number(o, n, Value::from(o.as_f64().unwrap_or(0.0) + 1e7)).then_some(false)
    }),
    ("overflowing literal", |o, n, _| {
        number(o, n, raw("1e400")).then_some(true)
    }),
    ("nan", |o, n, t| {
        number(o, n, raw(if t { "nan" } else { "NaN" })).then_some(true)
    }),
    ("infinity", |o, n, t| {
        number(o, n, raw(if t { "inf" } else { "Infinity" })).then_some(true)
    }),
    ("minus infinity", |o, n, t| {
        number(o, n, raw(if t { "-inf" } else { "-Infinity" })).then_some(true)
    }),
    ("drop last", |o, n, _| {
        let a = o.as_array().filter(|a| !a.is_empty())?;
        *n = Value::Array(a[..a.len() - 1].to_vec());
        Some(false)
    }),
    ("repeat last", |o, n, _| {
        let a = o.as_array().filter(|a| !a.is_empty())?;
        let mut a = a.clone();
        a.push(a[a.len() - 1].clone());
        *n = Value::Array(a);
        Some(false)
    }),
    ("many", |o, n, _| {
        // 50,000 copies of the array's elements, cycled: a big input
        let a = o.as_array().filter(|a| !a.is_empty())?;
        *n = Value::Array(a.iter().cycle().take(50_000).cloned().collect());
        Some(false)
    }),
    ("unknown key", |o, n, _| {
        let mut m = o.as_object()?.clone();
        m.insert("zz_not_a_field".into(), Value::from(1));
        *n = Value::Object(m);
        Some(false)
    }),
    ("nested deep", |o, n, _| {
        // 200 levels of arrays (an ignored key may hold them)
        let mut v = o.clone();
        for _ in 0..200 {
            v = Value::Array(vec![v]);
        }
        *n = v;
        Some(false)
    }),
];

/// Replace a number node (only) with `with`.
fn number(orig: &Value, node: &mut Value, with: Value) -> bool {
    if orig.is_number() {
        *node = with;
        true
    } else {
        false
    }
}

/// Removing each object key is a mutation of its own.
fn removals(doc: &Value, path: &[Seg]) -> Option<Value> {
    let (last, parent) = path.split_last()?;
    let Seg::Key(k) = last else { return None };
    let mut d = doc.clone();
    at(&mut d, parent).as_object_mut()?.remove(k);
    Some(d)
}

/// Syntax damage to a base file's text.
fn syntax_cases(base: &Base, text: &str, out: &mut Vec<Case>) {
    let ext = if is_toml(base.file) { "toml" } else { "json" };
    let trimmed = text.trim_end();
    let json = ext == "json";
    let mut push = |label: &str, bytes: Vec<u8>, must_fail: bool| {
        out.push(Case {
            label: format!("{} {}: {label}", base.cmd, base.file),
            cmd: base.cmd,
            input: Input::File(ext.into(), bytes),
            extra: vec![],
            args: base.opts.iter().map(|s| s.to_string()).collect(),
            must_fail,
        });
    };
    push("empty file", vec![], true);
    push("only white space", b" \n\t\n".to_vec(), true);
    for cut in [trimmed.len() / 3, trimmed.len() / 2, trimmed.len() - 1] {
        let cut = (0..=cut)
            .rev()
            .find(|&i| trimmed.is_char_boundary(i))
            .unwrap_or(0);
        // A cut TOML file can still be a valid document (cut at a line end).
        push(
            &format!("cut at byte {cut}"),
            trimmed.as_bytes()[..cut].to_vec(),
            json,
        );
    }
    push(
        "invalid UTF-8",
        [b"\xff\xfe".as_slice(), text.as_bytes()].concat(),
        true,
    );
    push("NUL byte", [text.as_bytes(), b"\0"].concat(), true);
    push(
        "byte order mark",
        [b"\xef\xbb\xbf".as_slice(), text.as_bytes()].concat(),
        false,
    );
    push(
        "binary noise",
        (0..4096u32)
            .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
            .collect(),
        true,
    );
    let deep = if json {
        "[".repeat(100_000)
    } else {
        format!("a = {}", "[".repeat(100_000))
    };
    push("100,000 open brackets", deep.into_bytes(), true);
    let tables = if json {
        "{\"a\":".repeat(50_000)
    } else {
        "a = {b = ".repeat(50_000)
    };
    push("50,000 open tables", tables.into_bytes(), true);
    if json {
        for top in ["[]", "1", "\"part\"", "null", "true", "{}"] {
            push(&format!("top level {top}"), top.as_bytes().to_vec(), true);
        }
        push(
            "doubled document",
            format!("{trimmed}{trimmed}").into_bytes(),
            true,
        );
    } else {
        // Doubled, the keys after an array of tables land in its last
        // table, where unknown keys are ignored: not certainly bad.
        push(
            "doubled",
            format!("{trimmed}\n{trimmed}\n").into_bytes(),
            false,
        );
    }
}

/// Structural mutations of a base document, a seeded sample of them.
fn mutation_cases(base: &Base, doc: &Value, rng: &mut ChaCha8Rng, n: usize, out: &mut Vec<Case>) {
    let toml_format = is_toml(base.file);
    let ext = if toml_format { "toml" } else { "json" };
    let mut all = vec![];
    paths(doc, &mut vec![], &mut all);
    let mut made = Vec::new();
    for path in &all {
        if let Some(d) = removals(doc, path) {
            made.push((format!("remove {}", path_label(path)), d, false));
        }
        for (name, f) in MUTATIONS {
            let mut d = doc.clone();
            let orig = at(&mut doc.clone(), path).clone();
            if let Some(bad) = f(&orig, at(&mut d, path), toml_format) {
                made.push((format!("{name} at {}", path_label(path)), d, bad));
            }
        }
    }
    // A seeded sample; every non-finite and overflow mutation is kept, as
    // those are the ones a finite-number check must catch.
    let keep: Vec<_> = made
        .iter()
        .filter(|(l, _, _)| {
            ["nan", "infinity", "overflowing"]
                .iter()
                .any(|k| l.contains(k))
        })
        .cloned()
        .collect();
    let mut sample: Vec<_> = made.choose_multiple(rng, n).cloned().collect();
    sample.extend(keep);
    for (label, d, bad) in sample {
        let Some(text) = render(&d, toml_format) else {
            continue;
        };
        out.push(Case {
            label: format!("{} {}: {label}", base.cmd, base.file),
            cmd: base.cmd,
            input: Input::File(ext.into(), text.into_bytes()),
            extra: vec![],
            args: base.opts.iter().map(|s| s.to_string()).collect(),
            must_fail: bad,
        });
    }
}

/// Bad option values for each subcommand, on its first base.
fn option_cases(out: &mut Vec<Case>) {
    for (cmd, opts) in OPTIONS {
        let base = BASES.iter().find(|b| b.cmd == *cmd).unwrap();
        let text = std::fs::read(examples().join(base.file)).unwrap();
        let ext = if is_toml(base.file) { "toml" } else { "json" };
        for (opt, kind) in *opts {
            let (bad, odd): (&[&str], &[&str]) = match *kind {
                "number" => (NUMBERS_BAD, NUMBERS_ODD),
                "count" => (COUNTS_BAD, COUNTS_ODD),
                "list" => (LISTS_BAD, LISTS_ODD),
                "word" => (&["", "no-such-value"], &[]),
                _ => (&["/nonexistent-dir/out.file", "/"], &[]),
            };
            // The base's own value of this option is replaced, not doubled.
            let mut args: Vec<String> = vec![];
            let mut skip = false;
            for a in base.opts {
                if std::mem::take(&mut skip) {
                    continue;
                }
                if a == opt {
                    skip = true;
                } else {
                    args.push(a.to_string());
                }
            }
            for (values, must_fail) in [(bad, true), (odd, false)] {
                for v in values {
                    // An empty `--layer` is every layer (a JSON input has none).
                    let must_fail = must_fail && !(*opt == "--layer" && v.is_empty());
                    let mut a = args.clone();
                    // `--opt=value`, as a negative value must be written
                    a.push(format!("{opt}={v}"));
                    out.push(Case {
                        label: format!("{cmd} {opt} {v:?}"),
                        cmd,
                        input: Input::File(ext.into(), text.clone()),
                        extra: vec![],
                        args: a,
                        must_fail,
                    });
                }
            }
        }
    }
}

/// Input paths that are not files, and files in other formats.
fn path_cases(out: &mut Vec<Case>) {
    for cmd in [
        "closure",
        "elastic",
        "design",
        "regions",
        "vgrip",
        "deform",
        "unilateral",
    ] {
        for (label, path) in [
            ("missing file", "/nonexistent-dir/part.json"),
            ("a directory", "/"),
            ("/dev/null", "/dev/null"),
        ] {
            out.push(Case {
                label: format!("{cmd}: {label}"),
                cmd,
                input: Input::Path(path.into()),
                extra: vec![],
                args: vec![],
                must_fail: true,
            });
        }
        out.push(Case {
            label: format!("{cmd}: unknown extension"),
            cmd,
            input: Input::File("yaml".into(), b"a: 1\n".to_vec()),
            extra: vec![],
            args: vec![],
            must_fail: true,
        });
    }
    let json = |s: &str| Input::File("json".into(), s.as_bytes().to_vec());
    // closure --batch with damaged lines
    for (label, lines) in [
        ("a cut line", "{\"wrenches\": [[1, 0, 0]\n"),
        ("a number", "1\n"),
        ("an empty object", "{}\n"),
        ("nan", "{\"wrenches\": [[NaN, 0, 0]]}\n"),
        ("no newline, garbage", "\u{0}\u{1}\u{2}"),
    ] {
        out.push(Case {
            label: format!("closure --batch: {label}"),
            cmd: "closure",
            input: Input::Path("--batch".into()),
            extra: vec![("batch.jsonl".into(), lines.as_bytes().to_vec())],
            args: vec![],
            must_fail: true,
        });
    }
    // a mesh file the part refers to
    let part = |mesh: &str| {
        format!(
            "{{\"outer\": [[0,0],[1,0],[1,1],[0,1]], \"material\": {{\"youngs_modulus\": 1, \
             \"poisson_ratio\": 0.3, \"thickness\": 1, \"elastic_limit_strain\": 1}}, \
             \"mesh\": {{\"file\": \"{mesh}\"}}}}"
        )
    };
    let msh = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n\
               4 0 1 0\n$EndNodes\n$Elements\n2\n1 2 2 0 1 1 2 3\n2 2 2 0 1 1 3 4\n$EndElements\n";
    let mut mesh_case = |label: &str, mesh: Vec<u8>| {
        out.push(Case {
            label: format!("deform mesh file: {label}"),
            cmd: "deform",
            input: json(&part("m.msh")),
            extra: vec![("m.msh".into(), mesh)],
            args: vec!["--pair".into(), "0,0.5,1,0.5".into(), "--no-refine".into()],
            must_fail: true,
        });
    };
    for cut in [10, 60, 100, msh.len() - 15] {
        mesh_case(
            &format!("cut at byte {cut}"),
            msh.as_bytes()[..cut].to_vec(),
        );
    }
    for (from, to) in [
        ("$Nodes\n4\n", "$Nodes\n4000000000000\n"),
        ("$Nodes\n4\n", "$Nodes\n-4\n"),
        ("1 1 0 0", "1 nan 0 0"),
        ("1 1 0 0", "1 1e400 0 0"),
        ("1 2 2 0 1 1 2 3", "1 2 2 0 1 1 2 9"),
        ("1 2 2 0 1 1 2 3", "1 2 2 0 1 1 1 1"),
        ("1 2 2 0 1 1 2 3", "1 2 2 0 1 1 2 -3"),
        ("2.2 0 8", "2.2 1 8"),
        ("$Elements\n2\n", "$Elements\n99999999999999999999\n"),
    ] {
        mesh_case(
            &format!("{from:?} -> {to:?}"),
            msh.replacen(from, to, 1).into_bytes(),
        );
    }
    mesh_case("missing mesh file", vec![]);
    if let Some(c) = out.last_mut() {
        c.extra.clear();
    }
}

/// DXF text of a square plate with a round hole, damaged in many ways.
fn dxf_cases(out: &mut Vec<Case>) {
    let dxf = "0\nSECTION\n2\nENTITIES\n\
               0\nLINE\n8\n0\n10\n0\n20\n0\n11\n10\n21\n0\n\
               0\nLINE\n8\n0\n10\n10\n20\n0\n11\n10\n21\n10\n\
               0\nLINE\n8\n0\n10\n10\n20\n10\n11\n0\n21\n10\n\
               0\nLINE\n8\n0\n10\n0\n20\n10\n11\n0\n21\n0\n\
               0\nCIRCLE\n8\n0\n10\n5\n20\n5\n40\n2\n\
               0\nARC\n8\n0\n10\n5\n20\n5\n40\n1\n50\n0\n51\n90\n\
               0\nLWPOLYLINE\n8\n0\n90\n3\n70\n1\n10\n3\n20\n3\n42\n0.5\n10\n4\n20\n3\n10\n4\n20\n4\n\
               0\nENDSEC\n0\nEOF\n";
    let mut push = |label: String, text: String, must_fail: bool| {
        out.push(Case {
            label: format!("vgrip dxf: {label}"),
            cmd: "vgrip",
            input: Input::File("dxf".into(), text.into_bytes()),
            extra: vec![],
            args: vec![],
            must_fail,
        });
    };
    let t = dxf.trim_end();
    for cut in [20, t.len() / 2, t.len() - 4] {
        push(format!("cut at byte {cut}"), t[..cut].to_string(), false);
    }
    let bad_values = [
        "nan", "inf", "-inf", "1e400", "x", "", "1e308", "-1e308", "1e-320",
    ];
    for (code, label) in [
        ("40\n2\n", "circle radius"),
        ("42\n0.5\n", "bulge"),
        ("51\n90\n", "arc end"),
    ] {
        for v in bad_values {
            let must_fail = ["nan", "inf", "-inf", "1e400", "x", ""].contains(&v);
            let code_line = code.split('\n').next().unwrap();
            push(
                format!("{label} {v:?}"),
                dxf.replacen(code, &format!("{code_line}\n{v}\n"), 1),
                must_fail,
            );
        }
    }
    push(
        "negative radius".into(),
        dxf.replacen("40\n2\n", "40\n-2\n", 1),
        true,
    );
    push(
        "zero radius".into(),
        dxf.replacen("40\n2\n", "40\n0\n", 1),
        false,
    );
    push(
        "huge vertex count".into(),
        dxf.replacen("90\n3\n", "90\n4000000000\n", 1),
        false,
    );
    push(
        "group code not a number".into(),
        dxf.replacen("10\n0\n", "ten\n0\n", 1),
        true,
    );
    push(
        "binary DXF".into(),
        "AutoCAD Binary DXF\r\n\x1a\0garbage".into(),
        true,
    );
    push(
        "no entities".into(),
        "0\nSECTION\n2\nENTITIES\n0\nENDSEC\n0\nEOF\n".into(),
        true,
    );
}

/// Every case of the corpus, in a fixed order.
fn corpus(seed: u64, per_base: usize) -> Vec<Case> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = vec![];
    for base in BASES {
        let text = std::fs::read_to_string(examples().join(base.file)).unwrap();
        syntax_cases(base, &text, &mut out);
        mutation_cases(base, &parse_base(base.file), &mut rng, per_base, &mut out);
    }
    option_cases(&mut out);
    path_cases(&mut out);
    dxf_cases(&mut out);
    out
}

/// What went wrong with one case, if anything.
fn run(case: &Case, dir: &Path) -> Result<Duration, String> {
    std::fs::create_dir_all(dir).unwrap();
    for (name, bytes) in &case.extra {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let mut names = vec![];
    // The shell sets the address-space limit (in KiB) and becomes fixel.
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!(
            "ulimit -v {} && exec \"$0\" \"$@\"",
            MEMORY_LIMIT >> 10
        ))
        .arg(env!("CARGO_BIN_EXE_fixel"))
        .arg(case.cmd);
    match &case.input {
        Input::File(ext, bytes) => {
            let p = dir.join(format!("input.{ext}"));
            std::fs::write(&p, bytes).unwrap();
            cmd.arg(&p);
            names.push(p.to_string_lossy().into_owned());
        }
        Input::Path(p) if p == "--batch" => {
            let p = dir.join("batch.jsonl");
            cmd.arg("--batch").arg(&p);
            names.push(p.to_string_lossy().into_owned());
        }
        Input::Path(p) => {
            cmd.arg(p);
            names.push(p.clone());
        }
    }
    for (name, _) in &case.extra {
        names.push(name.clone());
    }
    names.extend(
        case.args
            .iter()
            .filter(|a| a.starts_with("--"))
            .map(|a| a.split('=').next().unwrap_or(a).to_string()),
    );
    cmd.args(&case.args).arg("--json").current_dir(dir);
    cmd.stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let start = Instant::now();
    let mut child = cmd.spawn().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        std::io::Read::read_to_end(&mut stderr, &mut s).ok();
        s
    });
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > DEADLINE {
            child.kill().ok();
            child.wait().ok();
            return Err(format!("still running after {DEADLINE:?}: killed"));
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let took = start.elapsed();
    let err = String::from_utf8_lossy(&reader.join().unwrap()).into_owned();
    let short: String = err.chars().take(300).collect();
    if err.contains("panicked") || err.contains("RUST_BACKTRACE") {
        return Err(format!("panic: {short}"));
    }
    if let Some(sig) = status.signal() {
        return Err(format!("killed by signal {sig} (abort or crash): {short}"));
    }
    match status.code() {
        Some(0) if case.must_fail => Err("bad input accepted (exit 0)".into()),
        Some(0) => Ok(took),
        Some(2) if err.trim().is_empty() => Err("exit 2 with nothing on stderr".into()),
        Some(2) if !names.iter().any(|n| err.contains(n.as_str())) => {
            Err(format!("exit 2 without naming the file or option: {short}"))
        }
        Some(2) => Ok(took),
        c => Err(format!("exit {c:?}: {short}")),
    }
}

#[test]
fn no_bad_input_panics_aborts_hangs_or_passes() {
    let seed = std::env::var("FIXEL_CORPUS_SEED").map_or(1, |s| s.parse().unwrap());
    let per_base = std::env::var("FIXEL_CORPUS_MUTATIONS").map_or(40, |s| s.parse().unwrap());
    let cases = corpus(seed, per_base);
    let root = std::env::temp_dir().join(format!("fixel-corpus-{}", std::process::id()));
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(vec![]);
    let slowest = Mutex::new((Duration::ZERO, String::new()));
    let workers = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(8);
    let start = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = cases.get(i) else { break };
                    match run(case, &root.join(i.to_string())) {
                        Ok(t) => {
                            let mut w = slowest.lock().unwrap();
                            if t > w.0 {
                                *w = (t, case.label.clone());
                            }
                        }
                        Err(e) => failures
                            .lock()
                            .unwrap()
                            .push(format!("{}: {e}", case.label)),
                    }
                }
            });
        }
    });
    std::fs::remove_dir_all(&root).ok();
    let failures = failures.into_inner().unwrap();
    let (t, label) = slowest.into_inner().unwrap();
    println!(
        "{} cases in {:.1} s on {workers} workers; slowest {:.2} s: {label}",
        cases.len(),
        start.elapsed().as_secs_f64(),
        t.as_secs_f64()
    );
    for f in &failures {
        println!("FAIL {f}");
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed",
        failures.len(),
        cases.len()
    );
}
