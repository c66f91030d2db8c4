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
    self, CONTROLLER_NODE, Frame, MAX_FRAME, Message, ReplanReason, Request, SafeReason, State,
};
use fixel_firmware_sim::{Controller, Histogram, LinkView, Scenario, Sensors, state_seconds};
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
    let nodes = fixel_link::planner_nodes(config);
    if nodes.dead {
        let _ = node.try_cleanup_dead_nodes();
    }
    nodes.alive
}

fn send(client: &Client, frame: &Frame, buf: &mut [u8; MAX_FRAME]) -> Option<Pending> {
    let bytes = wire::encode(frame, buf).ok()?;
    let req = client.loan_slice_uninit(bytes.len()).ok()?;
    req.write_from_slice(bytes).send().ok()
}

/// The controller's iceoryx2 endpoints: its node, the plan client and the
/// telemetry publisher.
struct Endpoints {
    node: Node<ipc::Service>,
    config: Config,
    client: Client,
    publisher: Publisher,
}

fn open_endpoints(domain: Option<&str>) -> Result<Endpoints, (i32, String)> {
    let link_err = |e: &dyn std::fmt::Debug| (1, format!("iceoryx2: {e:?}"));
    let config = fixel_link::domain_config(domain).map_err(|e| (2, e.to_string()))?;
    let node = NodeBuilder::new()
        .name(&NodeName::new(CONTROLLER_NODE).map_err(|e| link_err(&e))?)
        .config(&config)
        .create::<ipc::Service>()
        .map_err(|e| link_err(&e))?;
    let _ = node.try_cleanup_dead_nodes();
    let plan_service = fixel_link::open_plan_service(&node).map_err(|e| link_err(&e))?;
    let client = fixel_link::frame_client(&plan_service).map_err(|e| link_err(&e))?;
    let telemetry_service = fixel_link::open_telemetry_service(&node).map_err(|e| link_err(&e))?;
    let publisher = fixel_link::frame_publisher(&telemetry_service).map_err(|e| link_err(&e))?;
    Ok(Endpoints {
        node,
        config,
        client,
        publisher,
    })
}

/// What a run counts for its summary line.
#[derive(Default)]
struct Counters {
    deadline_misses: u32,
    tick_overruns: u64,
    telemetry_sent: u64,
    telemetry_failed: u64,
    plans_received: u64,
    /// Pending answers (the plan was still being computed).
    pending: u64,
    /// ms from the start to the first plan.
    first_plan_ms: Option<u64>,
    // Every heartbeat sent ends as one RTT sample, one missed deadline, or
    // the one still in flight when the run ends.
    heartbeats_sent: u64,
    heartbeats_missed: u64,
    hold_allocs: u64,
    /// Allocations in steady hold ticks: heartbeat, plan link, tick, telemetry.
    seg_allocs: [u64; 4],
    hold_ticks_counted: u64,
    worst_tick: Duration,
}

/// The control loop's state from tick to tick.
struct Loop<'a> {
    ep: &'a Endpoints,
    ctl: Controller,
    world: Sensors,
    rtt: Box<Histogram>,
    tick_cost: Box<Histogram>,
    buf: [u8; MAX_FRAME],
    tbuf: [u8; MAX_FRAME],
    next_id: u32,
    hb: Option<Outstanding>,
    plan_req: Option<Outstanding>,
    link: LinkView,
    last_ack: Instant,
    last_ack_tick: u64,
    replan_reason: Option<ReplanReason>,
    reasons: Vec<&'static str>,
    n: Counters,
    start: Instant,
    deadline: Duration,
    /// Within a tick, how long to wait (yielding, never spinning) for a heartbeat answer.
    wait_in_tick: Duration,
    part_id: u32,
    /// No plan request before this (ms): the planner said when to ask again.
    retry_at_ms: u64,
    plan_deadline_ms: u64,
}

impl<'a> Loop<'a> {
    fn new(ep: &'a Endpoints, scenario: &Scenario, period: Duration) -> Self {
        Loop {
            ep,
            ctl: Controller::new(scenario),
            world: Sensors::new(scenario),
            rtt: Box::default(),
            tick_cost: Box::default(),
            buf: [0u8; MAX_FRAME],
            tbuf: [0u8; MAX_FRAME],
            next_id: 1,
            hb: None,
            plan_req: None,
            link: LinkView::default(),
            last_ack: Instant::now(),
            last_ack_tick: 0,
            replan_reason: None,
            reasons: Vec::with_capacity(16),
            n: Counters::default(),
            start: Instant::now(),
            deadline: Duration::from_millis(scenario.deadline_ms),
            wait_in_tick: period.mul_f64(0.3).min(Duration::from_micros(300)),
            part_id: scenario.part.id,
            retry_at_ms: 0,
            plan_deadline_ms: scenario.plan_deadline_ms,
        }
    }

    fn take_id(&mut self) -> u32 {
        let id = self.next_id;
        self.next_id = id.wrapping_add(1);
        id
    }

    /// Sends `msg` as a request, remembering it as outstanding.
    fn request(&mut self, msg: Message) -> Option<Outstanding> {
        let id = self.take_id();
        let f = Frame {
            request_id: id,
            msg,
        };
        send(&self.ep.client, &f, &mut self.buf).map(|pending| Outstanding {
            id,
            sent: Instant::now(),
            pending,
        })
    }

    /// One heartbeat per tick, answered within the tick in the normal case;
    /// a missed deadline marks the link and finds out whether the planner is gone.
    fn heartbeat(&mut self) {
        if self.hb.is_none() {
            let t_us = self.start.elapsed().as_micros() as u64;
            self.hb = self.request(Message::Request(Request::Heartbeat { t_us }));
            self.n.heartbeats_sent += u64::from(self.hb.is_some());
        }
        if self.await_ack() {
            self.hb = None;
            self.last_ack = Instant::now();
            self.last_ack_tick = self.ctl.ticks + 1;
            if self.link.deadline_missed || self.link.planner_gone {
                self.link.deadline_missed = false;
                self.link.planner_gone = false;
                self.replan_reason = Some(ReplanReason::Reconnect);
            }
        } else if let Some(o) = &self.hb
            && o.sent.elapsed() > self.deadline
        {
            self.n.deadline_misses = self.n.deadline_misses.saturating_add(1);
            self.n.heartbeats_missed += 1;
            self.link.deadline_missed = true;
            self.link.planner_gone = o.pending.number_of_server_connections() == 0
                || !planner_alive(&self.ep.node, &self.ep.config);
            self.hb = None;
            self.plan_req = None;
        }
    }

    /// Waits up to `wait_in_tick` for the outstanding heartbeat's Ack.
    fn await_ack(&mut self) -> bool {
        let Some(o) = &self.hb else {
            return false;
        };
        let t0 = Instant::now();
        loop {
            match o.pending.receive() {
                Ok(Some(resp)) => {
                    if let Ok(f) = wire::decode(resp.payload())
                        && f.request_id == o.id
                        && matches!(f.msg, Message::Ack(_))
                    {
                        self.rtt.record(o.sent.elapsed().as_secs_f64() * 1e6);
                        return true;
                    }
                }
                Ok(None) => {}
                Err(_) => return false,
            }
            if t0.elapsed() >= self.wait_in_tick {
                return false;
            }
            std::thread::yield_now();
        }
    }

    /// Takes a plan answer when one came, and asks for a plan when the
    /// controller wants one (first plan, expiry, a replan reason).
    fn plan_link(&mut self, now_ms: u64) {
        if let Some(o) = &self.plan_req {
            match o.pending.receive() {
                Ok(Some(resp)) => {
                    match wire::decode(resp.payload()) {
                        Ok(Frame {
                            request_id,
                            msg: Message::Plan(p),
                        }) if request_id == o.id => {
                            self.link.rejected = p.part_id != self.part_id;
                            if !self.link.rejected {
                                self.ctl.set_plan(p, now_ms);
                                self.n.plans_received += 1;
                                self.n.first_plan_ms.get_or_insert(now_ms);
                            }
                        }
                        Ok(Frame {
                            request_id,
                            msg: Message::Pending(p),
                        }) if request_id == o.id => {
                            self.n.pending += 1;
                            self.retry_at_ms = now_ms + u64::from(p.retry_ms);
                        }
                        Ok(Frame {
                            msg: Message::Error(_),
                            ..
                        }) => self.link.rejected = true,
                        _ => {}
                    }
                    self.plan_req = None;
                }
                Ok(None) => {
                    if o.sent.elapsed() > self.deadline {
                        self.n.deadline_misses = self.n.deadline_misses.saturating_add(1);
                        self.plan_req = None;
                    }
                }
                Err(_) => self.plan_req = None,
            }
        }
        self.link.plan_late = self.ctl.plan.is_none() && now_ms > self.plan_deadline_ms;
        let expired = self.ctl.plan_expired(now_ms);
        if self.plan_req.is_none()
            && now_ms >= self.retry_at_ms
            && !self.link.deadline_missed
            && (self.ctl.wants_plan(now_ms) || self.replan_reason.is_some())
        {
            let part_id = self.part_id;
            let req = match self.replan_reason.take() {
                Some(reason) => Request::Replan { part_id, reason },
                None if expired => Request::Replan {
                    part_id,
                    reason: ReplanReason::Expired,
                },
                None => Request::PlanPart { part_id },
            };
            self.plan_req = self.request(Message::Request(req));
        }
    }

    /// The control tick proper; a state change is printed as an event line.
    fn control(&mut self, now_ms: u64) {
        let out = self.ctl.tick(now_ms, self.link, &mut self.world);
        let Some((from, to, reason)) = out.transition else {
            return;
        };
        let name = reason.name();
        if reason != SafeReason::None && !self.reasons.contains(&name) && self.reasons.len() < 16 {
            self.reasons.push(name);
        }
        let c = &self.ctl;
        emit(&format!(
            "{{\"event\":\"state\",\"tick\":{},\"t_ms\":{now_ms},\"from\":\"{}\",\"to\":\"{}\",{},\"since_last_ack_ms\":{:.3},\"ticks_since_last_ack\":{},\"margin\":{},\"region_slack\":{}}}",
            c.ticks,
            from.name(),
            to.name(),
            reason_json(reason),
            self.last_ack.elapsed().as_secs_f64() * 1e3,
            c.ticks.saturating_sub(self.last_ack_tick),
            c.checks.margin,
            c.checks.region_slack,
        ));
    }

    /// Encodes and publishes this tick's telemetry; the tick's cost (from
    /// `tick_t0`) includes the encoding.
    fn publish(&mut self, tick_t0: Instant) {
        let t = Frame {
            request_id: (self.ctl.ticks & 0xffff_ffff) as u32,
            msg: Message::Telemetry(self.ctl.telemetry(&self.world, self.n.deadline_misses)),
        };
        let encoded = wire::encode(&t, &mut self.tbuf);
        self.tick_cost.record(tick_t0.elapsed().as_secs_f64() * 1e6);
        let sent = match encoded {
            Ok(bytes) => self
                .ep
                .publisher
                .loan_slice_uninit(bytes.len())
                .ok()
                .map(|s| s.write_from_slice(bytes).send().is_ok())
                .unwrap_or(false),
            Err(_) => false,
        };
        if sent {
            self.n.telemetry_sent += 1;
        } else {
            self.n.telemetry_failed += 1;
        }
    }

    /// One tick: heartbeat, plan link, control, telemetry, with the
    /// allocations of each part counted in steady hold ticks.
    fn tick(&mut self, k: u64, rate: u64, now: Instant) {
        let count = fixel_firmware_sim::counting::count;
        let now_ms = k * 1000 / rate;
        let a0 = count();
        self.heartbeat();
        let a_hb = count();
        self.plan_link(now_ms);
        let a_plan = count();
        let was = self.ctl.state;
        let tick_t0 = Instant::now();
        self.control(now_ms);
        let a_tick = count();
        self.publish(tick_t0);
        self.n.worst_tick = self.n.worst_tick.max(now.elapsed());
        if was == State::Hold && self.ctl.state == State::Hold && k > rate / 10 {
            let a_end = count();
            let n = &mut self.n;
            n.hold_allocs += a_end - a0;
            n.seg_allocs[0] += a_hb - a0;
            n.seg_allocs[1] += a_plan - a_hb;
            n.seg_allocs[2] += a_tick - a_plan;
            n.seg_allocs[3] += a_end - a_tick;
            n.hold_ticks_counted += 1;
        }
    }

    /// The summary line of the run.
    fn summary(&self, scenario: &str, rate: u32, in_flight: u64) -> String {
        let (ctl, n) = (&self.ctl, &self.n);
        let secs = state_seconds(&ctl.ticks_in, rate);
        let states: Vec<String> = secs
            .iter()
            .map(|(n, s)| format!("\"{n}\":{s:.3}"))
            .collect();
        let quantile = |h: &Histogram, x: f64| {
            h.quantile(x)
                .map_or("null".to_string(), |v| format!("{v:.1}"))
        };
        let (rtt, cost) = (&*self.rtt, &*self.tick_cost);
        let worst_margin = if ctl.worst_margin.is_finite() {
            format!("{}", ctl.worst_margin)
        } else {
            "null".to_string()
        };
        let reasons: Vec<String> = self.reasons.iter().map(|r| format!("\"{r}\"")).collect();
        let plan_kind = ctl
            .plan
            .as_ref()
            .map_or("null".to_string(), |p| format!("\"{}\"", p.spec.name()));
        let plan_ms = n
            .first_plan_ms
            .map_or("null".to_string(), |t| t.to_string());
        format!(
            "{{\"summary\":{{\"scenario\":{:?},\"ticks\":{},\"deadline_misses\":{},\"tick_overruns\":{},\"worst_tick_us\":{:.1},\"worst_margin\":{worst_margin},\"states\":{{{}}},\"rtt_us\":{{\"p50\":{},\"p99\":{},\"max\":{:.1},\"n\":{}}},\"tick_cost_us\":{{\"p50\":{},\"p99\":{},\"max\":{:.1}}},\"safety_violations\":{},\"final_state\":\"{}\",\"final_reason\":\"{}\",\"safe_reasons\":[{}],\"heartbeats\":{{\"sent\":{},\"answered\":{},\"missed\":{},\"in_flight\":{in_flight}}},\"plans_received\":{},\"plan_kind\":{plan_kind},\"plan_ms\":{plan_ms},\"pending_answers\":{},\"telemetry_sent\":{},\"telemetry_failed\":{},\"hold_ticks_checked_for_allocations\":{},\"allocations_in_hold_ticks\":{},\"allocations_by_part\":{{\"heartbeat\":{},\"plan_link\":{},\"control_tick\":{},\"telemetry_publish\":{}}}}}}}",
            scenario,
            ctl.ticks,
            n.deadline_misses,
            n.tick_overruns,
            n.worst_tick.as_secs_f64() * 1e6,
            states.join(","),
            quantile(rtt, 0.5),
            quantile(rtt, 0.99),
            rtt.max_us,
            rtt.count,
            quantile(cost, 0.5),
            quantile(cost, 0.99),
            cost.max_us,
            ctl.safety_violations,
            ctl.state.name(),
            ctl.reason.name(),
            reasons.join(","),
            n.heartbeats_sent,
            rtt.count,
            n.heartbeats_missed,
            n.plans_received,
            n.pending,
            n.telemetry_sent,
            n.telemetry_failed,
            n.hold_ticks_counted,
            n.hold_allocs,
            n.seg_allocs[0],
            n.seg_allocs[1],
            n.seg_allocs[2],
            n.seg_allocs[3],
        )
    }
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
    let ep = open_endpoints(args.domain.as_deref())?;
    let rate = scenario.rate_hz;
    let period = Duration::from_nanos(1_000_000_000 / u64::from(rate));
    let total_ticks = scenario.run_ms * u64::from(rate) / 1000;
    let mut lp = Loop::new(&ep, &scenario, period);
    let mut next_tick = lp.start;
    for k in 0..total_ticks {
        let now = Instant::now();
        if now > next_tick + period {
            lp.n.tick_overruns += 1;
        }
        lp.tick(k, u64::from(rate), now);
        next_tick += period;
        let now = Instant::now();
        if next_tick > now {
            std::thread::sleep(next_tick - now);
        }
    }
    let in_flight = u64::from(lp.hb.is_some());
    lp.hb = None;
    lp.plan_req = None;
    emit(&lp.summary(&scenario.name, rate, in_flight));
    Ok(if lp.ctl.safety_violations > 0 { 3 } else { 0 })
}
