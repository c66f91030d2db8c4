//! `fixel demo`: the planner and the simulated controller together on a bundled scenario.

use crate::error::CliError;
use crate::service::BUNDLED_SCENARIO;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Arguments of `fixel demo`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Another scenario file instead of the bundled one.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Run length in ms (default: the scenario's).
    #[arg(long)]
    pub run_ms: Option<u64>,
    /// iceoryx2 domain to run in (default: a fresh one per run).
    #[arg(long)]
    pub domain: Option<String>,
    /// The controller binary (default: `fixel-firmware-sim` next to `fixel`, or $FIXEL_FIRMWARE_SIM).
    #[arg(long, value_name = "PATH")]
    pub firmware: Option<PathBuf>,
}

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

/// The files a demo makes: the bundled scenario written out and its fresh
/// domain's shared memory. Dropped last in [`run`], so they go on every path
/// that runs code (done, failed, interrupted); a demo killed by SIGKILL
/// runs none, and the next demo removes what it left ([`remove_stale`]).
struct Leftovers {
    scenario: Option<PathBuf>,
    domain: Option<String>,
}

impl Drop for Leftovers {
    fn drop(&mut self) {
        if let Some(p) = &self.scenario {
            let _ = std::fs::remove_file(p);
        }
        if let Some(d) = &self.domain {
            crate::service::clean_domain(d);
        }
    }
}

/// The bundled scenario's file and the fresh domain of the demo with this
/// process id.
fn demo_names(pid: u32) -> (PathBuf, String) {
    (
        std::env::temp_dir().join(format!("fixel-demo-{pid}.json")),
        format!("fixel_demo_{pid}_"),
    )
}

/// Removes what demos killed by SIGKILL left: the scenario file and domain
/// of every demo whose process is gone (Linux: no `/proc/PID`; elsewhere
/// nothing is removed, as liveness is not known).
fn remove_stale() {
    if !std::path::Path::new("/proc/self").exists() {
        return;
    }
    let names = |dir: &std::path::Path| -> Vec<String> {
        std::fs::read_dir(dir).map_or(vec![], |rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
    };
    let pid_after = |name: &str, prefix: &str, end: char| {
        let rest = name.strip_prefix(prefix)?;
        rest[..rest.find(end)?].parse::<u32>().ok()
    };
    let mut pids: Vec<u32> = names(&std::env::temp_dir())
        .iter()
        .filter_map(|n| pid_after(n, "fixel-demo-", '.'))
        .chain(
            names(std::path::Path::new("/dev/shm"))
                .iter()
                .filter_map(|n| pid_after(n, "fixel_demo_", '_')),
        )
        .collect();
    pids.sort_unstable();
    pids.dedup();
    for pid in pids {
        if !std::path::Path::new(&format!("/proc/{pid}")).exists() {
            let (scenario, domain) = demo_names(pid);
            drop(Leftovers {
                scenario: Some(scenario),
                domain: Some(domain),
            });
        }
    }
}

/// Runs `fixel demo`.
pub fn run(args: &Args) -> Result<(), CliError> {
    remove_stale();
    // Only the first handler of a process is taken (a library caller may
    // have its own); without one a signal kills the demo as before.
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    let (bundled, fresh) = demo_names(std::process::id());
    let mut files = Leftovers {
        scenario: None,
        domain: args.domain.is_none().then(|| fresh.clone()),
    };
    let scenario_path = match &args.scenario {
        Some(p) => p.clone(),
        None => {
            files.scenario = Some(bundled.clone());
            std::fs::write(&bundled, BUNDLED_SCENARIO).map_err(internal)?;
            bundled
        }
    };
    let domain = args.domain.clone().unwrap_or(fresh);
    match run_with(args, &scenario_path, &domain) {
        // A signal to the whole process group (Ctrl-C) stops the children
        // too, and what fails next is their doing.
        Err(e) if INTERRUPTED.load(Ordering::SeqCst) => Err(CliError::Interrupted(format!(
            "the demo stopped and removed its files ({e})"
        ))),
        r => r,
    }
}

fn run_with(args: &Args, scenario: &PathBuf, domain: &str) -> Result<(), CliError> {
    // A scenario the planner would refuse is bad input here too (exit 2),
    // not a planner that "exited before it was ready".
    crate::io::load_catalog(scenario)?;
    let firmware = args
        .firmware
        .clone()
        .or_else(|| std::env::var_os("FIXEL_FIRMWARE_SIM").map(PathBuf::from))
        .or_else(|| sibling_binary("fixel-firmware-sim"))
        .ok_or_else(|| {
            internal("cannot find the fixel-firmware-sim binary next to fixel (build the workspace: cargo build --workspace) or pass --firmware")
        })?;
    let me = std::env::current_exe().map_err(internal)?;

    // The planner: wait for its ready line.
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
    let mut planner_out =
        BufReader::new(p.stdout.take().ok_or_else(|| internal("planner stdout"))?);
    let mut line = String::new();
    let t0 = Instant::now();
    loop {
        line.clear();
        let n = planner_out.read_line(&mut line).map_err(internal)?;
        if n == 0 {
            return Err(internal("the planner exited before it was ready"));
        }
        if line.contains("\"ready\"") {
            break;
        }
        if t0.elapsed() > Duration::from_secs(10) {
            return Err(internal("the planner did not get ready in 10 s"));
        }
    }

    // The controller: run it to the end, keep its summary.
    let mut cmd = Command::new(&firmware);
    cmd.arg(scenario).args(["--domain", domain]);
    if let Some(ms) = args.run_ms {
        cmd.args(["--run-ms", &ms.to_string()]);
    }
    let run_ms = args.run_ms.unwrap_or_else(|| scenario_run_ms(scenario));
    let fw = run_controller(cmd, &firmware, controller_deadline(run_ms))?;
    let text = String::from_utf8_lossy(&fw.stdout);
    let mut summary: Option<Value> = None;
    let mut events = Vec::new();
    for l in text.lines() {
        if let Ok(v) = serde_json::from_str::<Value>(l) {
            if let Some(s) = v.get("summary") {
                summary = Some(s.clone());
            } else {
                events.push(v);
            }
        }
    }

    // Stop the planner (end of its stdin), keep its counters.
    if let Some(mut c) = planner.0.take() {
        drop(c.stdin.take());
        let mut planner_stats = Value::Null;
        let mut rest = String::new();
        while planner_out.read_line(&mut rest).map_err(internal)? > 0 {
            if let Ok(v) = serde_json::from_str::<Value>(rest.trim())
                && let Some(s) = v.get("planner")
            {
                planner_stats = s.clone();
            }
            rest.clear();
        }
        let _ = c.wait();
        return report(args, summary, events, planner_stats, fw.status.code());
    }
    Err(internal("planner vanished"))
}

/// How long the controller may take: twice its run plus 10 s for start-up
/// and the link; past it the demo stops it and says so.
fn controller_deadline(run_ms: u64) -> Duration {
    Duration::from_millis(run_ms.saturating_mul(2)).saturating_add(Duration::from_secs(10))
}

/// The scenario's `run_ms` (the controller's default when it does
/// not say: the firmware itself checks the field).
fn scenario_run_ms(scenario: &PathBuf) -> u64 {
    std::fs::read_to_string(scenario)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .and_then(|v| v.get("run_ms").and_then(Value::as_u64))
        .unwrap_or(2000)
}

/// Runs the controller to its end, or stops it at `deadline` (a hung
/// controller must not hang the demo): its output, or an internal error.
fn run_controller(
    mut cmd: Command,
    firmware: &std::path::Path,
    deadline: Duration,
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

fn report(
    args: &Args,
    summary: Option<Value>,
    events: Vec<Value>,
    planner: Value,
    code: Option<i32>,
) -> Result<(), CliError> {
    let s = summary.ok_or_else(|| {
        internal(format!(
            "the controller printed no summary (exit code {code:?})"
        ))
    })?;
    let get = |k: &str| s.get(k).cloned().unwrap_or(Value::Null);
    let out = json!({
        "scenario": get("scenario"),
        "ticks": get("ticks"),
        "deadline_misses": get("deadline_misses"),
        "tick_overruns": get("tick_overruns"),
        "worst_margin": get("worst_margin"),
        "states": get("states"),
        "rtt_us": get("rtt_us"),
        "safety_violations": get("safety_violations"),
        "final_state": get("final_state"),
        "tick_cost_us": get("tick_cost_us"),
        "allocations_in_hold_ticks": get("allocations_in_hold_ticks"),
        "allocations_by_part": get("allocations_by_part"),
        "transitions": events,
        "planner": planner,
        "controller_exit_code": code,
    });
    let stdout = std::io::stdout();
    let mut o = stdout.lock();
    let io = |e: std::io::Error| internal(e);
    if args.json {
        writeln!(o, "{out}").map_err(io)?;
    } else {
        writeln!(o, "fixel demo: {}", out["scenario"].as_str().unwrap_or("?")).map_err(io)?;
        writeln!(
            o,
            "  ticks {} (overruns {}), planner deadline misses {}, safety violations {}",
            out["ticks"], out["tick_overruns"], out["deadline_misses"], out["safety_violations"]
        )
        .map_err(io)?;
        writeln!(o, "  worst margin while holding {}", out["worst_margin"]).map_err(io)?;
        if let Some(st) = out["states"].as_object() {
            let parts: Vec<String> = st.iter().map(|(k, v)| format!("{k} {v} s")).collect();
            writeln!(o, "  time in states: {}", parts.join(", ")).map_err(io)?;
        }
        writeln!(
            o,
            "  round trip to the planner: p50 {} us, p99 {} us",
            out["rtt_us"]["p50"], out["rtt_us"]["p99"]
        )
        .map_err(io)?;
        writeln!(
            o,
            "  planner: {} requests, {} plans ({} cached), {} telemetry messages, {} lost",
            out["planner"]["requests"],
            out["planner"]["plans"],
            out["planner"]["cache_hits"],
            out["planner"]["telemetry"],
            out["planner"]["telemetry_dropped"]
        )
        .map_err(io)?;
        writeln!(o, "  final state: {}", out["final_state"]).map_err(io)?;
    }
    match code {
        Some(0) => Ok(()),
        Some(3) => Err(internal("the controller reported a safety violation")),
        c => Err(internal(format!("the controller failed (exit code {c:?})"))),
    }
}
