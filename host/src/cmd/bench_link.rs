//! `fixel bench-link` (hidden): benchmarks of the controller link, in one run.
//!
//! * request → plan round trip for a cached plan, over iceoryx2 to a `fixel
//!   serve` process (yield polling, no busy-spin);
//! * the same frames over UDP loopback to a second process that answers
//!   with the same [`Planner`] code (the baseline);
//! * optionally telemetry at 1 kHz for `--telemetry-secs` seconds, counting
//!   what the planner received and lost.

use crate::cmd::demo::BUNDLED_SCENARIO;
use crate::error::CliError;
use crate::planner::{Planner, domain_config, load_catalog, open_plan_service};
use fixel_core::wire::{
    self, Checks, Frame, MAX_FRAME, Message, Request, SERVICE_TELEMETRY, SafeReason, State,
    Telemetry, limits,
};
use iceoryx2::prelude::*;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Write};
use std::net::UdpSocket;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Arguments of `fixel bench-link`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Round trips measured per transport.
    #[arg(long, default_value_t = 20_000)]
    pub requests: usize,
    /// Seconds of 1 kHz telemetry to send (0: skip).
    #[arg(long, default_value_t = 0)]
    pub telemetry_secs: u64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Internal: run the UDP answering process.
    #[arg(long, hide = true)]
    pub udp_server: bool,
}

fn internal(e: impl std::fmt::Debug) -> CliError {
    CliError::Internal(format!("{e:?}"))
}

fn percentiles(v: &mut [f64]) -> Value {
    v.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| {
        let i = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
        (v[i] * 100.0).round() / 100.0
    };
    json!({"p50": q(0.5), "p90": q(0.9), "p99": q(0.99), "max": q(1.0), "n": v.len()})
}

struct Kill(Child);
impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn udp_server(scenario: &std::path::Path) -> Result<(), CliError> {
    let parts = load_catalog(scenario);
    let _ = std::fs::remove_file(scenario);
    let mut planner = Planner::new(parts?);
    let sock = UdpSocket::bind("127.0.0.1:0").map_err(internal)?;
    println!(
        "{}",
        json!({"event": "ready", "port": sock.local_addr().map_err(internal)?.port()})
    );
    std::io::stdout().flush().map_err(internal)?;
    let mut inb = [0u8; 2048];
    let mut out = [0u8; MAX_FRAME];
    loop {
        let (n, from) = sock.recv_from(&mut inb).map_err(internal)?;
        if n == 0 {
            return Ok(());
        }
        let m = planner.handle(&inb[..n], &mut out);
        let _ = sock.send_to(&out[..m], from);
    }
}

/// Runs `fixel bench-link`.
pub fn run(args: &Args) -> Result<(), CliError> {
    set_log_level_from_env_or(LogLevel::Error);
    let scenario = std::env::temp_dir().join(format!("fixel-bench-{}.json", std::process::id()));
    std::fs::write(&scenario, BUNDLED_SCENARIO).map_err(internal)?;
    if args.udp_server {
        return udp_server(&scenario);
    }
    let r = bench(args, &scenario);
    let _ = std::fs::remove_file(&scenario);
    r
}

fn ready_line(
    child: &mut Child,
) -> Result<(Value, BufReader<std::process::ChildStdout>), CliError> {
    let mut out = BufReader::new(child.stdout.take().ok_or_else(|| internal("stdout"))?);
    let mut line = String::new();
    loop {
        line.clear();
        if out.read_line(&mut line).map_err(internal)? == 0 {
            return Err(internal("child exited before ready"));
        }
        if let Ok(v) = serde_json::from_str::<Value>(line.trim())
            && v["event"] == "ready"
        {
            return Ok((v, out));
        }
    }
}

fn bench(args: &Args, scenario: &std::path::Path) -> Result<(), CliError> {
    let me = std::env::current_exe().map_err(internal)?;
    let domain = format!("fixel_bench_{}_", std::process::id());
    let mut planner = Kill(
        Command::new(&me)
            .arg("serve")
            .arg("--catalog")
            .arg(scenario)
            .args(["--domain", &domain, "--until-stdin-eof"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .map_err(internal)?,
    );
    let (_, mut planner_out) = ready_line(&mut planner.0)?;
    let mut udp = Kill(
        Command::new(&me)
            .args(["bench-link", "--udp-server"])
            .stdout(Stdio::piped())
            .spawn()
            .map_err(internal)?,
    );
    let (ready, _udp_out) = ready_line(&mut udp.0)?;
    let port = ready["port"].as_u64().ok_or_else(|| internal("udp port"))? as u16;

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

    // iceoryx2 round trips.
    let config = domain_config(Some(&domain))?;
    let node = NodeBuilder::new()
        .config(&config)
        .create::<ipc::Service>()
        .map_err(internal)?;
    let service = open_plan_service(&node)?;
    let client = service
        .client_builder()
        .initial_max_slice_len(MAX_FRAME)
        .allocation_strategy(AllocationStrategy::Static)
        .create()
        .map_err(internal)?;
    let n = args.requests.max(10);
    let warm = n / 10;
    let mut ipc_us = Vec::with_capacity(n);
    let mut plan_bytes = 0;
    for i in 0..n + warm {
        let t0 = Instant::now();
        let r = client.loan_slice_uninit(req.len()).map_err(internal)?;
        let pending = r.write_from_slice(&req).send().map_err(internal)?;
        let resp = loop {
            if let Some(x) = pending.receive().map_err(internal)? {
                break x;
            }
            if t0.elapsed() > Duration::from_secs(5) {
                return Err(internal("no answer from the planner in 5 s"));
            }
            std::thread::yield_now();
        };
        let dt = t0.elapsed().as_secs_f64() * 1e6;
        match wire::decode(resp.payload()) {
            Ok(Frame {
                msg: Message::Plan(_),
                ..
            }) => plan_bytes = resp.payload().len(),
            other => return Err(internal(format!("unexpected answer {other:?}"))),
        }
        if i >= warm {
            ipc_us.push(dt);
        }
    }

    // UDP loopback round trips of the same frames.
    let sock = UdpSocket::bind("127.0.0.1:0").map_err(internal)?;
    sock.connect(("127.0.0.1", port)).map_err(internal)?;
    sock.set_read_timeout(Some(Duration::from_secs(5)))
        .map_err(internal)?;
    let mut inb = [0u8; 2048];
    let mut udp_us = Vec::with_capacity(n);
    for i in 0..n + warm {
        let t0 = Instant::now();
        sock.send(&req).map_err(internal)?;
        let m = sock.recv(&mut inb).map_err(internal)?;
        let dt = t0.elapsed().as_secs_f64() * 1e6;
        if !matches!(
            wire::decode(&inb[..m]),
            Ok(Frame {
                msg: Message::Plan(_),
                ..
            })
        ) {
            return Err(internal("bad UDP answer"));
        }
        if i >= warm {
            udp_us.push(dt);
        }
    }
    let _ = sock.send(&[]);

    // Telemetry at 1 kHz.
    let mut telemetry = Value::Null;
    let mut sent = 0u64;
    if args.telemetry_secs > 0 {
        let ts = node
            .service_builder(&SERVICE_TELEMETRY.try_into().map_err(internal)?)
            .publish_subscribe::<[u8]>()
            .subscriber_max_buffer_size(limits::TELEMETRY_BUFFER)
            .history_size(0)
            .max_publishers(limits::TELEMETRY_PORTS)
            .max_subscribers(limits::TELEMETRY_PORTS)
            .max_nodes(limits::MAX_NODES)
            .open_or_create()
            .map_err(internal)?;
        let publisher = ts
            .publisher_builder()
            .initial_max_slice_len(MAX_FRAME)
            .allocation_strategy(AllocationStrategy::Static)
            .create()
            .map_err(internal)?;
        let period = Duration::from_millis(1);
        let start = Instant::now();
        let mut next = start;
        let total = args.telemetry_secs * 1000;
        let mut late = 0u64;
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
        telemetry =
            json!({"sent": sent, "seconds": start.elapsed().as_secs_f64(), "late_ticks": late});
    }
    drop(client);

    // Stop the planner and read what it counted.
    drop(planner.0.stdin.take());
    let mut stats = Value::Null;
    let mut line = String::new();
    while planner_out.read_line(&mut line).map_err(internal)? > 0 {
        if let Ok(v) = serde_json::from_str::<Value>(line.trim())
            && let Some(s) = v.get("planner")
        {
            stats = s.clone();
        }
        line.clear();
    }
    if args.telemetry_secs > 0 {
        telemetry["received"] = stats["telemetry"].clone();
        telemetry["dropped"] = stats["telemetry_dropped"].clone();
        telemetry["lost"] = json!(sent.saturating_sub(stats["telemetry"].as_u64().unwrap_or(0)));
    }
    drop(service);
    drop(node);
    let _ = planner.0.wait();
    crate::planner::remove_domain_counter(&domain);
    let ipc = percentiles(&mut ipc_us);
    let udp = percentiles(&mut udp_us);
    let ratio = |k: &str| {
        let a = ipc[k].as_f64().unwrap_or(f64::NAN);
        let b = udp[k].as_f64().unwrap_or(f64::NAN);
        ((b / a) * 10.0).round() / 10.0
    };
    let out = json!({
        "cached_plan_rtt_us": {"iceoryx2": ipc, "udp_loopback": udp},
        "udp_over_iceoryx2": {"p50": ratio("p50"), "p99": ratio("p99")},
        "plan_frame_bytes": plan_bytes,
        "request_frame_bytes": req.len(),
        "telemetry_1khz": telemetry,
        "planner": stats,
    });
    if args.json {
        println!("{out}");
    } else {
        println!("{}", serde_json::to_string_pretty(&out).map_err(internal)?);
    }
    Ok(())
}
