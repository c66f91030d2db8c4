//! fixel-core's controller checks run on an emulated Cortex-M4F (QEMU's
//! mps2-an386) and compared with the host.
//!
//! The test generates vectors, builds `firmware-m4/` for
//! thumbv7em-none-eabihf with them built in, runs it under
//! `qemu-system-arm -icount shift=0`, and checks every result against the
//! same check code (`firmware-m4/src/checks.rs`, included below) run on the
//! host in f32 (identical verdicts and bits) and in f64 (identical verdicts
//! away from ties, numbers to 1e-3 relative). It then builds one image per
//! check to measure the flash each adds, prints the cost table and compares
//! it with `firmware-m4/costs.txt`: a check whose instructions, stack or
//! flash grew by more than a quarter fails (`FIXEL_UPDATE_COSTS=1` rewrites
//! the file).
//!
//! Without qemu-system-arm or the thumbv7em target the test says so and
//! passes, unless `FIXEL_REQUIRE_QEMU=1` (set by `.ci/run` once it has
//! installed both), when it fails.

#[allow(dead_code)]
#[path = "../../firmware-m4/src/checks.rs"]
mod checks;

use fixel_core::wire::{self, Band, Contact, Message, Model, Plan, PlannedContact};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::process::Command;

fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../firmware-m4")
}

fn words(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn unit<const D: usize>(rng: &mut ChaCha8Rng) -> [f32; D] {
    loop {
        let v: [f32; D] = std::array::from_fn(|_| rng.random_range(-1.0f32..1.0));
        let l = v.iter().map(|x| x * x).sum::<f32>().sqrt();
        if l > 0.1 && l <= 1.0 {
            return v.map(|x| x / l);
        }
    }
}

/// 7 frictionless contacts on the faces of a cube, closed (by fixel-core
/// in f64 on the host) when `closed`, else not: drawn until one is.
fn seven(rng: &mut ChaCha8Rng, closed: bool) -> Vec<f32> {
    loop {
        let mut v = Vec::new();
        let mut cs = Vec::new();
        for _ in 0..7 {
            let axis = rng.random_range(0..3);
            let side = if rng.random_bool(0.5) { 1.0f32 } else { -1.0 };
            let mut p: [f32; 3] = std::array::from_fn(|_| rng.random_range(-0.9f32..0.9));
            p[axis] = side;
            let mut n = [0.0f32; 3];
            n[axis] = -side;
            v.extend(p);
            v.extend(n);
            cs.push(fixel_core::Contact3 {
                p: p.map(f64::from),
                n: n.map(f64::from),
            });
        }
        let g = fixel_core::Wrenches::<f64, 8>::from_spatial(
            &cs,
            fixel_core::ContactModel::Frictionless,
            fixel_core::Frame::default(),
        )
        .unwrap();
        let c = fixel_core::closure(&g).unwrap();
        if c.is_form_closed() == closed && c.margin.is_none_or(|m| m.abs() > 1e-3) {
            return v;
        }
    }
}

/// 4 planar contacts on the sides of a square, normals tilted.
fn four(rng: &mut ChaCha8Rng) -> Vec<f32> {
    let sides = [
        ([1.0, 0.0], [-1.0, 0.0]),
        ([-1.0, 0.0], [1.0, 0.0]),
        ([0.0, 1.0], [0.0, -1.0]),
        ([0.0, -1.0], [0.0, 1.0]),
    ];
    let mut v = Vec::new();
    for (c, n) in sides {
        let s = rng.random_range(-0.6f32..0.6);
        let p = [c[0] + s * n[1], c[1] - s * n[0]];
        let a = rng.random_range(-0.3f32..0.3);
        v.extend(p);
        v.extend([
            n[0] * a.cos() - n[1] * a.sin(),
            n[0] * a.sin() + n[1] * a.cos(),
        ]);
    }
    v
}

fn plan(rng: &mut ChaCha8Rng, id: u32) -> Vec<u8> {
    let mut contacts = heapless::Vec::new();
    for _ in 0..4 {
        let p: [f32; 3] = unit(rng);
        let c = PlannedContact {
            at: Contact {
                p,
                n: p.map(|x| -x),
            },
            radius: 0.01,
            min_cos: 0.95,
        };
        contacts.push(c).unwrap();
    }
    let plan = Plan {
        part_id: 7,
        plan_id: id,
        dim: 3,
        model: Model::Coulomb { mu: 0.5, edges: 8 },
        torque_scale: 1.0,
        contacts,
        jaw_separation: Band {
            min: 0.02,
            max: 0.03,
        },
        preload: 1.0,
        clamp_force: Band {
            min: 1.0,
            max: 10.0,
        },
        planned_margin: rng.random_range(0.01f32..0.2),
        min_margin: 0.005,
        min_sigma: 0.01,
        valid_ms: 1000,
        spec: wire::Spec::Grasp,
    };
    let frame = wire::Frame {
        request_id: id,
        msg: Message::Plan(plan),
    };
    let mut buf = [0u8; wire::MAX_FRAME];
    wire::encode(&frame, &mut buf).unwrap().to_vec()
}

/// The vector records: (tag, payload), in file order.
fn vectors() -> Vec<(u8, Vec<u8>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let mut out = Vec::new();
    for k in 0..12 {
        let s = words(&seven(&mut rng, k % 3 != 0));
        for tag in [0u8, 1, 2, 8, 9] {
            out.push((tag, s.clone()));
        }
    }
    for _ in 0..12 {
        let mut e = four(&mut rng);
        let u: [f32; 3] = unit(&mut rng);
        e.extend(u.map(|x| 0.5 * x));
        out.push((3, words(&e)));
        out.push((4, words(&four(&mut rng))));
    }
    for _ in 0..12 {
        let mut r = Vec::new();
        for _ in 0..4 {
            let lo = rng.random_range(0.0f32..1.0);
            r.extend([lo, lo + rng.random_range(0.0f32..0.5)]);
        }
        let inside = rng.random_bool(0.5);
        for k in 0..4 {
            let (lo, hi) = (r[2 * k], r[2 * k + 1]);
            r.push(if inside {
                lo + rng.random_range(0.0f32..=1.0) * (hi - lo)
            } else {
                rng.random_range(0.0f32..1.5)
            });
        }
        out.push((5, words(&r)));
    }
    for _ in 0..12 {
        let mut g = Vec::new();
        for _ in 0..2 {
            g.extend(std::array::from_fn::<f32, 2, _>(|_| {
                rng.random_range(-1.0f32..1.0)
            }));
            g.extend(unit::<2>(&mut rng));
            g.extend(unit::<2>(&mut rng));
        }
        out.push((6, words(&g)));
    }
    for id in 1..=3 {
        out.push((7, plan(&mut rng, id)));
    }
    out.extend(tick_vectors(&mut rng));
    out
}

fn planar(p: [f32; 2], n: [f32; 2]) -> Contact {
    Contact {
        p: [p[0], p[1], 0.0],
        n: [n[0], n[1], 0.0],
    }
}

/// A planar plan of these contacts and spec (bands: separation [1.8, 1.95], force [0.5, 2]).
fn tick_plan(contacts: &[Contact], spec: wire::Spec) -> Plan {
    Plan {
        part_id: 9,
        plan_id: 1,
        dim: 2,
        model: Model::Frictionless,
        torque_scale: 1.0,
        contacts: contacts
            .iter()
            .map(|c| PlannedContact {
                at: *c,
                radius: 0.05,
                min_cos: 0.98,
            })
            .collect(),
        jaw_separation: Band {
            min: 1.8,
            max: 1.95,
        },
        preload: 1.0,
        clamp_force: Band { min: 0.5, max: 2.0 },
        planned_margin: 0.25,
        min_margin: 0.05,
        min_sigma: 0.0,
        valid_ms: 1000,
        spec,
    }
}

/// A tick record's payload: the plan's frame, then the sensed contacts, force and jaw.
fn tick_record(plan: &Plan, sensed: &[Contact], force: f32, jaw: f32) -> Vec<u8> {
    let frame = wire::Frame {
        request_id: 1,
        msg: Message::Plan(plan.clone()),
    };
    let mut buf = [0u8; wire::MAX_FRAME];
    let bytes = wire::encode(&frame, &mut buf).unwrap();
    let mut out = (bytes.len() as u16).to_le_bytes().to_vec();
    out.extend_from_slice(bytes);
    out.push(sensed.len() as u8);
    let mut w: Vec<f32> = sensed
        .iter()
        .flat_map(|c| c.p.into_iter().chain(c.n))
        .collect();
    w.extend([force, jaw]);
    out.extend(words(&w));
    out
}

/// The per-tick checks of the planner's plan kinds (tags 10–12): the
/// square's four contacts in arcs, two jaws on a deformable part, a v-grip;
/// each sensed as planned (with noise) and with its fault.
fn tick_vectors(rng: &mut ChaCha8Rng) -> Vec<(u8, Vec<u8>)> {
    let arc = |a: [f32; 2], b: [f32; 2]| wire::Arc {
        points: [a, [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])], b]
            .into_iter()
            .collect(),
        tol: 0.01,
        min_cos: 0.98,
    };
    let square = [
        planar([-1.0, 0.5], [1.0, 0.0]),
        planar([1.0, -0.5], [-1.0, 0.0]),
        planar([0.5, -1.0], [0.0, 1.0]),
        planar([-0.5, 1.0], [0.0, -1.0]),
    ];
    let arcs = [
        arc([-1.0, 0.7], [-1.0, 0.3]),
        arc([1.0, -0.7], [1.0, -0.3]),
        arc([0.3, -1.0], [0.7, -1.0]),
        arc([-0.3, 1.0], [-0.7, 1.0]),
    ];
    let regions = tick_plan(&square, wire::Spec::Regions(arcs.into_iter().collect()));
    let mut out = Vec::new();
    for k in 0..8 {
        let mut s = square;
        for c in &mut s {
            c.p[0] += rng.random_range(-0.004f32..0.004);
            c.p[1] += rng.random_range(-0.004f32..0.004);
        }
        if k % 2 == 1 {
            s[k / 2].p[0] += 0.3; // slid along or off its edge: out
        }
        out.push((10, tick_record(&regions, &s, 1.0, 1.9)));
    }
    let two = [
        planar([-1.0, 0.0], [1.0, 0.0]),
        planar([1.0, 0.0], [-1.0, 0.0]),
    ];
    let jaws = wire::Jaws {
        sigma0: 2.0,
        sigma_star: 1.9,
        elastic_limit: 1.7,
        stiffness: 10.0,
        quality_fraction: 0.9,
    };
    let jaws = tick_plan(&two, wire::Spec::Jaws(jaws));
    // (separation, force): held; held; below the band; past the elastic limit; too light.
    for (sep, force) in [
        (1.9f32, 1.0f32),
        (1.85, 1.5),
        (1.75, 1.0),
        (1.69, 3.1),
        (1.94, 0.4),
    ] {
        out.push((11, tick_record(&jaws, &two, force, sep)));
    }
    let (r, centres) = (0.1f32, [[-1.0f32, 0.0], [1.0, 0.0]]);
    let normals = [[[0.6, 0.8], [0.6, -0.8]], [[-0.6, 0.8], [-0.6, -0.8]]];
    let c: Vec<Contact> = (0..4)
        .map(|k| {
            let (centre, n) = (centres[k / 2], normals[k / 2][k % 2]);
            planar([centre[0] + r * n[0], centre[1] + r * n[1]], n)
        })
        .collect();
    let v = wire::VGrip {
        vertices: centres,
        centres,
        radius: r,
        seat_tol: 0.05,
        sensitivity: 1.0,
    };
    let vgrip = tick_plan(&c, wire::Spec::VGrip(v));
    for k in 0..4 {
        let mut s = c.clone();
        if k >= 2 {
            s[2 * (k - 2)].p[1] += 0.2; // a jaw pulled off its vertex
            s[2 * (k - 2) + 1].p[1] += 0.2;
        }
        out.push((12, tick_record(&vgrip, &s, 1.0, 1.9)));
    }
    out
}

fn file_of(records: &[(u8, Vec<u8>)]) -> Vec<u8> {
    let mut f = Vec::new();
    for (tag, p) in records {
        f.push(*tag);
        f.extend(&(p.len() as u32).to_le_bytes()[..3]);
        f.extend(p);
    }
    f
}

/// Builds the firmware (with `only` = FIXEL_ONLY) and runs it; its output lines.
fn build_and_run(vectors: &Path, only: Option<&str>) -> Result<Vec<String>, String> {
    let dir = firmware_dir();
    let mut build = Command::new(env!("CARGO"));
    build
        .current_dir(&dir)
        .args(["build", "--release", "--locked", "--quiet"])
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env("FIXEL_VECTORS", vectors)
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET");
    match only {
        Some(k) => build.env("FIXEL_ONLY", k),
        None => build.env_remove("FIXEL_ONLY"),
    };
    let st = build.status().map_err(|e| format!("cargo: {e}"))?;
    if !st.success() {
        return Err(format!("building firmware-m4 failed: {st}"));
    }
    let elf = dir.join("target/thumbv7em-none-eabihf/release/fixel-firmware-m4");
    let mut child = Command::new("qemu-system-arm")
        .args(["-machine", "mps2-an386", "-cpu", "cortex-m4", "-nographic"])
        .args([
            "-semihosting-config",
            "enable=on,target=native",
            "-icount",
            "shift=0",
        ])
        .arg("-kernel")
        .arg(&elf)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .map_err(|e| format!("qemu-system-arm: {e}"))?;
    let started = std::time::Instant::now();
    loop {
        if child.try_wait().map_err(|e| e.to_string())?.is_some() {
            break;
        }
        if started.elapsed() > std::time::Duration::from_secs(300) {
            let _ = child.kill();
            return Err("the firmware ran for more than 300 s".into());
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(format!("the firmware exited with {}", out.status));
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect())
}

fn available() -> Result<(), String> {
    let qemu = Command::new("qemu-system-arm").arg("--version").output();
    if !qemu.is_ok_and(|o| o.status.success()) {
        return Err("qemu-system-arm is not installed".into());
    }
    let t = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output();
    match t {
        Ok(o) if String::from_utf8_lossy(&o.stdout).contains("thumbv7em-none-eabihf") => Ok(()),
        _ => Err("the thumbv7em-none-eabihf target is not installed".into()),
    }
}

/// One result line of the firmware.
struct Line {
    tag: u8,
    verdict: i32,
    values: [f32; 6],
    word: u32,
    instructions: u64,
    stack: u64,
}

fn parse(l: &str) -> Option<Line> {
    let f: Vec<&str> = l.split_whitespace().collect();
    if f.first() != Some(&"R") || f.len() != 13 {
        return None;
    }
    let bits = |i: usize| u32::from_str_radix(f[i], 16).ok().map(f32::from_bits);
    Some(Line {
        tag: f[1].parse().ok()?,
        verdict: f[3].parse().ok()?,
        values: [bits(4)?, bits(5)?, bits(6)?, bits(7)?, bits(8)?, bits(9)?],
        word: f[10].parse().ok()?,
        instructions: f[11].parse().ok()?,
        stack: f[12].parse().ok()?,
    })
}

fn same_bits(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Compares one target result with the host's f32 (bits) and f64 runs.
fn compare(tag: u8, payload: &[u8], t: &Line) -> Result<(), String> {
    let (name, _) = checks::CHECKS[usize::from(tag)];
    let (h32, h64): (checks::Out<f32>, Option<checks::Out<f64>>) = if tag == 7 {
        (checks::wire_check(payload), None)
    } else if let Some(checks::Input::Tick(t)) = checks::decode::<f32>(tag, payload) {
        (checks::tick_check(&t), None)
    } else {
        (
            checks::run(tag, &checks::decode::<f32>(tag, payload).unwrap()).unwrap(),
            checks::run(tag, &checks::decode::<f64>(tag, payload).unwrap()),
        )
    };
    if t.verdict != h32.verdict || t.word != h32.word {
        return Err(format!(
            "{name}: target {} / {}, host f32 {} / {}",
            t.verdict, t.word, h32.verdict, h32.word
        ));
    }
    for (k, (a, b)) in t.values.iter().zip(&h32.values).enumerate() {
        if !same_bits(*a, *b) {
            return Err(format!("{name}: value {k}: target {a:e}, host f32 {b:e}"));
        }
    }
    let Some(h64) = h64 else { return Ok(()) };
    // f32 and f64 verdicts agree unless the f64 margin is within f32's reach of a tie
    let tie = h64.values[0].is_finite() && h64.values[0].abs() < 1e-4;
    if h64.verdict != h32.verdict && !tie {
        return Err(format!(
            "{name}: f32 verdict {}, f64 {}",
            h32.verdict, h64.verdict
        ));
    }
    if h64.verdict == h32.verdict && !tie {
        for (k, (a, b)) in h32.values.iter().zip(&h64.values).enumerate() {
            let (a, b) = (f64::from(*a), *b);
            if !(a.is_nan() && b.is_nan()) && (a - b).abs() > 1e-3 * b.abs().max(1e-2) {
                return Err(format!("{name}: value {k}: f32 {a:e}, f64 {b:e}"));
            }
        }
    }
    Ok(())
}

/// The costs of one check: worst instructions and stack over its vectors, flash.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cost {
    instructions: u64,
    stack: u64,
    flash: u64,
}

fn read_costs(path: &Path) -> Vec<(String, Cost)> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            Some((
                f.first()?.to_string(),
                Cost {
                    instructions: f.get(1)?.parse().ok()?,
                    stack: f.get(2)?.parse().ok()?,
                    flash: f.get(3)?.parse().ok()?,
                },
            ))
        })
        .collect()
}

fn flash_of(lines: &[String]) -> u64 {
    lines
        .iter()
        .find_map(|l| l.strip_prefix("FLASH ")?.parse().ok())
        .expect("the firmware reports its flash")
}

#[test]
fn controller_checks_run_on_a_cortex_m4f_and_agree_with_the_host() {
    if let Err(why) = available() {
        assert!(
            std::env::var_os("FIXEL_REQUIRE_QEMU").is_none(),
            "FIXEL_REQUIRE_QEMU is set but {why}"
        );
        eprintln!("SKIPPED: {why}: the Cortex-M4F test did not run");
        return;
    }
    let recs = vectors();
    // beside the firmware's build, where it stays for a run by hand: in
    // firmware-m4/, `FIXEL_VECTORS=$PWD/target/vectors.bin cargo run --release`
    // (the runner in .cargo/config.toml starts QEMU)
    let dir = firmware_dir().join("target");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("vectors.bin");
    std::fs::write(&path, file_of(&recs)).unwrap();
    let lines = build_and_run(&path, None).unwrap_or_else(|e| panic!("{e}"));
    let cal: Vec<u64> = lines
        .iter()
        .find_map(|l| {
            l.strip_prefix("CAL ").map(|r| {
                r.split_whitespace()
                    .filter_map(|x| x.parse().ok())
                    .collect()
            })
        })
        .expect("calibration line");
    // 1000 NOPs a run, 40 runs: 1000 ticks (plus the loop), one tick per 40 instructions
    assert!(
        (1000..=1004).contains(&cal[2]),
        "SysTick does not count 40 instructions a tick: {cal:?}"
    );
    let results: Vec<Line> = lines.iter().filter_map(|l| parse(l)).collect();
    assert_eq!(
        results.len(),
        recs.len(),
        "one result per vector:\n{}",
        lines.join("\n")
    );
    assert_eq!(lines.last().map(String::as_str), Some("END"));
    let mut worst = vec![
        Cost {
            instructions: 0,
            stack: 0,
            flash: 0
        };
        checks::CHECKS.len()
    ];
    // per check and verdict: (fewest, most) instructions
    let mut verdicts = vec![std::collections::BTreeMap::new(); checks::CHECKS.len()];
    for ((tag, payload), t) in recs.iter().zip(&results) {
        assert_eq!(*tag, t.tag);
        compare(*tag, payload, t).unwrap_or_else(|e| panic!("{e}"));
        let w = &mut worst[usize::from(*tag)];
        w.instructions = w.instructions.max(t.instructions);
        w.stack = w.stack.max(t.stack);
        let e = verdicts[usize::from(*tag)]
            .entry(t.verdict)
            .or_insert((u64::MAX, 0));
        *e = (e.0.min(t.instructions), e.1.max(t.instructions));
    }
    // flash: each check alone, less the harness alone
    let harness = flash_of(&build_and_run(&path, Some("none")).unwrap());
    for (k, w) in worst.iter_mut().enumerate() {
        w.flash = flash_of(&build_and_run(&path, Some(&k.to_string())).unwrap()) - harness;
    }
    let all = flash_of(&lines) - harness;
    let mut table = String::from(
        "# check        instructions  stack_bytes  flash_bytes   (worst over the test vectors; f32; Cortex-M4F, QEMU mps2-an386)\n",
    );
    for ((name, _), w) in checks::CHECKS.iter().zip(&worst) {
        table += &format!(
            "{name:<14} {:>12} {:>12} {:>12}\n",
            w.instructions, w.stack, w.flash
        );
    }
    table +=
        &format!("# all checks together: {all} bytes of flash (harness {harness} bytes more)\n");
    eprintln!("{table}");
    for (v, (name, _)) in verdicts.iter().zip(checks::CHECKS.iter()) {
        eprintln!("{name}: instructions by verdict {v:?}");
    }
    let file = firmware_dir().join("costs.txt");
    if std::env::var_os("FIXEL_UPDATE_COSTS").is_some() {
        std::fs::write(&file, &table).unwrap();
        return;
    }
    let kept = read_costs(&file);
    assert_eq!(
        kept.len(),
        checks::CHECKS.len(),
        "{} lists every check (FIXEL_UPDATE_COSTS=1 writes it)",
        file.display()
    );
    for ((name, _), w) in checks::CHECKS.iter().zip(&worst) {
        let k = kept
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| *c)
            .unwrap();
        let grew = |now: u64, then: u64| now > then + then / 4 + 16;
        assert!(
            !grew(w.instructions, k.instructions)
                && !grew(w.stack, k.stack)
                && !grew(w.flash, k.flash),
            "{name} is costlier than firmware-m4/costs.txt says: now {w:?}, kept {k:?}"
        );
    }
}

/// The tick vectors reach every reason they are meant to (on the host,
/// without QEMU): in-region and out for regions, each band and the
/// elastic limit for jaws, seated and not for the v-grip.
#[test]
fn tick_vectors_exercise_each_reason() {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let codes: Vec<(u8, i32)> = tick_vectors(&mut rng)
        .iter()
        .map(|(tag, p)| {
            let Some(checks::Input::Tick(t)) = checks::decode::<f32>(*tag, p) else {
                panic!("tick record {tag} does not decode")
            };
            (*tag, checks::tick_check(&t).verdict)
        })
        .collect();
    let code = checks::reason_code;
    let out = |k: u8| code(wire::SafeReason::OutOfRegion { contact: k });
    let seat = |j: u8| code(wire::SafeReason::NotSeated { jaw: j });
    let expected = [
        (10, 0),
        (10, out(0)),
        (10, 0),
        (10, out(1)),
        (10, 0),
        (10, out(2)),
        (10, 0),
        (10, out(3)),
        (11, 0),
        (11, 0),
        (11, code(wire::SafeReason::JawLimit)),
        (11, code(wire::SafeReason::ElasticLimit)),
        (11, code(wire::SafeReason::ForceLimit)),
        (12, 0),
        (12, 0),
        (12, seat(0)),
        (12, seat(1)),
    ];
    assert_eq!(codes, expected);
}
