//! The planner proper: catalog, plan cache, and a worker thread for the
//! heavy plans (FEM, D-space, region certification). No IPC.
//!
//! A rigid grasp's plan takes microseconds and is computed where it is
//! asked for. A heavy plan never runs on the serving thread: the first
//! request submits it to the worker and is answered [`Pending`], as is
//! every request until it is done; heartbeats and cached plans are
//! answered meanwhile at their usual latency. A heavy plan is computed
//! once per version of its part file: [`Planner::replan_changed`] replans
//! a part whose file changed.

use super::plans::{PartEntry, PlanFailure, PlanParams, grasp_of, plan_entry, plan_from_grasp};
use fixel_core::wire::{
    self, Ack, ErrorCode, ErrorReply, Frame, MAX_FRAME, Message, Pending, Plan, Request,
};
use std::collections::HashMap;
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime};

/// When a controller told [`Pending`] should ask again.
pub const RETRY_MS: u32 = 20;

/// How long one plan took.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PlanTime {
    /// The part.
    pub part_id: u32,
    /// Its plan kind (`grasp`, `jaws`, `regions`, `vgrip`).
    pub kind: &'static str,
    /// Wall time (ms).
    pub ms: f64,
    /// Whether a plan came of it (else the failure was answered with its code).
    pub ok: bool,
    /// The failure's message.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// Counters of a planner run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Stats {
    /// Request frames received.
    pub requests: u64,
    /// Plans sent.
    pub plans: u64,
    /// Plans answered from the cache.
    pub cache_hits: u64,
    /// Requests answered `pending` (their plan was being computed).
    pub pending: u64,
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
    /// Parts replanned because their file changed.
    pub replanned_files: u64,
    /// Heavy plans computed (or failed).
    pub plans_computed: u64,
    /// The heavy plans computed, in the order they finished: the last
    /// [`PLAN_TIMES_KEPT`] (a server that runs for months stays bounded).
    pub plan_times: Vec<PlanTime>,
}

/// How many plan times [`Stats::plan_times`] keeps.
pub const PLAN_TIMES_KEPT: usize = 256;

/// A finished job of the worker.
struct Done {
    part_id: u32,
    kind: &'static str,
    result: Result<Plan, PlanFailure>,
    secs: f64,
}

/// The worker thread and its two channels.
struct Worker {
    jobs: mpsc::Sender<(PartEntry, u32)>,
    done: mpsc::Receiver<Done>,
}

impl Worker {
    /// A thread that plans the entries sent to it, one at a time. A panic in
    /// a planner is caught and answered as an internal failure, so a part
    /// is never left computing for ever.
    fn start() -> Self {
        let (jobs, jobs_rx) = mpsc::channel::<(PartEntry, u32)>();
        let (done_tx, done) = mpsc::channel();
        std::thread::spawn(move || {
            lower_priority();
            for (entry, plan_id) in jobs_rx {
                let t0 = Instant::now();
                let run = std::panic::AssertUnwindSafe(|| plan_entry(&entry, plan_id));
                let result = std::panic::catch_unwind(run).unwrap_or_else(|_| {
                    Err(PlanFailure {
                        code: ErrorCode::Internal,
                        message: "the planner panicked".into(),
                    })
                });
                let d = Done {
                    part_id: entry.id,
                    kind: entry.planned.kind(),
                    result,
                    secs: t0.elapsed().as_secs_f64(),
                };
                if done_tx.send(d).is_err() {
                    break;
                }
            }
        });
        Worker { jobs, done }
    }
}

/// Lowers the calling thread to the lowest priority of the normal
/// schedule (niceness 19 on Linux): a heavy plan then takes the cores only
/// when the serving thread and the controllers leave them. Without it, the
/// worker's time slices showed as 4 ms tails in the cached-plan round trip
/// (`fixel bench-link --while-planning`). Best effort: a platform that
/// refuses keeps the default priority.
fn lower_priority() {
    use thread_priority::{ThreadPriority, set_current_thread_priority};
    let _ = set_current_thread_priority(ThreadPriority::Min);
}

/// Called for every heavy plan finished: its time and how many are still computing.
pub type Progress = Box<dyn FnMut(&PlanTime, usize) + Send>;

/// The planner: catalog, plan cache, counters, the heavy plans' worker.
pub struct Planner {
    catalog: HashMap<u32, PartEntry>,
    cache: HashMap<u32, Plan>,
    computing: HashMap<u32, Instant>,
    failed: HashMap<u32, PlanFailure>,
    /// The part file's modification time when its plan was submitted.
    stamps: HashMap<u32, Option<SystemTime>>,
    worker: Option<Worker>,
    progress: Option<Progress>,
    next_plan_id: u32,
    last_tick: Option<u64>,
    /// Counters.
    pub stats: Stats,
}

fn mtime(entry: &PartEntry) -> Option<SystemTime> {
    let f = entry.planned.file()?;
    std::fs::metadata(f).and_then(|m| m.modified()).ok()
}

impl Planner {
    /// A planner over these parts.
    pub fn new(parts: Vec<PartEntry>) -> Self {
        Planner {
            catalog: parts.into_iter().map(|p| (p.id, p)).collect(),
            cache: HashMap::new(),
            computing: HashMap::new(),
            failed: HashMap::new(),
            stamps: HashMap::new(),
            worker: None,
            progress: None,
            next_plan_id: 1,
            last_tick: None,
            stats: Stats::default(),
        }
    }

    /// Calls `f` for every heavy plan finished (a progress bar).
    pub fn on_progress(&mut self, f: Progress) {
        self.progress = Some(f);
    }

    /// Plans in the cache.
    pub fn cached(&self) -> usize {
        self.cache.len()
    }

    /// Heavy plans being computed.
    pub fn computing(&self) -> usize {
        self.computing.len()
    }

    /// The cached plan of a part, if any.
    pub fn plan_of(&self, part_id: u32) -> Option<&Plan> {
        self.cache.get(&part_id)
    }

    fn take_plan_id(&mut self) -> u32 {
        let id = self.next_plan_id;
        self.next_plan_id = id.wrapping_add(1).max(1);
        id
    }

    /// Submits a heavy part to the worker (if not already computing).
    fn submit(&mut self, part_id: u32) {
        if self.computing.contains_key(&part_id) {
            return;
        }
        let Some(entry) = self.catalog.get(&part_id).cloned() else {
            return;
        };
        self.stamps.insert(part_id, mtime(&entry));
        let id = self.take_plan_id();
        let worker = self.worker.get_or_insert_with(Worker::start);
        if worker.jobs.send((entry, id)).is_ok() {
            self.computing.insert(part_id, Instant::now());
        }
    }

    /// Submits every heavy plan of the catalog (`fixel serve` at start).
    pub fn precompute(&mut self) -> usize {
        let mut heavy: Vec<u32> = (self.catalog.iter())
            .filter(|(_, e)| e.planned.file().is_some())
            .map(|(id, _)| *id)
            .collect();
        heavy.sort_unstable();
        for id in &heavy {
            self.submit(*id);
        }
        heavy.len()
    }

    /// Takes the worker's finished plans into the cache; returns how many.
    pub fn poll(&mut self) -> usize {
        let mut n = 0;
        while let Some(d) = self.worker.as_ref().and_then(|w| w.done.try_recv().ok()) {
            n += 1;
            self.computing.remove(&d.part_id);
            let t = PlanTime {
                part_id: d.part_id,
                kind: d.kind,
                ms: d.secs * 1e3,
                ok: d.result.is_ok(),
                error: d.result.as_ref().err().map(|e| e.message.clone()),
            };
            let stale = (self.catalog.get(&d.part_id))
                .is_some_and(|e| self.stamps.get(&d.part_id).is_some_and(|s| mtime(e) != *s));
            match d.result {
                // The file changed while it was planned: plan it again.
                _ if stale => {
                    self.cache.remove(&d.part_id);
                    self.submit(d.part_id);
                    self.stats.replanned_files += 1;
                }
                Ok(p) => {
                    self.failed.remove(&d.part_id);
                    self.cache.insert(d.part_id, p);
                }
                Err(e) => {
                    self.failed.insert(d.part_id, e);
                }
            }
            let left = self.computing.len();
            if let Some(f) = self.progress.as_mut() {
                f(&t, left);
            }
            self.stats.plans_computed += 1;
            if self.stats.plan_times.len() == PLAN_TIMES_KEPT {
                self.stats.plan_times.remove(0);
            }
            self.stats.plan_times.push(t);
        }
        n
    }

    /// Waits (polling) until no plan is being computed or `timeout` passed;
    /// says whether all are done.
    pub fn wait(&mut self, timeout: Duration) -> bool {
        let t0 = Instant::now();
        loop {
            self.poll();
            if self.computing.is_empty() {
                return true;
            }
            if t0.elapsed() > timeout {
                return false;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Replans the parts whose file changed since their plan was submitted;
    /// returns how many.
    pub fn replan_changed(&mut self) -> usize {
        let changed: Vec<u32> = (self.stamps.iter())
            .filter(|(id, stamp)| self.catalog.get(id).is_some_and(|e| mtime(e) != **stamp))
            .map(|(id, _)| *id)
            .collect();
        for id in &changed {
            if self.computing.contains_key(id) {
                continue; // its result is stale: resubmitted when it lands ([`Planner::poll`])
            }
            self.cache.remove(id);
            self.failed.remove(id);
            self.submit(*id);
            self.stats.replanned_files += 1;
        }
        changed.len()
    }

    /// The answer to a plan request for a catalog part: its plan, `pending`,
    /// or the failure's code. `fresh` (a replan) recomputes a rigid grasp
    /// and retries a failed heavy plan; a heavy plan's cache stays valid
    /// while its part file is unchanged.
    fn plan_part(&mut self, part_id: u32, fresh: bool) -> Result<Message, ErrorCode> {
        self.poll();
        let entry = self.catalog.get(&part_id).ok_or(ErrorCode::UnknownPart)?;
        let heavy = entry.planned.file().is_some();
        if (!fresh || heavy)
            && let Some(p) = self.cache.get(&part_id)
        {
            self.stats.cache_hits += 1;
            return Ok(Message::Plan(p.clone()));
        }
        if let Some(since) = self.computing.get(&part_id) {
            self.stats.pending += 1;
            return Ok(Message::Pending(Pending {
                part_id,
                retry_ms: RETRY_MS,
                elapsed_ms: since.elapsed().as_millis().min(u128::from(u32::MAX)) as u32,
            }));
        }
        if let Some(f) = self.failed.get(&part_id) {
            if !fresh {
                return Err(f.code);
            }
            self.failed.remove(&part_id);
        }
        if heavy {
            self.submit(part_id);
            self.stats.pending += 1;
            return Ok(Message::Pending(Pending {
                part_id,
                retry_ms: RETRY_MS,
                elapsed_ms: 0,
            }));
        }
        let entry = entry.clone();
        let id = self.take_plan_id();
        let plan = plan_entry(&entry, id).map_err(|e| e.code)?;
        self.cache.insert(part_id, plan.clone());
        Ok(Message::Plan(plan))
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
            Ok(Frame { request_id, msg }) => (request_id, self.answer(msg)),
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

    /// The answer to one decoded message.
    fn answer(&mut self, msg: Message) -> Result<Message, (ErrorCode, u16)> {
        let code = |c| (c, 0);
        match msg {
            Message::Request(Request::Heartbeat { t_us }) => {
                self.stats.heartbeats += 1;
                Ok(Message::Ack(Ack {
                    t_us,
                    cached_plans: self.cache.len().min(u16::MAX as usize) as u16,
                }))
            }
            Message::Request(Request::PlanPart { part_id }) => {
                self.plan_part(part_id, false).map_err(code)
            }
            Message::Request(Request::Replan { part_id, .. }) => {
                self.plan_part(part_id, true).map_err(code)
            }
            Message::Request(Request::PlanContacts(set)) => {
                let id = self.take_plan_id();
                plan_from_grasp((0, id), &grasp_of(&set), &PlanParams::default())
                    .map(Message::Plan)
                    .map_err(|e| code(e.code))
            }
            _ => Err(code(ErrorCode::NotARequest)),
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
