//! The planner service: the host side of [`fixel_core::wire`].
//!
//! [`Planner`] answers request frames with plan, ack or error frames (pure,
//! no IPC: testable and benchmarkable on its own). Plans come from the
//! planning capabilities available so far: closure and quality of given
//! contacts ([`crate::rigid::analysis::analyse`]), for a part of the catalog or
//! for contacts sent by the controller. Plans are cached per part id.
//!
//! [`serve`] runs it as an iceoryx2 request/response server on
//! [`wire::SERVICE_PLAN`], subscribes to [`wire::SERVICE_TELEMETRY`] (counting messages
//! and gaps in the tick sequence), cleans up after dead peers
//! (`try_cleanup_dead_nodes`), and keeps going after any malformed frame.

use crate::rigid::analysis;
use crate::rigid::grasp::{ContactIn, GraspError, GraspIn, ModelIn};
use fixel_core::wire::{
    self, Ack, Band, Contact, ContactSet, ErrorCode, ErrorReply, Frame, MAX_CONTACTS, MAX_FRAME,
    Message, Model, PLANNER_NODE, Plan, PlannedContact, Request,
};
use iceoryx2::prelude::*;
use serde::Deserialize;
use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The bundled scenario (examples/scenarios/square-block.json).
pub const BUNDLED_SCENARIO: &str = include_str!("../../../examples/scenarios/square-block.json");

/// How a plan's thresholds and bands are derived for a part.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PlanParams {
    /// Region radius around each planned contact point.
    pub region_radius: f64,
    /// Smallest cosine between sensed and planned normal.
    pub normal_min_cos: f64,
    /// Jaw separation band [min, max].
    pub jaw_separation: [f64; 2],
    /// Preload force.
    pub preload: f64,
    /// Clamp force band [min, max].
    pub clamp_force: [f64; 2],
    /// min_margin = this × the planned margin t*.
    pub margin_fraction: f64,
    /// min_sigma = this × the planned σ_min.
    pub sigma_fraction: f64,
    /// Plan validity (ms).
    pub valid_ms: u32,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            region_radius: 0.05,
            normal_min_cos: 0.98,
            jaw_separation: [0.0, 1.0e3],
            preload: 5.0,
            clamp_force: [1.0, 50.0],
            margin_fraction: 0.5,
            sigma_fraction: 0.5,
            valid_ms: 1000,
        }
    }
}

/// One part of the planner's catalog.
#[derive(Clone, Debug, Deserialize)]
pub struct PartEntry {
    /// Part id.
    pub id: u32,
    /// Name.
    #[serde(default)]
    pub name: String,
    /// The nominal grasp (contacts and model) on the part.
    pub grasp: GraspIn,
    /// Thresholds and bands.
    #[serde(default)]
    pub plan: PlanParams,
}

/// Counters of a planner run.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Stats {
    /// Request frames received.
    pub requests: u64,
    /// Plans sent.
    pub plans: u64,
    /// Plans answered from the cache.
    pub cache_hits: u64,
    /// Heartbeats answered.
    pub heartbeats: u64,
    /// Error answers sent.
    pub errors: u64,
    /// Of those, frames that did not decode.
    pub bad_frames: u64,
    /// Telemetry messages received.
    pub telemetry: u64,
    /// Telemetry messages that did not decode.
    pub telemetry_bad: u64,
    /// Gaps in the telemetry tick sequence (lost messages).
    pub telemetry_dropped: u64,
    /// Controller sessions seen (tick sequence restarted).
    pub telemetry_sessions: u64,
    /// Dead nodes cleaned up.
    pub dead_nodes_cleaned: u64,
}

/// The planner proper: catalog, plan cache, counters. No IPC.
pub struct Planner {
    catalog: HashMap<u32, PartEntry>,
    cache: HashMap<u32, Plan>,
    next_plan_id: u32,
    last_tick: Option<u64>,
    /// Counters.
    pub stats: Stats,
}

fn f32_of(x: f64) -> f32 {
    x as f32
}

fn plan_from_grasp(
    part_id: u32,
    plan_id: u32,
    grasp: &GraspIn,
    params: &PlanParams,
) -> Result<Plan, ErrorCode> {
    let cs = grasp.contacts.as_ref().ok_or(ErrorCode::Unsupported)?;
    if cs.is_empty() || cs.len() > MAX_CONTACTS {
        return Err(ErrorCode::Unsupported);
    }
    let opts = analysis::Options {
        epsilon: false,
        ..analysis::Options::default()
    };
    let r = analysis::analyse(grasp, &opts).map_err(|e| match e {
        GraspError::Invalid(_) => ErrorCode::Unsupported,
        GraspError::Numerical(_) => ErrorCode::Internal,
    })?;
    if r.closure != analysis::Verdict::Form {
        return Err(ErrorCode::NotClosed);
    }
    let margin = r.margin.unwrap_or(0.0);
    let dim = cs.first().map_or(0, |c| c.p.len());
    let mut contacts = heapless::Vec::new();
    for c in cs {
        let mut p = [0.0f32; 3];
        let mut n = [0.0f32; 3];
        for (d, s) in p.iter_mut().zip(&c.p) {
            *d = f32_of(*s);
        }
        for (d, s) in n.iter_mut().zip(&c.n) {
            *d = f32_of(*s);
        }
        contacts
            .push(PlannedContact {
                at: Contact { p, n },
                radius: f32_of(params.region_radius),
                min_cos: f32_of(params.normal_min_cos),
            })
            .map_err(|_| ErrorCode::Unsupported)?;
    }
    let model = match grasp.model {
        ModelIn::Frictionless => Model::Frictionless,
        // The controller rebuilds the cones in fixel's phase: a plan in
        // another phase, or with Dex-Net's soft patch, cannot go on the wire.
        ModelIn::Coulomb {
            mu,
            edges,
            axis: None,
        } => Model::Coulomb {
            mu: f32_of(mu),
            edges,
        },
        ModelIn::SoftFinger {
            mu,
            edges,
            torsion,
            axis: None,
        } => Model::SoftFinger {
            mu: f32_of(mu),
            edges,
            torsion: f32_of(torsion),
        },
        _ => return Err(ErrorCode::Unsupported),
    };
    let plan = Plan {
        part_id,
        plan_id,
        dim: dim as u8,
        model,
        torque_scale: f32_of(r.torque_scale),
        contacts,
        jaw_separation: Band {
            min: f32_of(params.jaw_separation[0]),
            max: f32_of(params.jaw_separation[1]),
        },
        preload: f32_of(params.preload),
        clamp_force: Band {
            min: f32_of(params.clamp_force[0]),
            max: f32_of(params.clamp_force[1]),
        },
        planned_margin: f32_of(margin),
        min_margin: f32_of(margin * params.margin_fraction),
        min_sigma: f32_of(r.sigma_min * params.sigma_fraction),
        valid_ms: params.valid_ms.max(1),
    };
    plan.validate().map_err(|_| ErrorCode::Unsupported)?;
    Ok(plan)
}

fn grasp_of(set: &ContactSet) -> GraspIn {
    let d = usize::from(set.dim);
    GraspIn {
        contacts: Some(
            set.contacts
                .iter()
                .map(|c| ContactIn {
                    p: c.p[..d].iter().map(|x| f64::from(*x)).collect(),
                    n: c.n[..d].iter().map(|x| f64::from(*x)).collect(),
                })
                .collect(),
        ),
        wrenches: None,
        model: match set.model {
            Model::Frictionless => ModelIn::Frictionless,
            Model::Coulomb { mu, edges } => ModelIn::Coulomb {
                mu: f64::from(mu),
                edges,
                axis: None,
            },
            Model::SoftFinger { mu, edges, torsion } => ModelIn::SoftFinger {
                mu: f64::from(mu),
                edges,
                torsion: f64::from(torsion),
                axis: None,
            },
        },
        torque_scale: Some(f64::from(set.torque_scale)),
        torque_scaling: None,
        reference_point: None,
    }
}

impl Planner {
    /// A planner over these parts.
    pub fn new(parts: Vec<PartEntry>) -> Self {
        Planner {
            catalog: parts.into_iter().map(|p| (p.id, p)).collect(),
            cache: HashMap::new(),
            next_plan_id: 1,
            last_tick: None,
            stats: Stats::default(),
        }
    }

    /// Plans in the cache.
    pub fn cached(&self) -> usize {
        self.cache.len()
    }

    fn plan_part(&mut self, part_id: u32, fresh: bool) -> Result<Plan, ErrorCode> {
        if !fresh && let Some(p) = self.cache.get(&part_id) {
            self.stats.cache_hits += 1;
            return Ok(p.clone());
        }
        let entry = self.catalog.get(&part_id).ok_or(ErrorCode::UnknownPart)?;
        let plan = plan_from_grasp(part_id, self.next_plan_id, &entry.grasp, &entry.plan)?;
        self.next_plan_id = self.next_plan_id.wrapping_add(1).max(1);
        self.cache.insert(part_id, plan.clone());
        Ok(plan)
    }

    /// Answers one request frame into `out`; returns the answer's length.
    /// Every input gets an answer: a bad frame gets an error frame (with the
    /// request id when the header could be read, else 0).
    pub fn handle(&mut self, bytes: &[u8], out: &mut [u8; MAX_FRAME]) -> usize {
        self.stats.requests += 1;
        let (request_id, answer) = match wire::decode(bytes) {
            Err(e) => {
                self.stats.bad_frames += 1;
                let id = wire::decode_header(bytes).map_or(0, |(h, _)| h.request_id);
                (id, Err((ErrorCode::BadFrame, e.code())))
            }
            Ok(Frame { request_id, msg }) => (
                request_id,
                match msg {
                    Message::Request(Request::Heartbeat { t_us }) => {
                        self.stats.heartbeats += 1;
                        Ok(Message::Ack(Ack {
                            t_us,
                            cached_plans: self.cache.len().min(u16::MAX as usize) as u16,
                        }))
                    }
                    Message::Request(Request::PlanPart { part_id }) => self
                        .plan_part(part_id, false)
                        .map(Message::Plan)
                        .map_err(|c| (c, 0)),
                    Message::Request(Request::Replan { part_id, .. }) => self
                        .plan_part(part_id, true)
                        .map(Message::Plan)
                        .map_err(|c| (c, 0)),
                    Message::Request(Request::PlanContacts(set)) => {
                        let id = self.next_plan_id;
                        self.next_plan_id = self.next_plan_id.wrapping_add(1).max(1);
                        plan_from_grasp(0, id, &grasp_of(&set), &PlanParams::default())
                            .map(Message::Plan)
                            .map_err(|c| (c, 0))
                    }
                    _ => Err((ErrorCode::NotARequest, 0)),
                },
            ),
        };
        let msg = match answer {
            Ok(m) => {
                if matches!(m, Message::Plan(_)) {
                    self.stats.plans += 1;
                }
                m
            }
            Err((code, detail)) => {
                self.stats.errors += 1;
                Message::Error(ErrorReply { code, detail })
            }
        };
        let f = Frame { request_id, msg };
        match wire::encode(&f, out) {
            Ok(b) => b.len(),
            Err(_) => {
                let f = Frame {
                    request_id,
                    msg: Message::Error(ErrorReply {
                        code: ErrorCode::Internal,
                        detail: 0,
                    }),
                };
                wire::encode(&f, out).map_or(0, |b| b.len())
            }
        }
    }

    /// Takes one telemetry frame: counts it and gaps in the tick sequence.
    pub fn telemetry(&mut self, bytes: &[u8]) {
        match wire::decode(bytes) {
            Ok(Frame {
                msg: Message::Telemetry(t),
                ..
            }) => {
                self.stats.telemetry += 1;
                match self.last_tick {
                    Some(last) if t.tick > last => {
                        self.stats.telemetry_dropped += t.tick - last - 1
                    }
                    _ => self.stats.telemetry_sessions += 1,
                }
                self.last_tick = Some(t.tick);
            }
            _ => self.stats.telemetry_bad += 1,
        }
    }
}

/// Why the planner service could not run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServiceError {
    /// The iceoryx2 domain name is not usable (bad input).
    Domain(String),
    /// iceoryx2 failed to create a node, service or port.
    Ipc(String),
    /// A planner is already serving this domain: two would both answer
    /// every request, and a wrong catalog could answer a controller.
    AlreadyServing(String),
}

impl std::fmt::Display for ServiceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ServiceError::Domain(m) => write!(f, "--domain: {m}"),
            ServiceError::Ipc(m) => write!(f, "iceoryx2: {m}"),
            ServiceError::AlreadyServing(d) => write!(
                f,
                "a planner is already serving the iceoryx2 domain `{d}`: stop it, or give this one another --domain"
            ),
        }
    }
}

impl std::error::Error for ServiceError {}

/// The iceoryx2 configuration of a domain ([`fixel_link::domain_config`]).
pub fn domain_config(domain: Option<&str>) -> Result<Config, ServiceError> {
    fixel_link::domain_config(domain).map_err(|e| ServiceError::Domain(e.0))
}

/// Cleans a domain of one's own that no process uses any more: iceoryx2's
/// dead-node cleanup removes the node and service files of the processes
/// killed in it; what a process killed while it was still creating its node
/// left (files iceoryx2 cannot tell as a dead node's) goes by the domain's
/// prefix, and then [`remove_domain_files`] its shared memory.
pub fn clean_domain(domain: &str) {
    if domain.is_empty() {
        return;
    }
    // iceoryx2 would warn on stderr that it uses its default configuration
    set_log_level_from_env_or(LogLevel::Error);
    if let Ok(config) = domain_config(Some(domain)) {
        if let Ok(node) = NodeBuilder::new().config(&config).create::<ipc::Service>() {
            let _ = node.try_cleanup_dead_nodes();
        }
        let root = config.global.root_path().to_string();
        let _ = remove_prefixed(std::path::Path::new(&root), domain, 2);
    }
    remove_domain_files(domain);
}

/// Removes the files named `prefix…` under `dir`, `depth` levels down,
/// and the directories that this empties (a node's directory is named by
/// its id, not the domain); says whether it removed anything.
fn remove_prefixed(dir: &std::path::Path, prefix: &str, depth: usize) -> bool {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return false;
    };
    let mut removed = false;
    for e in rd.flatten() {
        let path = e.path();
        if e.file_type().is_ok_and(|t| t.is_dir()) {
            if depth > 0 && remove_prefixed(&path, prefix, depth - 1) && depth == 1 {
                let _ = std::fs::remove_dir(&path); // fails unless empty
            }
        } else if e.file_name().to_string_lossy().starts_with(prefix) {
            removed |= std::fs::remove_file(&path).is_ok();
        }
    }
    removed
}

/// Removes every shared-memory file of a domain (`/dev/shm/<prefix>…`):
/// iceoryx2's per-domain node counter, which it keeps by design, and the
/// segments of a process that was killed. Call only for a domain of one's
/// own that no process uses any more (a finished demo's or benchmark's).
pub fn remove_domain_files(domain: &str) {
    if domain.is_empty() {
        return;
    }
    if let Ok(rd) = std::fs::read_dir("/dev/shm") {
        for e in rd.flatten() {
            if e.file_name().to_string_lossy().starts_with(domain) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

fn ipc_err(e: impl std::fmt::Debug) -> ServiceError {
    ServiceError::Ipc(format!("{e:?}"))
}

/// How a polling loop waits after a poll that found nothing.
///
/// iceoryx2 0.10's request/response ports have no wake-up of their own (an
/// event service beside them wakes through a unix datagram socket, a kernel
/// round trip like UDP's), so both ends poll. Pure busy-spinning is not an
/// option on a machine whose cores are shared: a spinning process that holds
/// the core its peer needs has shown 8 ms tails. Both strategies therefore end
/// in `sched_yield`, which hands the core to any runnable peer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Poll {
    /// `std::thread::yield_now` after every empty poll.
    Yield,
    /// Up to this many empty polls separated by one `core::hint::spin_loop`
    /// each, then `yield_now` after every further empty poll.
    SpinThenYield(u32),
}

impl std::str::FromStr for Poll {
    type Err = String;
    /// `yield` or `spin:N`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once(':') {
            None if s == "yield" => Ok(Poll::Yield),
            Some(("spin", n)) => n
                .parse()
                .map(Poll::SpinThenYield)
                .map_err(|_| format!("`{s}`: N in spin:N must be a non-negative integer")),
            _ => Err(format!("`{s}`: expected `yield` or `spin:N`")),
        }
    }
}

impl std::fmt::Display for Poll {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Poll::Yield => write!(f, "yield"),
            Poll::SpinThenYield(n) => write!(f, "spin:{n}"),
        }
    }
}

/// The state of one waiter under a [`Poll`] strategy: how many empty polls
/// in a row it has seen.
#[derive(Clone, Debug)]
pub struct Backoff {
    poll: Poll,
    empty: u32,
}

impl Backoff {
    /// A waiter that has not waited yet.
    pub fn new(poll: Poll) -> Self {
        Backoff { poll, empty: 0 }
    }

    /// Something arrived: the next empty poll starts the strategy afresh.
    pub fn reset(&mut self) {
        self.empty = 0;
    }

    /// After an empty poll: spin once (while the spin budget lasts) or yield.
    pub fn wait(&mut self) {
        match self.poll {
            Poll::SpinThenYield(n) if self.empty < n => {
                self.empty += 1;
                std::hint::spin_loop();
            }
            _ => std::thread::yield_now(),
        }
    }
}

/// How a server loop waits between passes over its ports: by its [`Poll`]
/// while the last message is recent (a 1 kHz controller keeps it so), in
/// short sleeps after that (an idle server takes almost no CPU).
pub struct ServerWait {
    backoff: Backoff,
    last_busy: Instant,
}

impl ServerWait {
    /// How long after the last message the server keeps polling.
    pub const HOT: Duration = Duration::from_millis(5);
    /// The sleep of an idle server.
    pub const IDLE_SLEEP: Duration = Duration::from_micros(100);

    /// A server that was busy just now.
    pub fn new(poll: Poll) -> Self {
        ServerWait {
            backoff: Backoff::new(poll),
            last_busy: Instant::now(),
        }
    }

    /// After one pass over the ports (`busy` if it found anything).
    pub fn pass(&mut self, busy: bool) {
        if busy {
            self.backoff.reset();
            self.last_busy = Instant::now();
        } else if self.last_busy.elapsed() < Self::HOT {
            self.backoff.wait();
        } else {
            std::thread::sleep(Self::IDLE_SLEEP);
        }
    }
}

/// Options of [`serve`].
pub struct ServeOptions {
    /// iceoryx2 domain (resource prefix).
    pub domain: Option<String>,
    /// Stop when this flag is set (besides SIGINT / SIGTERM).
    pub stop: Arc<AtomicBool>,
    /// Called once the services are up.
    pub on_ready: Box<dyn FnOnce() + Send>,
    /// How to wait between polls while traffic is recent.
    pub poll: Poll,
}

/// Runs the planner server until SIGINT / SIGTERM or `stop`. Returns its counters.
pub fn serve(planner: &mut Planner, opts: ServeOptions) -> Result<Stats, ServiceError> {
    let config = domain_config(opts.domain.as_deref())?;
    // dead nodes of killed planners do not count (they are cleaned up below)
    if fixel_link::planner_nodes(&config).alive {
        return Err(ServiceError::AlreadyServing(
            opts.domain.clone().unwrap_or_default(),
        ));
    }
    let node = NodeBuilder::new()
        .name(&NodeName::new(PLANNER_NODE).map_err(ipc_err)?)
        .config(&config)
        .create::<ipc::Service>()
        .map_err(ipc_err)?;
    planner.stats.dead_nodes_cleaned += node.try_cleanup_dead_nodes().cleanups;
    let service = fixel_link::open_plan_service(&node).map_err(ipc_err)?;
    let server = fixel_link::frame_server(&service).map_err(ipc_err)?;
    let telemetry = fixel_link::open_telemetry_service(&node).map_err(ipc_err)?;
    let subscriber = telemetry.subscriber_builder().create().map_err(ipc_err)?;
    (opts.on_ready)();

    let mut out = [0u8; MAX_FRAME];
    let mut wait = ServerWait::new(opts.poll);
    let mut last_housekeeping = Instant::now();
    let mut last_cleanup = Instant::now();
    loop {
        let mut busy = false;
        // Requests: answer every one; a failure to receive or answer one is logged and skipped.
        loop {
            match server.receive() {
                Ok(Some(req)) => {
                    busy = true;
                    let n = planner.handle(req.payload(), &mut out);
                    if let Some(bytes) = out.get(..n)
                        && let Ok(resp) = req.loan_slice_uninit(bytes.len())
                    {
                        let _ = resp.write_from_slice(bytes).send();
                    }
                }
                Ok(None) => break,
                Err(_) => break,
            }
        }
        while let Ok(Some(s)) = subscriber.receive() {
            busy = true;
            planner.telemetry(s.payload());
        }
        let now = Instant::now();
        if now.duration_since(last_housekeeping) >= Duration::from_millis(10) {
            last_housekeeping = now;
            if opts.stop.load(Ordering::Relaxed) || node.wait(Duration::ZERO).is_err() {
                break;
            }
            if now.duration_since(last_cleanup) >= Duration::from_millis(100) {
                last_cleanup = now;
                planner.stats.dead_nodes_cleaned += node.try_cleanup_dead_nodes().cleanups;
            }
        }
        wait.pass(busy);
    }
    Ok(planner.stats.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::grasp::{ContactIn, ModelIn};

    /// Four Coulomb contacts at a regular tetrahedron's corners, pushing to its centre.
    fn tetrahedron(model: ModelIn) -> GraspIn {
        let s = 1.0 / 3f64.sqrt();
        let corners = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]];
        GraspIn {
            contacts: Some(
                corners
                    .iter()
                    .map(|p| ContactIn {
                        p: p.to_vec(),
                        n: p.iter().map(|x| -x).collect(),
                    })
                    .collect(),
            ),
            model,
            ..Default::default()
        }
    }

    /// The controller rebuilds cones in fixel's phase from the wire's
    /// model: a plan in another phase, or with Dex-Net's soft patch, is
    /// refused rather than sent with cones the controller would not match.
    #[test]
    fn plans_the_controller_cannot_rebuild_are_refused() {
        let params = PlanParams::default();
        let coulomb = |axis| ModelIn::Coulomb {
            mu: 0.5,
            edges: 8,
            axis,
        };
        assert!(plan_from_grasp(1, 1, &tetrahedron(coulomb(None)), &params).is_ok());
        let phased = tetrahedron(coulomb(Some([1.0, 0.0, 0.0])));
        assert_eq!(
            plan_from_grasp(1, 1, &phased, &params).err(),
            Some(ErrorCode::Unsupported)
        );
        let patch = tetrahedron(ModelIn::SoftPatch {
            mu: 0.5,
            edges: 8,
            radius: 0.01,
            axis: None,
        });
        assert_eq!(
            plan_from_grasp(1, 1, &patch, &params).err(),
            Some(ErrorCode::Unsupported)
        );
    }
}
