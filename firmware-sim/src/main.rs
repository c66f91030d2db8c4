//! `fixel-firmware-sim SCENARIO.json [--domain NAME] [--run-ms N] [--json]`
//!
//! A simulated gripper controller: a fixed-rate loop (default 1 kHz) that asks
//! the planner (`fixel serve`) for a plan over iceoryx2, simulates closing the
//! jaws and sensing the contacts, checks the grasp every tick with fixel-core
//! in f32, publishes telemetry, and goes safe when a check fails, the planner
//! misses its deadline or the planner process is gone.
//!
//! stdout: one JSON line per state change (`{"event": "state", ...}`), then
//! one summary line (`{"summary": {...}}`). Exit code 0, or 3 after a safety
//! violation (a failed grasp check), 2 for bad arguments or scenario, 1 when
//! the link cannot be set up.

use fixel_core::wire::{
    self, CONTROLLER_NODE, Frame, MAX_FRAME, Message, PLANNER_NODE, ReplanReason, Request,
    SafeReason, State,
};
use fixel_firmware_sim::{Controller, Histogram, LinkView, Scenario, Sensors, state_seconds};
use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;
use std::io::Write;
use std::time::{Duration, Instant};

#[global_allocator]
static GLOBAL: fixel_firmware_sim::counting::Counting = fixel_firmware_sim::counting::Counting;

fn main() {
    std::process::exit(match run() {
        Ok(code) => code,
        Err((code, msg)) => {
            eprintln!("fixel-firmware-sim: {msg}");
            code
        }
    });
}

struct Args {
    scenario: String,
    domain: Option<String>,
    run_ms: Option<u64>,
}

fn parse_args() -> Result<Args, (i32, String)> {
    let mut it = std::env::args().skip(1);
    let mut a = Args {
        scenario: String::new(),
        domain: std::env::var("FIXEL_IPC_DOMAIN").ok(),
        run_ms: None,
    };
    while let Some(x) = it.next() {
        match x.as_str() {
            "--domain" => a.domain = it.next(),
            "--run-ms" => {
                a.run_ms = Some(
                    it.next()
                        .and_then(|v| v.parse().ok())
                        .ok_or((2, "--run-ms needs a number".to_string()))?,
                )
            }
            "--json" => {}
            "-h" | "--help" => {
                println!("usage: fixel-firmware-sim SCENARIO.json [--domain NAME] [--run-ms N]");
                std::process::exit(0);
            }
            s if a.scenario.is_empty() && !s.starts_with('-') => a.scenario = s.to_string(),
            s => return Err((2, format!("unknown argument `{s}`"))),
        }
    }
    if a.scenario.is_empty() {
        return Err((2, "give a SCENARIO.json".to_string()));
    }
    Ok(a)
}

use fixel_link::{FrameClient as Client, FramePublisher as Publisher};
type Pending = iceoryx2::pending_response::PendingResponse<ipc::Service, [u8], (), [u8], ()>;

struct Outstanding {
    id: u32,
    sent: Instant,
    pending: Pending,
}

fn emit(line: &str) {
    let out = std::io::stdout();
    let mut out = out.lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

fn reason_json(r: SafeReason) -> String {
    match r {
        SafeReason::OutOfRegion { contact } => {
            format!("\"reason\":\"{}\",\"contact\":{contact}", r.name())
        }
        r => format!("\"reason\":\"{}\"", r.name()),
    }
}

/// Is a planner node alive in this domain? Cleans up dead nodes on the way.
fn planner_alive(node: &Node<ipc::Service>, config: &Config) -> bool {
    let mut alive = false;
    let mut dead = false;
    let _ = Node::<ipc::Service>::list(config, |state| {
        match &state {
            NodeState::Alive(v)
                if v.details()
                    .as_ref()
                    .is_some_and(|d| d.name().as_str() == PLANNER_NODE) =>
            {
                alive = true;
            }
            NodeState::Dead(_) => dead = true,
            _ => {}
        }
        CallbackProgression::Continue
    });
    if dead {
        let _ = node.try_cleanup_dead_nodes();
    }
    alive
}

fn send(client: &Client, frame: &Frame, buf: &mut [u8; MAX_FRAME]) -> Option<Pending> {
    let bytes = wire::encode(frame, buf).ok()?;
    let req = client.loan_slice_uninit(bytes.len()).ok()?;
    req.write_from_slice(bytes).send().ok()
}

fn run() -> Result<i32, (i32, String)> {
    set_log_level_from_env_or(LogLevel::Error);
    let args = parse_args()?;
    let text = std::fs::read_to_string(&args.scenario)
        .map_err(|e| (2, format!("{}: cannot read: {e}", args.scenario)))?;
    let mut scenario: Scenario =
        serde_json::from_str(&text).map_err(|e| (2, format!("{}: {e}", args.scenario)))?;
    if let Some(r) = args.run_ms {
        scenario.run_ms = r;
    }
    scenario
        .validate()
        .map_err(|e| (2, format!("{}: field {e}", args.scenario)))?;

    let link_err = |e: &dyn std::fmt::Debug| (1, format!("iceoryx2: {e:?}"));
    let config =
        fixel_link::domain_config(args.domain.as_deref()).map_err(|e| (2, e.to_string()))?;
    let node = NodeBuilder::new()
        .name(&NodeName::new(CONTROLLER_NODE).map_err(|e| link_err(&e))?)
        .config(&config)
        .create::<ipc::Service>()
        .map_err(|e| link_err(&e))?;
    let _ = node.try_cleanup_dead_nodes();
    let plan_service = fixel_link::open_plan_service(&node).map_err(|e| link_err(&e))?;
    let client = fixel_link::frame_client(&plan_service).map_err(|e| link_err(&e))?;
    let telemetry_service = fixel_link::open_telemetry_service(&node).map_err(|e| link_err(&e))?;
    let publisher: Publisher =
        fixel_link::frame_publisher(&telemetry_service).map_err(|e| link_err(&e))?;

    let rate = scenario.rate_hz;
    let period = Duration::from_nanos(1_000_000_000 / u64::from(rate));
    let total_ticks = scenario.run_ms * u64::from(rate) / 1000;
    let deadline = Duration::from_millis(scenario.deadline_ms);
    let part_id = scenario.part.id;
    // Within a tick, wait this long (yielding, never spinning) for a heartbeat answer.
    let wait_in_tick = period.mul_f64(0.3).min(Duration::from_micros(300));

    let mut ctl = Controller::new(&scenario);
    let mut world = Sensors::new(&scenario);
    let mut rtt = Box::new(Histogram::default());
    let mut tick_cost = Box::new(Histogram::default());
    let mut buf = [0u8; MAX_FRAME];
    let mut tbuf = [0u8; MAX_FRAME];
    let mut next_id: u32 = 1;
    let mut hb: Option<Outstanding> = None;
    let mut plan_req: Option<Outstanding> = None;
    let mut link = LinkView::default();
    let mut deadline_misses: u32 = 0;
    let mut last_ack = Instant::now();
    let mut last_ack_tick: u64 = 0;
    let mut tick_overruns: u64 = 0;
    let mut telemetry_sent: u64 = 0;
    let mut telemetry_failed: u64 = 0;
    let mut plans_received: u64 = 0;
    // Every heartbeat sent ends as one RTT sample, one missed deadline, or
    // the one still in flight when the run ends.
    let mut heartbeats_sent: u64 = 0;
    let mut heartbeats_missed: u64 = 0;
    let mut replan_reason: Option<ReplanReason> = None;
    let mut hold_allocs: u64 = 0;
    let mut seg_allocs = [0u64; 4]; // heartbeat, plan link, tick, telemetry (steady hold ticks)
    let mut hold_ticks_counted: u64 = 0;
    let mut worst_tick = Duration::ZERO;
    let mut reasons: Vec<&'static str> = Vec::with_capacity(16);

    let start = Instant::now();
    let mut next_tick = start;
    for k in 0..total_ticks {
        let now = Instant::now();
        if now > next_tick + period {
            tick_overruns += 1;
        }
        let allocs_before = fixel_firmware_sim::counting::count();
        let now_ms = k * 1000 / u64::from(rate);

        // --- heartbeat: one per tick, answered within the tick in the normal case.
        if hb.is_none() {
            let id = next_id;
            next_id = next_id.wrapping_add(1);
            let f = Frame {
                request_id: id,
                msg: Message::Request(Request::Heartbeat {
                    t_us: start.elapsed().as_micros() as u64,
                }),
            };
            if let Some(p) = send(&client, &f, &mut buf) {
                heartbeats_sent += 1;
                hb = Some(Outstanding {
                    id,
                    sent: Instant::now(),
                    pending: p,
                });
            }
        }
        let mut acked = false;
        if let Some(o) = &hb {
            let t0 = Instant::now();
            loop {
                match o.pending.receive() {
                    Ok(Some(resp)) => {
                        if let Ok(f) = wire::decode(resp.payload())
                            && f.request_id == o.id
                            && matches!(f.msg, Message::Ack(_))
                        {
                            rtt.record(o.sent.elapsed().as_secs_f64() * 1e6);
                            acked = true;
                            break;
                        }
                    }
                    Ok(None) => {}
                    Err(_) => break,
                }
                if t0.elapsed() >= wait_in_tick {
                    break;
                }
                std::thread::yield_now();
            }
        }
        if acked {
            hb = None;
            last_ack = Instant::now();
            last_ack_tick = ctl.ticks + 1;
            if link.deadline_missed || link.planner_gone {
                link.deadline_missed = false;
                link.planner_gone = false;
                replan_reason = Some(ReplanReason::Reconnect);
            }
        } else if let Some(o) = &hb
            && o.sent.elapsed() > deadline
        {
            // The planner missed its deadline: count it, find out whether it is gone.
            deadline_misses = deadline_misses.saturating_add(1);
            heartbeats_missed += 1;
            link.deadline_missed = true;
            link.planner_gone =
                o.pending.number_of_server_connections() == 0 || !planner_alive(&node, &config);
            hb = None;
            plan_req = None;
        }

        let a_hb = fixel_firmware_sim::counting::count();
        // --- plan requests and answers.
        if let Some(o) = &plan_req {
            match o.pending.receive() {
                Ok(Some(resp)) => {
                    match wire::decode(resp.payload()) {
                        Ok(Frame {
                            request_id,
                            msg: Message::Plan(p),
                        }) if request_id == o.id => {
                            if p.part_id == part_id {
                                ctl.set_plan(p, now_ms);
                                plans_received += 1;
                                link.rejected = false;
                            } else {
                                link.rejected = true;
                            }
                        }
                        Ok(Frame {
                            msg: Message::Error(_),
                            ..
                        }) => link.rejected = true,
                        _ => {}
                    }
                    plan_req = None;
                }
                Ok(None) => {
                    if o.sent.elapsed() > deadline {
                        deadline_misses = deadline_misses.saturating_add(1);
                        plan_req = None;
                    }
                }
                Err(_) => plan_req = None,
            }
        }
        let expired = ctl.plan_expired(now_ms);
        if plan_req.is_none()
            && !link.deadline_missed
            && (ctl.wants_plan(now_ms) || replan_reason.is_some())
        {
            let id = next_id;
            next_id = next_id.wrapping_add(1);
            let req = match replan_reason.take() {
                Some(reason) => Request::Replan { part_id, reason },
                None if expired => Request::Replan {
                    part_id,
                    reason: ReplanReason::Expired,
                },
                None => Request::PlanPart { part_id },
            };
            let f = Frame {
                request_id: id,
                msg: Message::Request(req),
            };
            if let Some(p) = send(&client, &f, &mut buf) {
                plan_req = Some(Outstanding {
                    id,
                    sent: Instant::now(),
                    pending: p,
                });
            }
        }

        let a_plan = fixel_firmware_sim::counting::count();
        // --- the control tick proper (its cost is measured with the telemetry encoding).
        let was = ctl.state;
        let tick_t0 = Instant::now();
        let out = ctl.tick(now_ms, link, &mut world);
        if let Some((from, to, reason)) = out.transition {
            if reason != SafeReason::None && !reasons.contains(&reason.name()) && reasons.len() < 16
            {
                reasons.push(reason.name());
            }
            emit(&format!(
                "{{\"event\":\"state\",\"tick\":{},\"t_ms\":{now_ms},\"from\":\"{}\",\"to\":\"{}\",{},\"since_last_ack_ms\":{:.3},\"ticks_since_last_ack\":{},\"margin\":{},\"region_slack\":{}}}",
                ctl.ticks,
                from.name(),
                to.name(),
                reason_json(reason),
                last_ack.elapsed().as_secs_f64() * 1e3,
                ctl.ticks.saturating_sub(last_ack_tick),
                ctl.checks.margin,
                ctl.checks.region_slack,
            ));
        }

        let a_tick = fixel_firmware_sim::counting::count();
        // --- telemetry.
        let t = Frame {
            request_id: (ctl.ticks & 0xffff_ffff) as u32,
            msg: Message::Telemetry(ctl.telemetry(&world, deadline_misses)),
        };
        let encoded = wire::encode(&t, &mut tbuf);
        tick_cost.record(tick_t0.elapsed().as_secs_f64() * 1e6);
        let sent = match encoded {
            Ok(bytes) => publisher
                .loan_slice_uninit(bytes.len())
                .ok()
                .map(|s| s.write_from_slice(bytes).send().is_ok())
                .unwrap_or(false),
            Err(_) => false,
        };
        if sent {
            telemetry_sent += 1;
        } else {
            telemetry_failed += 1;
        }

        let cost = now.elapsed();
        worst_tick = worst_tick.max(cost);
        if was == State::Hold && ctl.state == State::Hold && k > u64::from(rate) / 10 {
            let a_end = fixel_firmware_sim::counting::count();
            hold_allocs += a_end - allocs_before;
            seg_allocs[0] += a_hb - allocs_before;
            seg_allocs[1] += a_plan - a_hb;
            seg_allocs[2] += a_tick - a_plan;
            seg_allocs[3] += a_end - a_tick;
            hold_ticks_counted += 1;
        }

        next_tick += period;
        let now = Instant::now();
        if next_tick > now {
            std::thread::sleep(next_tick - now);
        }
    }
    let heartbeats_in_flight = u64::from(hb.is_some());
    drop(hb);
    drop(plan_req);

    let secs = state_seconds(&ctl.ticks_in, rate);
    let states: Vec<String> = secs
        .iter()
        .map(|(n, s)| format!("\"{n}\":{s:.3}"))
        .collect();
    let q = |x: f64| {
        rtt.quantile(x)
            .map_or("null".to_string(), |v| format!("{v:.1}"))
    };
    let tq = |x: f64| {
        tick_cost
            .quantile(x)
            .map_or("null".to_string(), |v| format!("{v:.1}"))
    };
    let worst_margin = if ctl.worst_margin.is_finite() {
        format!("{}", ctl.worst_margin)
    } else {
        "null".to_string()
    };
    let reasons: Vec<String> = reasons.iter().map(|r| format!("\"{r}\"")).collect();
    emit(&format!(
        "{{\"summary\":{{\"scenario\":{:?},\"ticks\":{},\"deadline_misses\":{deadline_misses},\"tick_overruns\":{tick_overruns},\"worst_tick_us\":{:.1},\"worst_margin\":{worst_margin},\"states\":{{{}}},\"rtt_us\":{{\"p50\":{},\"p99\":{},\"max\":{:.1},\"n\":{}}},\"tick_cost_us\":{{\"p50\":{},\"p99\":{},\"max\":{:.1}}},\"safety_violations\":{},\"final_state\":\"{}\",\"final_reason\":\"{}\",\"safe_reasons\":[{}],\"heartbeats\":{{\"sent\":{heartbeats_sent},\"answered\":{},\"missed\":{heartbeats_missed},\"in_flight\":{heartbeats_in_flight}}},\"plans_received\":{plans_received},\"telemetry_sent\":{telemetry_sent},\"telemetry_failed\":{telemetry_failed},\"hold_ticks_checked_for_allocations\":{hold_ticks_counted},\"allocations_in_hold_ticks\":{hold_allocs},\"allocations_by_part\":{{\"heartbeat\":{},\"plan_link\":{},\"control_tick\":{},\"telemetry_publish\":{}}}}}}}",
        scenario.name,
        ctl.ticks,
        worst_tick.as_secs_f64() * 1e6,
        states.join(","),
        q(0.5),
        q(0.99),
        rtt.max_us,
        rtt.count,
        tq(0.5),
        tq(0.99),
        tick_cost.max_us,
        ctl.safety_violations,
        ctl.state.name(),
        ctl.reason.name(),
        reasons.join(","),
        rtt.count,
        seg_allocs[0],
        seg_allocs[1],
        seg_allocs[2],
        seg_allocs[3],
    ));
    Ok(if ctl.safety_violations > 0 { 3 } else { 0 })
}
