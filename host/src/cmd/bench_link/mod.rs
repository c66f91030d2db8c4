//! `fixel bench-link` (hidden): benchmarks of the controller link, all in one
//! run so that their ratios hold under whatever load the machine has.
//!
//! * **bare round trips**: the link's own cost, with no fixel work — an
//!   iceoryx2 request/response echo (`bare`; also over a pair of
//!   publish/subscribe services, for comparison) and a UDP loopback echo
//!   (`udp`) of the same request frame, plus the floor of iceoryx2's own
//!   work per round trip (client and server in one thread, no waiting);
//! * **cached-plan round trips**: a plan request answered from the cache by
//!   the planner, over iceoryx2 to a `fixel serve` process, and over UDP
//!   loopback to a process that answers with the same [`Planner`] code;
//! * **in-process costs** of the fixel work on top of the link (the planner's
//!   `handle` of a cached request, decoding the plan), and of the clock read
//!   and spin hint the measurement and the waits use;
//! * optionally telemetry at 1 kHz for `--telemetry-secs` seconds, counting
//!   what the planner received and lost.
//!
//! Every round trip is measured with each waiting strategy ([`Wait`]) that
//! applies to its transport, both ends waiting the same way: `yield`
//! (`sched_yield` after every empty poll; what `fixel serve` and
//! `fixel-firmware-sim` use), `spin:N` (`--spin` empty polls with a spin hint
//! between them, then yield), `event` (iceoryx2 only: Notifier → Listener /
//! WaitSet, which in iceoryx2 0.10 wakes through a unix datagram socket) and
//! `block` (UDP only: blocking `recv`).
//!
//! **The baseline of the ratio.** UDP is measured both the conventional way
//! (`block`: blocking `recv` on both ends, as netperf's `UDP_RR` does) and
//! polled like the iceoryx2 ends (`yield`, `spin:N`: a non-blocking socket
//! polled with the same backoff). `ratios` gives every UDP variant over every
//! iceoryx2 variant; `headline` divides the *fastest* UDP variant's
//! percentile by the iceoryx2 link as `fixel serve` runs it (`yield`), so
//! that the claimed speed-up is never taken against a UDP handicapped by a
//! waiting strategy it would not use.

mod bare;
mod planning;
mod udp;
mod wait;

pub use wait::Wait;

use crate::error::CliError;
use crate::io::load_catalog;
use crate::service::BUNDLED_SCENARIO;
use crate::service::{Planner, Poll, domain_config};
use fixel_core::wire::{
    self, Checks, Frame, MAX_FRAME, Message, Request, SafeReason, State, Telemetry,
};
use iceoryx2::prelude::*;
use serde_json::{Map, Value, json};
use std::hint::black_box;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

/// Arguments of `fixel bench-link`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Round trips measured per variant.
    #[arg(long, default_value_t = 20_000)]
    pub requests: usize,
    /// Seconds of 1 kHz telemetry to send (0: skip).
    #[arg(long, default_value_t = 0)]
    pub telemetry_secs: u64,
    /// Empty polls of the `spin:N` variants before they fall back to yielding.
    #[arg(long, default_value_t = 100)]
    pub spin: u32,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Instead: cached-plan round trips while the planner computes a deform
    /// plan on a ~10,000-node part, against none in progress, alternated.
    #[arg(long)]
    pub while_planning: bool,
    /// --while-planning: rounds of (no plan, plan in progress).
    #[arg(long, default_value_t = 5)]
    pub rounds: usize,
    /// --while-planning: element size of the foam block (0.16 mm: ~9,500 nodes).
    #[arg(long, default_value_t = 0.16)]
    pub element_size: f64,
    /// Internal: run the UDP answering process, waiting this way.
    #[arg(long, hide = true)]
    pub udp_server: Option<Wait>,
    /// Internal: the UDP answering process echoes instead of planning.
    #[arg(long, hide = true)]
    pub echo: bool,
    /// Internal: run the bare iceoryx2 echo server, waiting this way.
    #[arg(long, hide = true)]
    pub bare_server: Option<Wait>,
    /// Internal: the bare echo server uses a publish/subscribe pair.
    #[arg(long, hide = true)]
    pub pair: bool,
    /// Internal: the iceoryx2 domain of the bare echo server.
    #[arg(long, hide = true)]
    pub domain: Option<String>,
}

fn internal(e: impl std::fmt::Debug) -> CliError {
    CliError::Internal(format!("{e:?}"))
}

/// Prints a server's `{"event": "ready", ...}` line (with `extra`'s fields).
fn ready(extra: Value) -> Result<(), CliError> {
    let mut v = json!({"event": "ready"});
    if let (Some(o), Value::Object(e)) = (v.as_object_mut(), extra) {
        o.extend(e);
    }
    super::emit(true, &v, String::new)
}

fn percentiles(v: &mut [f64]) -> Value {
    v.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| {
        let i = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
        (v[i] * 100.0).round() / 100.0
    };
    json!({"p50": q(0.5), "p90": q(0.9), "p99": q(0.99), "p999": q(0.999), "max": q(1.0), "n": v.len()})
}

/// Times `n` round trips after `warm` untimed ones. `once` performs one and
/// returns when its answer arrived (checks on the answer come after that).
fn measure(
    n: usize,
    warm: usize,
    mut once: impl FnMut() -> Result<Instant, CliError>,
) -> Result<Vec<f64>, CliError> {
    let mut v = Vec::with_capacity(n);
    for i in 0..n + warm {
        let t0 = Instant::now();
        let at = once()?;
        if i >= warm {
            v.push(at.duration_since(t0).as_secs_f64() * 1e6);
        }
    }
    Ok(v)
}

/// A server process of the benchmark: killed if dropped while running.
struct Peer {
    child: Child,
    out: BufReader<ChildStdout>,
    ready: Value,
}

impl Peer {
    /// Spawns `cmd` and waits for its ready line.
    fn spawn(mut cmd: Command) -> Result<Peer, CliError> {
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .map_err(internal)?;
        let out = child.stdout.take().ok_or_else(|| internal("stdout"))?;
        let mut peer = Peer {
            child,
            out: BufReader::new(out),
            ready: Value::Null,
        };
        let mut line = String::new();
        loop {
            line.clear();
            if peer.out.read_line(&mut line).map_err(internal)? == 0 {
                return Err(internal("server exited before ready"));
            }
            if let Ok(v) = serde_json::from_str::<Value>(line.trim())
                && v["event"] == "ready"
            {
                peer.ready = v;
                return Ok(peer);
            }
        }
    }

    /// Closes its standard input and returns its JSON lines until it exits.
    fn finish(mut self) -> Result<Vec<Value>, CliError> {
        drop(self.child.stdin.take());
        let mut lines = Vec::new();
        let mut line = String::new();
        while self.out.read_line(&mut line).map_err(internal)? > 0 {
            if let Ok(v) = serde_json::from_str::<Value>(line.trim()) {
                lines.push(v);
            }
            line.clear();
        }
        let _ = self.child.wait();
        Ok(lines)
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The bundled scenario in a temporary file (removed on drop).
struct ScenarioFile(PathBuf);

impl ScenarioFile {
    fn new(tag: &str) -> Result<Self, CliError> {
        let p = std::env::temp_dir().join(format!("fixel-bench-{tag}-{}.json", std::process::id()));
        std::fs::write(&p, BUNDLED_SCENARIO).map_err(internal)?;
        Ok(ScenarioFile(p))
    }
}

impl Drop for ScenarioFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn bundled_planner() -> Result<Planner, CliError> {
    Ok(Planner::new(load_catalog(&ScenarioFile::new("udp")?.0)?))
}

/// Runs `fixel bench-link`.
pub fn run(args: &Args) -> Result<(), CliError> {
    set_log_level_from_env_or(LogLevel::Error);
    if let Some(w) = args.bare_server {
        let d = args.domain.as_deref().ok_or_else(|| internal("--domain"))?;
        return match (args.pair, w) {
            (true, Wait::Poll(p)) => bare::serve_pair(d, p),
            (true, _) => Err(internal("the pair polls")),
            (false, _) => bare::serve(d, w),
        };
    }
    if let Some(w) = args.udp_server {
        let planner = if args.echo {
            None
        } else {
            Some(bundled_planner()?)
        };
        return udp::serve(planner, w);
    }
    let domain = format!("fixel_bench_{}_", std::process::id());
    if args.while_planning {
        if !(args.element_size.is_finite() && args.element_size > 0.0) {
            return Err(crate::error::input_err(
                "--element-size: must be a positive number of mm",
            ));
        }
        let n = args.requests.max(10) / args.rounds.max(1);
        let out = planning::while_planning(&domain, args.rounds.max(1), n, args.element_size);
        crate::service::remove_domain_files(&domain);
        let mut out = out?;
        out["load_average"] = loadavg();
        let pretty = serde_json::to_string_pretty(&out).map_err(internal)?;
        return super::emit(args.json, &out, || pretty + "\n");
    }
    let scenario = ScenarioFile::new("serve")?;
    let r = bench(args, &domain, &scenario.0);
    crate::service::remove_domain_files(&domain);
    r
}

fn loadavg() -> Value {
    std::fs::read_to_string("/proc/loadavg").map_or(Value::Null, |s| {
        json!(s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
    })
}

fn expect_plan(bytes: &[u8]) -> Result<(), CliError> {
    match wire::decode(bytes) {
        Ok(Frame {
            msg: Message::Plan(_),
            ..
        }) => Ok(()),
        other => Err(internal(format!("unexpected answer {other:?}"))),
    }
}

fn me() -> Result<Command, CliError> {
    Ok(Command::new(std::env::current_exe().map_err(internal)?))
}

/// Round trips over UDP loopback to a process answering by `wait`
/// (echoing, or with the planner), each answer checked by `check`.
fn udp_variant(
    wait: Wait,
    echo: bool,
    req: &[u8],
    (n, warm): (usize, usize),
    check: impl Fn(&[u8]) -> Result<(), CliError>,
) -> Result<Value, CliError> {
    let mut cmd = me()?;
    cmd.args(["bench-link", "--udp-server", &wait.to_string()]);
    if echo {
        cmd.arg("--echo");
    }
    let peer = Peer::spawn(cmd)?;
    let port = peer.ready["port"]
        .as_u64()
        .ok_or_else(|| internal("udp port"))? as u16;
    let mut c = udp::Client::connect(port, wait)?;
    let mut v = measure(n, warm, || {
        let a = c.round_trip(req)?;
        let at = Instant::now();
        check(a)?;
        Ok(at)
    })?;
    c.stop();
    peer.finish()?;
    Ok(percentiles(&mut v))
}

/// Round-trip percentiles per wait mode over one transport.
struct Trips {
    ipc: Map<String, Value>,
    pair: Map<String, Value>,
    udp: Map<String, Value>,
}

/// Bare round trips: the link alone (iceoryx2 request-response, a
/// publish-subscribe pair, UDP loopback), each against a spawned echo server.
fn bare_round_trips(
    domain: &str,
    req: &[u8],
    nw: (usize, usize),
    polls: &[Wait; 2],
) -> Result<Trips, CliError> {
    let mut bare_ipc = Map::new();
    for w in polls.iter().chain(&[Wait::Event]) {
        let mut cmd = me()?;
        cmd.args([
            "bench-link",
            "--bare-server",
            &w.to_string(),
            "--domain",
            domain,
        ]);
        let peer = Peer::spawn(cmd)?;
        let c = bare::Client::connect(domain, *w)?;
        let mut v = measure(nw.0, nw.1, || c.round_trip(req))?;
        drop(c);
        peer.finish()?;
        bare_ipc.insert(w.to_string(), percentiles(&mut v));
    }
    let mut bare_pair = Map::new();
    for w in polls {
        let Wait::Poll(p) = *w else { continue };
        let mut cmd = me()?;
        cmd.args([
            "bench-link",
            "--pair",
            "--bare-server",
            &w.to_string(),
            "--domain",
            domain,
        ]);
        let peer = Peer::spawn(cmd)?;
        let c = bare::PairClient::connect(domain, p)?;
        let mut v = measure(nw.0, nw.1, || c.round_trip(req))?;
        drop(c);
        peer.finish()?;
        bare_pair.insert(w.to_string(), percentiles(&mut v));
    }
    let echoed = |a: &[u8]| {
        if a == req {
            Ok(())
        } else {
            Err(internal("bad UDP echo"))
        }
    };
    let mut bare_udp = Map::new();
    for w in [Wait::Block].iter().chain(polls) {
        bare_udp.insert(w.to_string(), udp_variant(*w, true, req, nw, echoed)?);
    }

    Ok(Trips {
        ipc: bare_ipc,
        pair: bare_pair,
        udp: bare_udp,
    })
}

/// Cached-plan round trips through a spawned planner, with its telemetry
/// count and statistics.
struct PlanTrips {
    ipc: Map<String, Value>,
    udp: Map<String, Value>,
    planner_stats: Map<String, Value>,
    telemetry: Value,
}

/// A node of the benchmark in `domain` and the plan service opened on it.
fn plan_service(domain: &str) -> Result<(Node<ipc::Service>, fixel_link::PlanService), CliError> {
    let config = domain_config(Some(domain))?;
    let node = NodeBuilder::new()
        .config(&config)
        .create::<ipc::Service>()
        .map_err(internal)?;
    let service = fixel_link::open_plan_service(&node).map_err(internal)?;
    Ok((node, service))
}

/// Cached-plan round trips: the link plus the planner (`fixel serve` on
/// `scenario`), over iceoryx2 and UDP loopback.
fn plan_round_trips(
    args: &Args,
    domain: &str,
    scenario: &Path,
    req: &[u8],
    nw: (usize, usize),
    polls: &[Wait; 2],
) -> Result<PlanTrips, CliError> {
    let (node, service) = plan_service(domain)?;
    let mut plan_ipc = Map::new();
    let mut planner_stats = Map::new();
    let mut telemetry = Value::Null;
    for w in polls {
        let Wait::Poll(p) = *w else { continue };
        let mut cmd = me()?;
        cmd.arg("serve").arg("--catalog").arg(scenario).args([
            "--domain",
            domain,
            "--until-stdin-eof",
            "--poll",
            &p.to_string(),
        ]);
        let peer = Peer::spawn(cmd)?;
        let client = fixel_link::frame_client(&service).map_err(internal)?;
        let mut v = measure(nw.0, nw.1, || {
            let pending = client
                .loan_slice_uninit(req.len())
                .map_err(internal)?
                .write_from_slice(req)
                .send()
                .map_err(internal)?;
            let resp = wait::poll_until(p, || pending.receive())
                .map_err(internal)?
                .ok_or_else(|| internal("no answer from the planner in 5 s"))?;
            let at = Instant::now();
            expect_plan(resp.payload())?;
            Ok(at)
        })?;
        drop(client);
        plan_ipc.insert(w.to_string(), percentiles(&mut v));
        let sent = if p == Poll::Yield && args.telemetry_secs > 0 {
            Some(publish_telemetry(&node, args.telemetry_secs)?)
        } else {
            None
        };
        let lines = peer.finish()?;
        let stats = lines
            .iter()
            .find_map(|v| v.get("planner").cloned())
            .unwrap_or(Value::Null);
        if let Some(mut t) = sent {
            let got = stats["telemetry"].as_u64().unwrap_or(0);
            let sent_n = t["sent"].as_u64().unwrap_or(0);
            t["received"] = json!(got);
            t["dropped"] = stats["telemetry_dropped"].clone();
            t["lost"] = json!(sent_n.saturating_sub(got));
            telemetry = t;
        }
        planner_stats.insert(w.to_string(), stats);
    }
    drop(service);
    drop(node);
    let mut plan_udp = Map::new();
    for w in [Wait::Block].iter().chain(polls) {
        plan_udp.insert(w.to_string(), udp_variant(*w, false, req, nw, expect_plan)?);
    }

    Ok(PlanTrips {
        ipc: plan_ipc,
        udp: plan_udp,
        planner_stats,
        telemetry,
    })
}

fn bench(args: &Args, domain: &str, scenario: &Path) -> Result<(), CliError> {
    let load_at_start = loadavg();
    let n = args.requests.max(10);
    let nw = (n, n / 10);
    let spin = Poll::SpinThenYield(args.spin);
    let polls = [Wait::Poll(Poll::Yield), Wait::Poll(spin)];
    let mut buf = [0u8; MAX_FRAME];
    let req = wire::encode(
        &Frame {
            request_id: 1,
            msg: Message::Request(Request::PlanPart { part_id: 7 }),
        },
        &mut buf,
    )
    .map_err(internal)?
    .to_vec();

    let bare = bare_round_trips(domain, &req, nw, &polls)?;
    let plan = plan_round_trips(args, domain, scenario, &req, nw, &polls)?;
    let (telemetry, planner_stats) = (plan.telemetry, plan.planner_stats);
    let bare =
        json!({"iceoryx2": bare.ipc, "iceoryx2_pubsub_pair": bare.pair, "udp_loopback": bare.udp});
    let plan = json!({"iceoryx2": plan.ipc, "udp_loopback": plan.udp});
    let out = json!({
        "load_average": {"start": load_at_start, "end": loadavg()},
        "spin_polls": args.spin,
        "bare_rtt_us": bare,
        "cached_plan_rtt_us": plan,
        "ratios": {"bare": ratios(&bare), "cached_plan": ratios(&plan)},
        "headline": {"bare": headline(&bare), "cached_plan": headline(&plan)},
        "in_process_ns": in_process(&req)?,
        "iceoryx2_in_thread_round_trip_ns": {
            "request_response": bare::in_thread_round_trip_ns(domain, &req, 100_000)?,
            "publish_subscribe_pair": bare::in_thread_pubsub_round_trip_ns(domain, &req, 100_000)?,
        },
        "plan_frame_bytes": plan_bytes(&req)?,
        "request_frame_bytes": req.len(),
        "telemetry_1khz": telemetry,
        "planner": planner_stats,
    });
    let pretty = serde_json::to_string_pretty(&out).map_err(internal)?;
    super::emit(args.json, &out, || pretty + "\n")
}

fn ratio(udp: &Value, ipc: &Value, k: &str) -> Value {
    match (udp[k].as_f64(), ipc[k].as_f64()) {
        // Three significant digits: a tail ratio can be far below 0.01.
        (Some(u), Some(i)) if i > 0.0 => json!(format!("{:.2e}", u / i).parse::<f64>().ok()),
        _ => Value::Null,
    }
}

/// `ratios["<transport>/<wait>"][udp wait] = {p50, p99, p999}` of UDP over
/// each shared-memory variant.
fn ratios(rtt: &Value) -> Value {
    let (Some(all), Some(udp)) = (rtt.as_object(), rtt["udp_loopback"].as_object()) else {
        return Value::Null;
    };
    let mut out = Map::new();
    for (transport, variants) in all.iter().filter(|(t, _)| *t != "udp_loopback") {
        for (iw, i) in variants.as_object().into_iter().flatten() {
            let mut row = Map::new();
            for (uw, u) in udp {
                row.insert(
                    uw.clone(),
                    json!({"p50": ratio(u, i, "p50"), "p99": ratio(u, i, "p99"), "p999": ratio(u, i, "p999")}),
                );
            }
            out.insert(format!("{transport}/{iw}"), Value::Object(row));
        }
    }
    Value::Object(out)
}

/// The fastest UDP variant (by median) over iceoryx2 as `fixel serve` waits (`yield`).
fn headline(rtt: &Value) -> Value {
    let ipc = &rtt["iceoryx2"]["yield"];
    let Some((w, u)) = rtt["udp_loopback"].as_object().and_then(|m| {
        m.iter().min_by(|a, b| {
            let f = |v: &Value| v["p50"].as_f64().unwrap_or(f64::INFINITY);
            f(a.1).total_cmp(&f(b.1))
        })
    }) else {
        return Value::Null;
    };
    json!({
        "iceoryx2": "yield",
        "udp_baseline": w,
        "udp_over_iceoryx2": {"p50": ratio(u, ipc, "p50"), "p99": ratio(u, ipc, "p99"), "p999": ratio(u, ipc, "p999")},
    })
}

fn plan_bytes(req: &[u8]) -> Result<usize, CliError> {
    let mut p = bundled_planner()?;
    Ok(p.handle(req, &mut [0u8; MAX_FRAME]))
}

/// Mean cost per call, in ns, of `f` over `k` calls (after `k / 10` untimed ones).
fn ns_per_call(k: u32, mut f: impl FnMut() -> Result<(), CliError>) -> Result<f64, CliError> {
    for _ in 0..k / 10 {
        f()?;
    }
    let t = Instant::now();
    for _ in 0..k {
        f()?;
    }
    Ok((t.elapsed().as_secs_f64() * 1e9 / f64::from(k) * 10.0).round() / 10.0)
}

/// Costs of the fixel work around the link, measured in this process.
fn in_process(req: &[u8]) -> Result<Value, CliError> {
    let mut p = bundled_planner()?;
    let mut out = [0u8; MAX_FRAME];
    let m = p.handle(req, &mut out); // fills the cache
    let plan = out;
    expect_plan(&plan[..m])?;
    let k = 200_000;
    Ok(json!({
        "planner_handle_cached": ns_per_call(k, || {
            black_box(p.handle(black_box(req), &mut out));
            Ok(())
        })?,
        "decode_plan": ns_per_call(k, || {
            let _ = black_box(wire::decode(black_box(&plan[..m])));
            Ok(())
        })?,
        "copy_plan_frame": ns_per_call(k, || {
            black_box(&mut out[..m]).copy_from_slice(black_box(&plan[..m]));
            Ok(())
        })?,
        "clock_read": ns_per_call(k, || {
            black_box(Instant::now());
            Ok(())
        })?,
        "spin_hint": ns_per_call(k, || {
            std::hint::spin_loop();
            Ok(())
        })?,
        "sched_yield": ns_per_call(k / 10, || {
            std::thread::yield_now();
            Ok(())
        })?,
    }))
}

/// Publishes telemetry at 1 kHz for `secs` seconds; returns what was sent.
fn publish_telemetry(node: &Node<ipc::Service>, secs: u64) -> Result<Value, CliError> {
    let ts = fixel_link::open_telemetry_service(node).map_err(internal)?;
    let publisher = fixel_link::frame_publisher(&ts).map_err(internal)?;
    let mut buf = [0u8; MAX_FRAME];
    let period = Duration::from_millis(1);
    let start = Instant::now();
    let mut next = start;
    let total = secs * 1000;
    let (mut sent, mut late) = (0u64, 0u64);
    for tick in 1..=total {
        let t = Frame {
            request_id: tick as u32,
            msg: Message::Telemetry(Telemetry {
                tick,
                state: State::Hold,
                reason: SafeReason::None,
                plan_id: 1,
                jaw: 2.0,
                sensed: heapless::Vec::new(),
                checks: Checks::default(),
                deadline_misses: 0,
            }),
        };
        let bytes = wire::encode(&t, &mut buf).map_err(internal)?;
        let s = publisher.loan_slice_uninit(bytes.len()).map_err(internal)?;
        s.write_from_slice(bytes).send().map_err(internal)?;
        sent += 1;
        next += period;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else {
            late += 1;
        }
    }
    Ok(json!({"sent": sent, "seconds": start.elapsed().as_secs_f64(), "late_ticks": late}))
}
