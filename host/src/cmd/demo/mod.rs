//! `fixel demo`: the planner and the simulated controller together on the
//! bundled scenarios (one per plan kind, and their faults), or on one.
//!
//! Each scenario runs in a fresh iceoryx2 domain: `fixel serve` on it,
//! then `fixel-firmware-sim` to the end of its run. The scenario's
//! `expect` (see `expect.rs`) says how the run must end; the demo prints
//! one line per scenario (`--json`: a list of summaries, one object for
//! `--scenario`) and fails when a run does not meet its expectation.

mod expect;

use crate::error::{CliError, input_err};
use expect::Expect;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Arguments of `fixel demo`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print the summaries as JSON (a list; one object with --scenario).
    #[arg(long)]
    pub json: bool,
    /// Run this scenario file instead of the bundled ones.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Run length in ms (default: each scenario's; a shorter run is not
    /// checked against the scenario's expectation).
    #[arg(long)]
    pub run_ms: Option<u64>,
    /// iceoryx2 domain to run in (default: a fresh one per scenario).
    #[arg(long)]
    pub domain: Option<String>,
    /// The controller binary (default: `fixel-firmware-sim` next to `fixel`, or $FIXEL_FIRMWARE_SIM).
    #[arg(long, value_name = "PATH")]
    pub firmware: Option<PathBuf>,
}

/// The bundled scenarios (in the order the demo runs them) and the part
/// files they read, as paths under `examples/`.
pub const BUNDLED: &[(&str, &str)] = &[
    (
        "scenarios/square-block.json",
        include_str!("../../../../examples/scenarios/square-block.json"),
    ),
    (
        "scenarios/square-block-contact-drifts-out.json",
        include_str!("../../../../examples/scenarios/square-block-contact-drifts-out.json"),
    ),
    (
        "scenarios/jaws-foam-block.json",
        include_str!("../../../../examples/scenarios/jaws-foam-block.json"),
    ),
    (
        "scenarios/jaws-squeeze-past-elastic-limit.json",
        include_str!("../../../../examples/scenarios/jaws-squeeze-past-elastic-limit.json"),
    ),
    (
        "scenarios/regions-ellipse.json",
        include_str!("../../../../examples/scenarios/regions-ellipse.json"),
    ),
    (
        "scenarios/regions-contact-drifts-out.json",
        include_str!("../../../../examples/scenarios/regions-contact-drifts-out.json"),
    ),
    (
        "scenarios/vgrip-star.json",
        include_str!("../../../../examples/scenarios/vgrip-star.json"),
    ),
    (
        "scenarios/vgrip-jaw-unseated.json",
        include_str!("../../../../examples/scenarios/vgrip-jaw-unseated.json"),
    ),
    (
        "scenarios/plan-slower-than-deadline.json",
        include_str!("../../../../examples/scenarios/plan-slower-than-deadline.json"),
    ),
    (
        "scenarios/fixture-box.json",
        include_str!("../../../../examples/scenarios/fixture-box.json"),
    ),
    (
        "scenarios/fixture-support-lost.json",
        include_str!("../../../../examples/scenarios/fixture-support-lost.json"),
    ),
    (
        "scenarios/sheet-bracket.json",
        include_str!("../../../../examples/scenarios/sheet-bracket.json"),
    ),
    (
        "scenarios/sheet-support-lost.json",
        include_str!("../../../../examples/scenarios/sheet-support-lost.json"),
    ),
    (
        "scenarios/planner-killed-while-planning.json",
        include_str!("../../../../examples/scenarios/planner-killed-while-planning.json"),
    ),
    (
        "parts/foam_block.json",
        include_str!("../../../../examples/parts/foam_block.json"),
    ),
    (
        "parts/ellipse.json",
        include_str!("../../../../examples/parts/ellipse.json"),
    ),
    (
        "parts/vgrip_star.toml",
        include_str!("../../../../examples/parts/vgrip_star.toml"),
    ),
    (
        "parts/plate_with_hole.json",
        include_str!("../../../../examples/parts/plate_with_hole.json"),
    ),
    (
        "parts/sheet_small_bracket.json",
        include_str!("../../../../examples/parts/sheet_small_bracket.json"),
    ),
    (
        "design/box.json",
        include_str!("../../../../examples/design/box.json"),
    ),
];

fn internal(e: impl std::fmt::Display) -> CliError {
    CliError::Internal(e.to_string())
}

/// Finds a sibling binary of the running `fixel` (both are built into the same target dir).
pub fn sibling_binary(name: &str) -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?;
    [dir.join(name), dir.parent()?.join(name)]
        .into_iter()
        .find(|p| p.is_file())
}

struct Reaper(Option<Child>);
impl Drop for Reaper {
    fn drop(&mut self) {
        if let Some(c) = self.0.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Set by SIGINT, SIGTERM or SIGHUP: the demo stops its controller and
/// planner and removes its files instead of dying with them left behind.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The files a demo makes: the bundled scenarios written out and its
/// fresh domains' shared memory. Dropped last in [`run`], so they go on
/// every path that runs code (done, failed, interrupted); a demo killed by
/// SIGKILL runs none, and the next demo removes what it left ([`remove_stale`]).
struct Leftovers {
    dir: Option<PathBuf>,
    /// The prefix of every fresh domain of the demo.
    domains: Option<String>,
}

impl Drop for Leftovers {
    fn drop(&mut self) {
        if let Some(p) = &self.dir {
            let _ = std::fs::remove_dir_all(p);
        }
        if let Some(d) = &self.domains {
            crate::service::clean_domain(d);
        }
    }
}

/// The directory of the bundled scenarios and the prefix of the fresh
/// domains of the demo with this process id.
fn demo_names(pid: u32) -> (PathBuf, String) {
    (
        std::env::temp_dir().join(format!("fixel-demo-{pid}")),
        format!("fixel_demo_{pid}_"),
    )
}

/// Removes what demos killed by SIGKILL left: the scenario directory and
/// domains of every demo whose process is gone (Linux: no `/proc/PID`;
/// elsewhere nothing is removed, as liveness is not known).
fn remove_stale() {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let names = |dir: &Path| -> Vec<String> {
        std::fs::read_dir(dir).map_or(vec![], |rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
    };
    let pid_after = |name: &str, prefix: &str, end: Option<char>| {
        let rest = name.strip_prefix(prefix)?;
        let digits = match end {
            Some(c) => &rest[..rest.find(c)?],
            None => rest,
        };
        digits.parse::<u32>().ok()
    };
    let mut pids: Vec<u32> = names(&std::env::temp_dir())
        .iter()
        .filter_map(|n| pid_after(n, "fixel-demo-", None))
        .chain(
            names(Path::new("/dev/shm"))
                .iter()
                .filter_map(|n| pid_after(n, "fixel_demo_", Some('_'))),
        )
        .collect();
    pids.sort_unstable();
    pids.dedup();
    for pid in pids {
        if !Path::new(&format!("/proc/{pid}")).exists() {
            let (dir, domains) = demo_names(pid);
            drop(Leftovers {
                dir: Some(dir),
                domains: Some(domains),
            });
        }
    }
}

/// Writes the bundled files under `dir`; returns the scenarios' paths.
fn write_bundled(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut scenarios = Vec::new();
    for (name, text) in BUNDLED {
        let p = dir.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(internal)?;
        }
        std::fs::write(&p, text).map_err(internal)?;
        if name.starts_with("scenarios/") {
            scenarios.push(p);
        }
    }
    Ok(scenarios)
}

/// A scenario as the demo reads it: its file, its JSON, its expectation.
struct Scenario {
    path: PathBuf,
    json: Value,
    expect: Expect,
    /// The plan kind of the part the controller asks for (none: not in the catalog).
    kind: Option<&'static str>,
}

/// Reads and checks a scenario before anything runs: what the planner
/// would refuse is bad input (exit 2), as is a broken `expect`.
fn read_scenario(path: &Path) -> Result<Scenario, CliError> {
    let parts = crate::io::load_catalog(path)?;
    let place = path.display().to_string();
    let json: Value = crate::io::load(path)?;
    let expect = Expect::of(&json).map_err(|e| input_err(format!("{place}: {e}")))?;
    let id = json["part"]["id"].as_u64();
    let kind = parts
        .iter()
        .find(|p| Some(u64::from(p.id)) == id)
        .map(|p| p.planned.kind());
    Ok(Scenario {
        path: path.to_path_buf(),
        json,
        expect,
        kind,
    })
}

/// Runs `fixel demo`.
pub fn run(args: &Args) -> Result<(), CliError> {
    remove_stale();
    // Only the first handler of a process is taken (a library caller may
    // have its own); without one a signal kills the demo as before.
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    let (dir, fresh) = demo_names(std::process::id());
    let mut files = Leftovers {
        dir: None,
        domains: args.domain.is_none().then(|| fresh.clone()),
    };
    let paths = match &args.scenario {
        Some(p) => vec![p.clone()],
        None => {
            files.dir = Some(dir.clone());
            write_bundled(&dir)?
        }
    };
    let scenarios = paths
        .iter()
        .map(|p| read_scenario(p))
        .collect::<Result<Vec<_>, _>>()?;
    let mut rows = Vec::new();
    for (k, sc) in scenarios.iter().enumerate() {
        let domain = args.domain.clone().unwrap_or(format!("{fresh}{k}_"));
        let row = match run_one(args, sc, &domain) {
            // A signal to the whole process group (Ctrl-C) stops the children
            // too, and what fails next is their doing.
            Err(e) if INTERRUPTED.load(Ordering::SeqCst) => {
                return Err(CliError::Interrupted(format!(
                    "the demo stopped and removed its files ({e})"
                )));
            }
            r => r?,
        };
        if !args.json {
            print_line(&line(&row))?;
        }
        rows.push(row);
    }
    if args.json {
        let out = match (args.scenario.is_some(), rows.first()) {
            (true, Some(r)) => r.clone(),
            _ => Value::Array(rows.clone()),
        };
        print_line(&out.to_string())?;
    }
    verdict(&rows)
}

fn print_line(s: &str) -> Result<(), CliError> {
    let mut o = std::io::stdout().lock();
    writeln!(o, "{s}").and_then(|_| o.flush()).map_err(internal)
}

/// Fails when a run did not meet its scenario's expectation.
fn verdict(rows: &[Value]) -> Result<(), CliError> {
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| r["expected"] == false)
        .map(|r| {
            format!(
                "{}: {}",
                r["scenario"].as_str().unwrap_or("?"),
                r["mismatch"].as_str().unwrap_or("?")
            )
        })
        .collect();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(internal(format!("not as expected: {}", failed.join("; "))))
    }
}

/// One scenario's line: name, plan kind and time, how it ended, whether as expected.
fn line(r: &Value) -> String {
    let verdict = match &r["expected"] {
        Value::Bool(true) => "as expected".to_string(),
        Value::Bool(false) => format!("NOT as expected: {}", r["mismatch"].as_str().unwrap_or("?")),
        _ => "not checked (shorter run than the scenario's)".to_string(),
    };
    let reasons: Vec<&str> = r["safe_reasons"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let safe = if reasons.is_empty() {
        String::new()
    } else {
        format!(" (safe: {})", reasons.join(", "))
    };
    format!(
        "{:<34} {:<8} plan {:>6} ms  ended {}{safe}, {} violation(s), rtt p99 {} us: {verdict}",
        r["scenario"].as_str().unwrap_or("?"),
        r["plan_kind"].as_str().unwrap_or("-"),
        r["plan_ms"]
            .as_u64()
            .map_or("-".to_string(), |t| t.to_string()),
        r["final_state"].as_str().unwrap_or("?"),
        r["safety_violations"],
        r["rtt_us"]["p99"],
    )
}

/// Starts the planner on `scenario` and waits for its ready line.
fn start_planner(
    scenario: &Path,
    domain: &str,
) -> Result<(Reaper, BufReader<std::process::ChildStdout>), CliError> {
    let me = std::env::current_exe().map_err(internal)?;
    let mut planner = Reaper(Some(
        Command::new(&me)
            .arg("serve")
            .arg("--catalog")
            .arg(scenario)
            .args(["--domain", domain, "--until-stdin-eof"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| internal(format!("cannot start the planner: {e}")))?,
    ));
    let p = planner.0.as_mut().ok_or_else(|| internal("planner"))?;
    let mut out = BufReader::new(p.stdout.take().ok_or_else(|| internal("planner stdout"))?);
    let mut line = String::new();
    let t0 = Instant::now();
    loop {
        line.clear();
        if out.read_line(&mut line).map_err(internal)? == 0 {
            return Err(internal("the planner exited before it was ready"));
        }
        if line.contains("\"ready\"") {
            return Ok((planner, out));
        }
        if t0.elapsed() > Duration::from_secs(10) {
            return Err(internal("the planner did not get ready in 10 s"));
        }
    }
}

/// Stops the planner (end of its stdin) and returns its counters (null
/// for a planner the scenario killed).
fn stop_planner(
    mut planner: Reaper,
    mut out: BufReader<std::process::ChildStdout>,
) -> Result<Value, CliError> {
    let Some(mut c) = planner.0.take() else {
        return Ok(Value::Null);
    };
    drop(c.stdin.take());
    let mut stats = Value::Null;
    let mut rest = String::new();
    while out.read_line(&mut rest).map_err(internal)? > 0 {
        if let Ok(v) = serde_json::from_str::<Value>(rest.trim())
            && let Some(s) = v.get("planner")
        {
            stats = s.clone();
        }
        rest.clear();
    }
    let _ = c.wait();
    Ok(stats)
}

/// Runs one scenario: planner, controller to its end (the planner killed
/// at the scenario's `kill_planner_at_ms`), and the row of its summary.
fn run_one(args: &Args, sc: &Scenario, domain: &str) -> Result<Value, CliError> {
    let firmware = args
        .firmware
        .clone()
        .or_else(|| std::env::var_os("FIXEL_FIRMWARE_SIM").map(PathBuf::from))
        .or_else(|| sibling_binary("fixel-firmware-sim"))
        .ok_or_else(|| {
            internal("cannot find the fixel-firmware-sim binary next to fixel (build the workspace: cargo build --workspace) or pass --firmware")
        })?;
    let (mut planner, planner_out) = start_planner(&sc.path, domain)?;
    let mut cmd = Command::new(&firmware);
    cmd.arg(&sc.path).args(["--domain", domain]);
    if let Some(ms) = args.run_ms {
        cmd.args(["--run-ms", &ms.to_string()]);
    }
    let own_ms = sc
        .json
        .get("run_ms")
        .and_then(Value::as_u64)
        .unwrap_or(2000);
    let run_ms = args.run_ms.unwrap_or(own_ms);
    let kill_at = sc
        .json
        .get("kill_planner_at_ms")
        .and_then(Value::as_u64)
        .map(Duration::from_millis);
    let fw = run_controller(cmd, &firmware, controller_deadline(run_ms), |t| {
        if kill_at.is_some_and(|k| t >= k) {
            drop(planner.0.take()); // the Reaper kills and reaps it
        }
    })?;
    let planner_stats = stop_planner(planner, planner_out)?;
    let text = String::from_utf8_lossy(&fw.stdout);
    let mut summary = None;
    let mut events = Vec::new();
    for l in text.lines() {
        if let Ok(v) = serde_json::from_str::<Value>(l) {
            match v.get("summary") {
                Some(s) => summary = Some(s.clone()),
                None => events.push(v),
            }
        }
    }
    let code = fw.status.code();
    let s = summary.ok_or_else(|| {
        internal(format!(
            "the controller printed no summary (exit code {code:?})"
        ))
    })?;
    if !matches!(code, Some(0) | Some(3)) {
        return Err(internal(format!(
            "the controller failed (exit code {code:?})"
        )));
    }
    let checked = (run_ms >= own_ms).then(|| sc.expect.check(&s, &events));
    let mut r = row(&s, events, planner_stats, code, &sc.expect, checked);
    r["plan_kind"] = json!(sc.kind);
    Ok(r)
}

/// The JSON row of one run: CLI.md's summary fields, the plan kind and
/// time, and the check against the expectation (`expected`: null when
/// the run was too short to check).
fn row(
    s: &Value,
    events: Vec<Value>,
    planner: Value,
    code: Option<i32>,
    expect: &Expect,
    checked: Option<Result<(), String>>,
) -> Value {
    let get = |k: &str| s.get(k).cloned().unwrap_or(Value::Null);
    let (expected, mismatch) = match checked {
        None => (Value::Null, Value::Null),
        Some(Ok(())) => (Value::Bool(true), Value::Null),
        Some(Err(m)) => (Value::Bool(false), Value::String(m)),
    };
    json!({
        "scenario": get("scenario"),
        "plan_kind": get("plan_kind"),
        "plan_ms": get("plan_ms"),
        "ticks": get("ticks"),
        "deadline_misses": get("deadline_misses"),
        "tick_overruns": get("tick_overruns"),
        "worst_margin": get("worst_margin"),
        "states": get("states"),
        "rtt_us": get("rtt_us"),
        "safety_violations": get("safety_violations"),
        "final_state": get("final_state"),
        "final_reason": get("final_reason"),
        "safe_reasons": get("safe_reasons"),
        "pending_answers": get("pending_answers"),
        "expectation": expect.describe(),
        "expected": expected,
        "mismatch": mismatch,
        "tick_cost_us": get("tick_cost_us"),
        "allocations_in_hold_ticks": get("allocations_in_hold_ticks"),
        "allocations_by_part": get("allocations_by_part"),
        "transitions": events,
        "planner": planner,
        "controller_exit_code": code,
    })
}

/// How long the controller may take: twice its run plus 10 s for start-up
/// and the link; past it the demo stops it and says so.
fn controller_deadline(run_ms: u64) -> Duration {
    Duration::from_millis(run_ms.saturating_mul(2)).saturating_add(Duration::from_secs(10))
}

/// Runs the controller to its end, or stops it at `deadline` (a hung
/// controller must not hang the demo), calling `meanwhile` with the time
/// since its start every 10 ms: its output, or an internal error.
fn run_controller(
    mut cmd: Command,
    firmware: &std::path::Path,
    deadline: Duration,
    mut meanwhile: impl FnMut(Duration),
) -> Result<std::process::Output, CliError> {
    let child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| internal(format!("cannot run {}: {e}", firmware.display())))?;
    let mut fw = Reaper(Some(child));
    // Read its output as it comes, so that a full pipe cannot stall it.
    let mut out =
        fw.0.as_mut()
            .and_then(|c| c.stdout.take())
            .ok_or_else(|| internal("controller stdout"))?;
    let reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut out, &mut v);
        v
    });
    let t0 = Instant::now();
    let status = loop {
        let c = fw.0.as_mut().ok_or_else(|| internal("controller"))?;
        if let Some(status) = c.try_wait().map_err(internal)? {
            fw.0 = None;
            break status;
        }
        if INTERRUPTED.load(Ordering::SeqCst) {
            return Err(CliError::Interrupted(
                "the controller and the planner were stopped and the demo's files removed".into(),
            ));
        }
        meanwhile(t0.elapsed());
        if t0.elapsed() > deadline {
            return Err(internal(format!(
                "the controller did not finish in {:.0} s (stopped)",
                deadline.as_secs_f64()
            )));
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let stdout = reader
        .join()
        .map_err(|_| internal("reading the controller's output"))?;
    Ok(std::process::Output {
        status,
        stdout,
        stderr: Vec::new(),
    })
}
