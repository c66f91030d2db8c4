//! The controller link with real processes: `fixel serve` and
//! `fixel-firmware-sim`, each test in its own iceoryx2 domain.

use fixel_tests::ipc::{Domain, Proc, demo_files, planner_stats, summary};
use serde_json::{Value, json};
use std::time::{Duration, Instant};

const T: Duration = Duration::from_secs(20);

fn is_state(v: &Value, to: &str) -> bool {
    v["event"] == "state" && v["to"] == to
}

#[test]
fn ipc_clean_run() {
    let d = Domain::new("clean");
    let sc = d.scenario("s.json", |_| {});
    let planner = Proc::planner(&d, &sc);
    let (code, lines) = Proc::controller(&d, &sc, 1500).finish(T);
    let s = summary(&lines);
    assert_eq!(code, Some(0), "{s}");
    assert_eq!(s["ticks"], 1500);
    assert_eq!(s["final_state"], "hold", "{s}");
    assert_eq!(s["safety_violations"], 0);
    // idle → approach → grasp → hold, in that order, and nothing else.
    let path: Vec<&str> = lines
        .iter()
        .filter(|v| v["event"] == "state")
        .map(|v| v["to"].as_str().unwrap())
        .collect();
    if s["deadline_misses"] == 0 {
        assert_eq!(path, ["approach", "grasp", "hold"], "{lines:?}");
    }
    // The planner's thresholds: planned margin 0.25 (square grasp), min 0.3 × 0.25.
    let wm = s["worst_margin"].as_f64().unwrap();
    assert!(wm > 0.075 && wm <= 0.26, "worst margin {wm}");
    // Every heartbeat is accounted for: answered (one RTT sample each),
    // missed (counted as a deadline miss) or the one still in flight. How
    // many get answered within their tick depends on the machine's load
    // (a starved planner answers late), so that count is not asserted; a
    // run that answered nothing would have missed its deadlines instead.
    let hb = &s["heartbeats"];
    let n = |k: &str| hb[k].as_u64().unwrap();
    assert_eq!(n("answered"), s["rtt_us"]["n"].as_u64().unwrap(), "{s}");
    assert_eq!(
        n("sent"),
        n("answered") + n("missed") + n("in_flight"),
        "{s}"
    );
    assert!(n("in_flight") <= 1, "{s}");
    assert!(n("missed") <= s["deadline_misses"].as_u64().unwrap(), "{s}");
    assert!(n("answered") > 0, "{s}");
    // The control tick (checks, state machine, telemetry encoding) allocated
    // nothing in steady state (counting global allocator in the controller).
    // iceoryx2's send path is counted apart: see allocations_by_part.
    assert!(s["hold_ticks_checked_for_allocations"].as_u64().unwrap() > 500);
    assert_eq!(s["allocations_by_part"]["control_tick"], 0, "{s}");
    let (pcode, plines) = planner.finish(T);
    assert_eq!(pcode, Some(0));
    let p = planner_stats(&plines);
    // Every telemetry message published arrived.
    assert_eq!(p["telemetry"], s["telemetry_sent"], "{p} {s}");
    assert_eq!(p["telemetry_dropped"], 0);
    assert!(p["cache_hits"].as_u64().unwrap() >= 1, "{p}");
    assert_eq!(d.wait_clean(), Vec::<std::path::PathBuf>::new());
}

#[test]
fn ipc_planner_killed_then_restarted() {
    let d = Domain::new("pkill");
    let sc = d.scenario("s.json", |v| v["deadline_ms"] = json!(50));
    let planner = Proc::planner(&d, &sc);
    let mut ctl = Proc::controller(&d, &sc, 6000);
    ctl.wait_for(T, |v| is_state(v, "hold")).expect("no hold");
    std::thread::sleep(Duration::from_millis(200));
    let killed = Instant::now();
    planner.kill();
    let (at, safe) = ctl
        .wait_for(T, |v| is_state(v, "safe"))
        .expect("controller did not go safe");
    let reason = safe["reason"].as_str().unwrap();
    assert!(
        reason == "planner_gone" || reason == "planner_deadline",
        "{safe}"
    );
    // At the first tick after the deadline (50 ms = 50 ticks) ran out, counted in
    // control ticks; in wall time within the deadline plus scheduling delay of a
    // loaded 2-core machine.
    // The tick bound holds when the loop kept its rate; an overrun tick (the
    // loop catching up on a loaded machine) skips tick numbers, so it is
    // checked against the summary's overrun count below.
    let ticks = safe["ticks_since_last_ack"].as_u64().unwrap();
    let since = safe["since_last_ack_ms"].as_f64().unwrap();
    assert!(
        since <= 50.0 + 100.0,
        "safe {since} ms after the last answer"
    );
    assert!(at.duration_since(killed) < Duration::from_millis(1000));
    // A new planner: the controller recovers and holds again.
    std::thread::sleep(Duration::from_millis(300));
    let planner2 = Proc::planner(&d, &sc);
    ctl.wait_for(T, |v| is_state(v, "hold"))
        .expect("did not hold again after the planner came back");
    let (code, lines) = ctl.finish(T);
    let s = summary(&lines);
    assert_eq!(code, Some(0), "{s}");
    assert_eq!(s["final_state"], "hold", "{s}");
    assert_eq!(s["safety_violations"], 0);
    assert!(s["deadline_misses"].as_u64().unwrap() >= 1);
    let overruns = s["tick_overruns"].as_u64().unwrap();
    assert!(
        ticks <= 51 + overruns,
        "safe {ticks} ticks after the last answer with {overruns} overrun ticks: {safe}"
    );
    let (pcode, _) = planner2.finish(T);
    assert_eq!(pcode, Some(0));
    assert_eq!(d.wait_clean(), Vec::<std::path::PathBuf>::new());
}

#[test]
fn ipc_controller_killed_planner_serves_the_next() {
    let d = Domain::new("ckill");
    let sc = d.scenario("s.json", |_| {});
    let planner = Proc::planner(&d, &sc);
    let mut c1 = Proc::controller(&d, &sc, 10_000);
    c1.wait_for(T, |v| is_state(v, "hold")).expect("no hold");
    c1.kill();
    // The planner cleans the dead controller up (it polls for dead nodes every 100 ms).
    std::thread::sleep(Duration::from_millis(400));
    let (code, lines) = Proc::controller(&d, &sc, 1000).finish(T);
    let s = summary(&lines);
    assert_eq!(code, Some(0), "{s}");
    assert_eq!(s["final_state"], "hold", "{s}");
    let (pcode, plines) = planner.finish(T);
    assert_eq!(pcode, Some(0));
    let p = planner_stats(&plines);
    assert!(p["dead_nodes_cleaned"].as_u64().unwrap() >= 1, "{p}");
    assert!(p["telemetry_sessions"].as_u64().unwrap() >= 2, "{p}");
    assert_eq!(d.wait_clean(), Vec::<std::path::PathBuf>::new());
}

#[test]
fn ipc_contact_drifting_out_of_its_region_goes_safe() {
    let d = Domain::new("drift");
    // Contact 0 at (-1, 0.5) slides along its face (+y) at 0.2 units/s from 600 ms:
    // it leaves its 0.05 region after 250 ms while the grasp stays closed.
    let sc = d.scenario("s.json", |v| {
        v["faults"] =
            json!([{"kind": "drift", "at_ms": 600, "contact": 0, "velocity": [0.0, 0.2, 0.0]}]);
    });
    let planner = Proc::planner(&d, &sc);
    let (code, lines) = Proc::controller(&d, &sc, 1500).finish(T);
    let s = summary(&lines);
    assert_eq!(code, Some(3), "a safety violation exits with 3: {s}");
    // The first safe state caused by a failed check (a loaded machine may add
    // planner-deadline safe periods before it, from which the controller recovers).
    let safe = lines
        .iter()
        .find(|v| {
            is_state(v, "safe")
                && !v["reason"].as_str().unwrap().starts_with("planner")
                && v["reason"] != "plan_expired"
        })
        .expect("never safe for a failed check");
    assert_eq!(safe["reason"], "contact_out_of_region", "{safe}");
    assert_eq!(safe["contact"], 0);
    let link_trouble = lines.iter().any(|v| is_state(v, "safe") && v != safe);
    let t = safe["t_ms"].as_u64().unwrap();
    if !link_trouble {
        assert_eq!(safe["from"], "hold");
        // 0.05 / 0.2 = 250 ms after 600 ms, give or take the position noise (0.001).
        assert!((830..=880).contains(&t), "safe at {t} ms");
    } else {
        assert!(
            t >= 830,
            "safe at {t} ms, before the contact could leave its region"
        );
    }
    assert_eq!(s["final_state"], "safe");
    assert_eq!(s["final_reason"], "contact_out_of_region");
    assert_eq!(s["safety_violations"], 1);
    planner.finish(T);
    assert_eq!(d.wait_clean(), Vec::<std::path::PathBuf>::new());
}

/// One planner per domain (issue 15.9): a second `fixel serve` on a domain
/// a planner already serves refuses to start (exit 2, naming the domain),
/// since both would answer every request; the first keeps serving.
#[test]
fn ipc_second_planner_on_a_domain_is_refused() {
    let d = Domain::new("twoplan");
    let sc = d.scenario("s.json", |_| {});
    let planner = Proc::planner(&d, &sc);
    let second = std::process::Command::new(fixel_tests::ipc::binary("fixel"))
        .arg("serve")
        .arg("--catalog")
        .arg(&sc)
        // stdin at EOF: were it not refused, it would stop at once
        .args(["--domain", &d.name, "--until-stdin-eof"])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains("already serving") && err.contains(&d.name),
        "{err}"
    );
    let (code, lines) = Proc::controller(&d, &sc, 500).finish(T);
    assert_eq!(code, Some(0), "{}", summary(&lines));
    let (pcode, _) = planner.finish(T);
    assert_eq!(pcode, Some(0));
    assert_eq!(d.wait_clean(), Vec::<std::path::PathBuf>::new());
}

/// Starts `fixel demo` on the bundled scenarios and waits until its first planner
/// and controller are up (the domain's shared memory exists).
fn start_demo(run_ms: u64) -> std::process::Child {
    let child = std::process::Command::new(fixel_tests::ipc::binary("fixel"))
        .args(["demo", "--json", "--run-ms", &run_ms.to_string()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while demo_files(child.id()).len() < 10 && t.elapsed() < T {
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// Sends a signal with the shell's `kill` (a builtin: no procps needed).
fn signal(pid: u32, sig: &str) {
    let ok = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("kill {sig} {pid}"))
        .status()
        .unwrap();
    assert!(ok.success());
}

/// `fixel demo` leaves nothing behind (issue 15.9): on SIGTERM or SIGINT it
/// stops its planner and controller and removes their files, exit 130; a
/// demo killed by SIGKILL runs no code, and the next demo removes its files.
#[test]
fn demo_leaves_nothing_when_interrupted_or_killed() {
    for sig in ["-TERM", "-INT"] {
        let mut demo = start_demo(20_000);
        let pid = demo.id();
        assert!(!demo_files(pid).is_empty(), "the demo did not start");
        signal(pid, sig);
        let t = Instant::now();
        let code = demo.wait().unwrap().code();
        assert_eq!(code, Some(130), "{sig}");
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "{sig}: {:?}",
            t.elapsed()
        );
        assert_eq!(demo_files(pid), Vec::<std::path::PathBuf>::new(), "{sig}");
    }
    let mut demo = start_demo(1000);
    let pid = demo.id();
    signal(pid, "-KILL");
    demo.wait().unwrap();
    // its planner leaves at the end of its stdin, its controller at the end
    // of its run (planner gone: safe state)
    std::thread::sleep(Duration::from_millis(2500));
    assert!(
        !demo_files(pid).is_empty(),
        "SIGKILL left nothing to clean?"
    );
    let next = std::process::Command::new(fixel_tests::ipc::binary("fixel"))
        .args(["demo", "--json", "--run-ms", "200"])
        .output()
        .unwrap();
    assert!(
        next.status.success(),
        "{}",
        String::from_utf8_lossy(&next.stderr)
    );
    assert_eq!(demo_files(pid), Vec::<std::path::PathBuf>::new());
}
