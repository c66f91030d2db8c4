//! The planner service: the host side of [`fixel_core::wire`].
//!
//! - [`plans`]: a catalog part and its planner ([`PartEntry`], [`Planned`])
//!   to the [`Plan`](fixel_core::wire::Plan) a controller checks, by the same
//!   library calls as the CLI's subcommands (rigid grasps, two jaws on a
//!   deformable part, independent regions, v-grips).
//! - [`planner`]: [`Planner`] answers request frames with plan, pending, ack
//!   or error frames (pure, no IPC: testable and benchmarkable on its own);
//!   heavy plans run on its worker thread, plans are cached per part id.
//!
//! - [`catalog`]: a whole catalog planned on all cores, one row per part
//!   (`fixel plan`, the Python package).
//!
//! [`serve`] runs it as an iceoryx2 request/response server on
//! [`fixel_core::wire::SERVICE_PLAN`], subscribes to
//! [`fixel_core::wire::SERVICE_TELEMETRY`] (counting messages
//! and gaps in the tick sequence), takes finished plans in as they land,
//! replans parts whose file changed, cleans up after dead peers
//! (`try_cleanup_dead_nodes`), and keeps going after any malformed frame.

pub mod catalog;
pub mod planner;
pub mod plans;

pub use planner::{PlanTime, Planner, Progress, Stats};
pub use plans::{PartEntry, PlanFailure, PlanParams, Planned};

use fixel_core::wire::{MAX_FRAME, PLANNER_NODE};
use iceoryx2::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The bundled scenario (examples/scenarios/square-block.json).
pub const BUNDLED_SCENARIO: &str = include_str!("../../../examples/scenarios/square-block.json");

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
    let mut last_stat = Instant::now();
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
            if now.duration_since(last_stat) >= Duration::from_millis(500) {
                last_stat = now;
                planner.replan_changed();
            }
        }
        busy |= planner.poll() > 0;
        wait.pass(busy);
    }
    Ok(planner.stats.clone())
}
