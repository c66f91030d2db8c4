//! fixel-firmware-sim: a process that behaves like gripper controller firmware.
//!
//! * [`Scenario`]: what is simulated (the part id to ask the planner for, the
//!   gripper, sensor noise, the faults to inject, the loop rate and deadlines).
//!   Read once at start-up; the only place that allocates.
//! * [`Controller`]: the firmware proper. Fixed-size state, no heap; every
//!   decision is made by fixel-core in `f32` (`closure`, `singular_values`):
//!   the state machine idle → approach → grasp → hold, and **safe** with a
//!   [`SafeReason`] when a check fails or the link to the planner is lost.
//! * [`Sensors`]: the simulated world: jaws, clamp force and sensed contacts
//!   (the plan's contacts plus noise and injected faults).
//!
//! The iceoryx2 link lives in the binary (`main.rs`); [`Controller::tick`]
//! only sees a [`LinkView`], so it runs the same in a test without processes.

use fixel_core::wire::{Checks, Contact, MAX_CONTACTS, Plan, SafeReason, Spec, State, Telemetry};
use serde::Deserialize;

/// Wrench capacity of the controller: 8 contacts × 8 cone edges.
pub const WRENCHES: usize = 64;

/// One injected fault.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum Fault {
    /// From `at_ms` on, contact `contact` slides with `velocity` (units / s).
    Drift {
        /// Start time (ms since the start of the run).
        at_ms: u64,
        /// Contact index.
        contact: usize,
        /// Velocity of the contact point.
        velocity: [f32; 3],
    },
    /// From `at_ms` on, contact `contact` is no longer sensed.
    LoseContact {
        /// Start time.
        at_ms: u64,
        /// Contact index.
        contact: usize,
    },
    /// From `at_ms` on, the clamp force reads `force`.
    ForceSpike {
        /// Start time.
        at_ms: u64,
        /// Force read.
        force: f32,
    },
    /// From `at_ms` on, the jaw servo runs away: the jaws close towards
    /// `separation` at `speed` (units / s), whatever the controller commands.
    Squeeze {
        /// Start time.
        at_ms: u64,
        /// Where the jaws end.
        separation: f32,
        /// How fast they get there.
        speed: f32,
    },
}

/// The simulated gripper.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    /// Jaw separation when open.
    pub open_separation: f32,
    /// Jaw speed while approaching (units / s).
    pub speed: f32,
    /// Force ramp while grasping (force / s).
    pub force_rate: f32,
    /// Longest time the grasp may take to pass its checks (ms).
    #[serde(default = "default_grasp_timeout")]
    pub grasp_timeout_ms: u64,
}

fn default_grasp_timeout() -> u64 {
    500
}

/// Sensor noise (uniform, zero mean, this half-width … as a sum of 4 uniforms).
#[derive(Clone, Debug, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// Contact point noise (units).
    #[serde(default)]
    pub position: f32,
    /// Contact normal noise (before renormalization).
    #[serde(default)]
    pub normal: f32,
    /// Clamp force noise.
    #[serde(default)]
    pub force: f32,
    /// Seed of the noise generator.
    #[serde(default)]
    pub seed: u64,
}

/// The part the controller asks the planner for (the planner holds the
/// geometry in its catalog, which `fixel serve --catalog` reads from the same file).
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct PartRef {
    /// Part id.
    pub id: u32,
}

/// A scenario file (JSON). Unknown top-level fields (such as the planner's
/// `part.grasp`) are the planner's business and ignored here.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct Scenario {
    /// Name.
    #[serde(default)]
    pub name: String,
    /// The part.
    pub part: PartRef,
    /// The gripper.
    pub gripper: Gripper,
    /// Sensor noise.
    #[serde(default)]
    pub noise: Noise,
    /// Faults to inject.
    #[serde(default)]
    pub faults: Vec<Fault>,
    /// Control loop rate (Hz).
    #[serde(default = "default_rate")]
    pub rate_hz: u32,
    /// Run length (ms).
    #[serde(default = "default_run")]
    pub run_ms: u64,
    /// The planner must answer within this (ms), or the controller goes safe.
    #[serde(default = "default_deadline")]
    pub deadline_ms: u64,
    /// The first plan must come within this (ms) of the start, or the
    /// controller goes safe (`plan_late`) until it comes.
    #[serde(default = "default_plan_deadline")]
    pub plan_deadline_ms: u64,
}

fn default_plan_deadline() -> u64 {
    5000
}

fn default_rate() -> u32 {
    1000
}
fn default_run() -> u64 {
    2000
}
fn default_deadline() -> u64 {
    50
}

impl Scenario {
    /// Checks the ranges the controller relies on.
    pub fn validate(&self) -> Result<(), String> {
        if !(1..=20_000).contains(&self.rate_hz) {
            return Err(format!("rate_hz: {} not in 1..=20000", self.rate_hz));
        }
        let g = &self.gripper;
        for (name, v) in [
            ("gripper.open_separation", g.open_separation),
            ("gripper.speed", g.speed),
            ("gripper.force_rate", g.force_rate),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name}: must be finite and > 0"));
            }
        }
        let n = &self.noise;
        for (name, v) in [
            ("noise.position", n.position),
            ("noise.normal", n.normal),
            ("noise.force", n.force),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name}: must be finite and >= 0"));
            }
        }
        if self.faults.len() > 16 {
            return Err("faults: at most 16".into());
        }
        for f in &self.faults {
            match f {
                Fault::Drift { contact, .. } | Fault::LoseContact { contact, .. }
                    if *contact >= MAX_CONTACTS =>
                {
                    return Err(format!("faults: contact {contact} >= {MAX_CONTACTS}"));
                }
                Fault::Squeeze {
                    separation, speed, ..
                } if !(separation.is_finite()
                    && *separation >= 0.0
                    && speed.is_finite()
                    && *speed > 0.0) =>
                {
                    return Err("faults: squeeze needs separation >= 0 and speed > 0".into());
                }
                _ => {}
            }
        }
        Ok(())
    }
}

/// A small deterministic generator (xorshift64*), no heap, no trigonometry.
#[derive(Clone, Copy, Debug)]
pub struct Rng(u64);

impl Rng {
    /// Seeded (0 is mapped to a fixed non-zero seed).
    pub fn new(seed: u64) -> Self {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15 | 1)
    }
    /// Uniform in [-1, 1).
    pub fn uniform(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40; // 24 bits
        (x as f32) / 8_388_608.0 - 1.0
    }
    /// Roughly Gaussian noise of this scale (mean of 4 uniforms, in [-s, s]).
    pub fn noise(&mut self, s: f32) -> f32 {
        if s == 0.0 {
            return 0.0;
        }
        s * (self.uniform() + self.uniform() + self.uniform() + self.uniform()) * 0.25
    }
}

/// What the controller knows about its link to the planner this tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkView {
    /// The planner missed its deadline (no answer within `deadline_ms`), not yet recovered.
    pub deadline_missed: bool,
    /// The planner's process is gone (no live planner node).
    pub planner_gone: bool,
    /// The planner rejected the last plan request.
    pub rejected: bool,
    /// No plan came within the scenario's plan deadline (not yet recovered).
    pub plan_late: bool,
}

/// The simulated world the controller's sensors read.
#[derive(Clone, Debug)]
pub struct Sensors {
    /// Current jaw separation.
    pub jaw: f32,
    /// Current commanded clamp force.
    pub force: f32,
    /// Offsets of each contact from its planned point, accumulated by drift faults.
    pub drift: [[f32; 3]; MAX_CONTACTS],
    rng: Rng,
    noise: Noise,
    faults: heapless::Vec<Fault, 16>,
}

impl Sensors {
    /// Sensors for a scenario.
    pub fn new(s: &Scenario) -> Self {
        let mut faults = heapless::Vec::new();
        for f in s.faults.iter().take(16) {
            let _ = faults.push(f.clone());
        }
        Sensors {
            jaw: s.gripper.open_separation,
            force: 0.0,
            drift: [[0.0; 3]; MAX_CONTACTS],
            rng: Rng::new(s.noise.seed),
            noise: s.noise.clone(),
            faults,
        }
    }

    /// Advances drift and squeeze faults by `dt` seconds at time `t_ms`.
    fn advance(&mut self, t_ms: u64, dt: f32) {
        for f in &self.faults {
            if let Fault::Squeeze {
                at_ms,
                separation,
                speed,
            } = f
                && t_ms >= *at_ms
                && self.jaw > *separation
            {
                self.jaw = (self.jaw - speed * dt).max(*separation);
            }
            if let Fault::Drift {
                at_ms,
                contact,
                velocity,
            } = f
                && t_ms >= *at_ms
                && let Some(d) = self.drift.get_mut(*contact)
            {
                for (x, v) in d.iter_mut().zip(velocity) {
                    *x += v * dt;
                }
            }
        }
    }

    /// The sensed clamp force.
    fn sensed_force(&mut self, t_ms: u64) -> f32 {
        for f in &self.faults {
            if let Fault::ForceSpike { at_ms, force } = f
                && t_ms >= *at_ms
            {
                return *force;
            }
        }
        (self.force + self.rng.noise(self.noise.force)).max(0.0)
    }

    /// Senses the contacts: the plan's contacts (then a sheet's supports,
    /// pressing up under it), offset by drift and noise, minus lost ones.
    fn sense(&mut self, t_ms: u64, plan: &Plan, out: &mut heapless::Vec<Contact, MAX_CONTACTS>) {
        out.clear();
        let under = match &plan.spec {
            Spec::Sheet { supports, .. } => supports.as_slice(),
            _ => &[],
        };
        let supports = under.iter().map(|q| Contact {
            p: [q[0], q[1], 0.0],
            n: [0.0, 0.0, 1.0],
        });
        let planned = plan.contacts.iter().map(|pc| pc.at).chain(supports);
        for (i, at) in planned.enumerate() {
            let lost = self.faults.iter().any(|f| {
                matches!(f, Fault::LoseContact { at_ms, contact } if t_ms >= *at_ms && *contact == i)
            });
            if lost {
                continue;
            }
            let d = self.drift.get(i).copied().unwrap_or([0.0; 3]);
            let planar = plan.dim == 2 && i < plan.contacts.len();
            let mut c = at;
            let (sp, sn) = (self.noise.position, self.noise.normal);
            for k in 0..3 {
                if planar && k == 2 {
                    break;
                }
                if let (Some(p), Some(n), Some(dk)) = (c.p.get_mut(k), c.n.get_mut(k), d.get(k)) {
                    *p += *dk + self.rng.noise(sp);
                    *n += self.rng.noise(sn);
                }
            }
            let l = (c.n[0] * c.n[0] + c.n[1] * c.n[1] + c.n[2] * c.n[2]).sqrt();
            if l > 0.0 {
                for n in c.n.iter_mut() {
                    *n /= l;
                }
            }
            let _ = out.push(c);
        }
    }
}

/// One tick's result for the binary to act on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickOut {
    /// The state after the tick.
    pub state: State,
    /// A state change this tick: (from, to, reason).
    pub transition: Option<(State, State, SafeReason)>,
    /// The controller wants a (new) plan.
    pub wants_plan: bool,
}

/// The controller: fixed-size state, no heap.
#[derive(Clone, Debug)]
pub struct Controller {
    /// Current state.
    pub state: State,
    /// Why safe.
    pub reason: SafeReason,
    /// The plan in use.
    pub plan: Option<Plan>,
    /// Tick (ms) at which the plan was received.
    plan_at_ms: u64,
    /// When the current state was entered (ms).
    state_since_ms: u64,
    /// Ticks run.
    pub ticks: u64,
    /// Ticks spent in each state ([`State::index`]).
    pub ticks_in: [u64; 5],
    /// Smallest margin t* seen while holding (f32::INFINITY: never held).
    pub worst_margin: f32,
    /// Check failures (safety violations) seen.
    pub safety_violations: u32,
    /// The last tick's checks.
    pub checks: Checks,
    /// The last tick's sensed contacts.
    pub sensed: heapless::Vec<Contact, MAX_CONTACTS>,
    dt: f32,
    gripper: Gripper,
}

/// Where the approach ends: where the jaws touch a deformable part (σ0),
/// else the top of the plan's separation band.
fn approach_end(plan: &Plan) -> f32 {
    match &plan.spec {
        Spec::Jaws(j) => j.sigma0,
        _ => plan.jaw_separation.max,
    }
}

/// The per-tick checks of the plan, by fixel-core in f32
/// ([`fixel_core::check::check`]): what the plan's spec promises, and (when
/// `holding`) the clamp force and jaw bands. Returns the checks and the
/// first failure.
pub fn check_grasp(
    plan: &Plan,
    sensed: &[Contact],
    force: f32,
    jaw: f32,
    holding: bool,
) -> (Checks, SafeReason) {
    let s = fixel_core::check::Sensed {
        contacts: sensed,
        force,
        jaw,
    };
    fixel_core::check::check::<WRENCHES>(plan, &s, holding)
}

impl Controller {
    /// A controller for a scenario (in idle, no plan).
    pub fn new(s: &Scenario) -> Self {
        Controller {
            state: State::Idle,
            reason: SafeReason::None,
            plan: None,
            plan_at_ms: 0,
            state_since_ms: 0,
            ticks: 0,
            ticks_in: [0; 5],
            worst_margin: f32::INFINITY,
            safety_violations: 0,
            checks: Checks::default(),
            sensed: heapless::Vec::new(),
            dt: 1.0 / s.rate_hz.max(1) as f32,
            gripper: s.gripper.clone(),
        }
    }

    /// Installs a plan received at `now_ms` (replaces the previous one).
    pub fn set_plan(&mut self, plan: Plan, now_ms: u64) {
        self.plan = Some(plan);
        self.plan_at_ms = now_ms;
    }

    /// Whether the plan in use has expired at `now_ms`.
    pub fn plan_expired(&self, now_ms: u64) -> bool {
        match &self.plan {
            Some(p) => now_ms.saturating_sub(self.plan_at_ms) > u64::from(p.valid_ms),
            None => false,
        }
    }

    /// Whether a fresh plan should be requested (none yet, or half its validity used).
    pub fn wants_plan(&self, now_ms: u64) -> bool {
        match &self.plan {
            None => true,
            Some(p) => now_ms.saturating_sub(self.plan_at_ms) * 2 > u64::from(p.valid_ms),
        }
    }

    fn go(
        &mut self,
        to: State,
        reason: SafeReason,
        now_ms: u64,
    ) -> Option<(State, State, SafeReason)> {
        if self.state == to && self.reason == reason {
            return None;
        }
        let from = self.state;
        self.state = to;
        self.reason = reason;
        self.state_since_ms = now_ms;
        if reason.is_check_failure() {
            self.safety_violations = self.safety_violations.saturating_add(1);
        }
        Some((from, to, reason))
    }

    /// One control tick at `now_ms`: reads the sensors, runs the checks, moves between states.
    pub fn tick(&mut self, now_ms: u64, link: LinkView, world: &mut Sensors) -> TickOut {
        self.ticks += 1;
        if let Some(t) = self.ticks_in.get_mut(self.state.index()) {
            *t += 1;
        }
        world.advance(now_ms, self.dt);
        let mut transition = None;
        let link_reason = if link.planner_gone {
            SafeReason::PlannerGone
        } else if link.deadline_missed {
            SafeReason::PlannerDeadline
        } else if link.rejected {
            SafeReason::PlanRejected
        } else if link.plan_late {
            SafeReason::PlanLate
        } else if self.plan_expired(now_ms) {
            SafeReason::PlanExpired
        } else {
            SafeReason::None
        };
        let latched = self.state == State::Safe && self.reason.is_check_failure();
        // Link problems send every state to safe, idle included: a
        // controller waiting for its plan says why it cannot get one.
        if link_reason != SafeReason::None
            && !latched
            && (self.state != State::Safe || self.reason != link_reason)
        {
            transition = self.go(State::Safe, link_reason, now_ms);
        }
        let Some(plan) = self.plan.clone() else {
            // No plan yet: wait in idle (jaws open) once the link is well again.
            if self.state == State::Safe && !latched && link_reason == SafeReason::None {
                transition = self.go(State::Idle, SafeReason::None, now_ms);
            }
            return TickOut {
                state: self.state,
                transition,
                wants_plan: true,
            };
        };
        let dt = self.dt;
        match self.state {
            State::Idle => {
                if link_reason == SafeReason::None {
                    transition = self.go(State::Approach, SafeReason::None, now_ms);
                }
                self.sensed.clear();
                self.checks = Checks::default();
            }
            State::Approach => {
                let touch = approach_end(&plan);
                world.jaw = (world.jaw - self.gripper.speed * dt).max(touch);
                if world.jaw <= touch {
                    if !matches!(plan.spec, Spec::Jaws(_)) {
                        world.jaw = 0.5 * (plan.jaw_separation.min + plan.jaw_separation.max);
                    }
                    transition = self.go(State::Grasp, SafeReason::None, now_ms);
                }
            }
            State::Grasp | State::Hold | State::Safe => {
                let squeezed = match &plan.spec {
                    // A deformable part: the jaws squeeze it to σ*, and its
                    // stiffness gives the force.
                    Spec::Jaws(j) => {
                        if self.state == State::Grasp && world.jaw > j.sigma_star {
                            world.jaw = (world.jaw - self.gripper.speed * dt).max(j.sigma_star);
                        }
                        world.force = (j.stiffness * (j.sigma0 - world.jaw)).max(0.0);
                        world.jaw <= j.sigma_star
                    }
                    _ => {
                        if self.state == State::Grasp {
                            world.force =
                                (world.force + self.gripper.force_rate * dt).min(plan.preload);
                        }
                        world.force >= plan.preload
                    }
                };
                let force = world.sensed_force(now_ms);
                let mut sensed = core::mem::take(&mut self.sensed);
                world.sense(now_ms, &plan, &mut sensed);
                let holding = self.state == State::Hold;
                let (ck, fail) = check_grasp(&plan, &sensed, force, world.jaw, holding);
                self.sensed = sensed;
                self.checks = ck;
                match self.state {
                    State::Hold => {
                        self.worst_margin = self.worst_margin.min(ck.margin);
                        if fail != SafeReason::None {
                            transition = self.go(State::Safe, fail, now_ms);
                        }
                    }
                    State::Grasp => {
                        let timeout = now_ms.saturating_sub(self.state_since_ms)
                            > self.gripper.grasp_timeout_ms;
                        if fail == SafeReason::None && squeezed {
                            transition = self.go(State::Hold, SafeReason::None, now_ms);
                        } else if fail != SafeReason::None && timeout {
                            transition = self.go(State::Safe, fail, now_ms);
                        }
                    }
                    _ => {
                        // Safe: a link problem that has cleared returns to grasp (re-check
                        // before holding again); a failed check stays latched.
                        if !self.reason.is_check_failure() && link_reason == SafeReason::None {
                            // Back to where the link problem interrupted: finish the
                            // approach if the jaws are still open, else re-grasp.
                            let to = if world.jaw > approach_end(&plan) {
                                State::Approach
                            } else {
                                State::Grasp
                            };
                            transition = self.go(to, SafeReason::None, now_ms);
                        }
                    }
                }
            }
        }
        TickOut {
            state: self.state,
            transition,
            wants_plan: self.wants_plan(now_ms),
        }
    }

    /// The telemetry message of the current tick.
    pub fn telemetry(&self, world: &Sensors, deadline_misses: u32) -> Telemetry {
        Telemetry {
            tick: self.ticks,
            state: self.state,
            reason: if self.state == State::Safe {
                self.reason
            } else {
                SafeReason::None
            },
            plan_id: self.plan.as_ref().map_or(0, |p| p.plan_id),
            jaw: if world.jaw.is_finite() {
                world.jaw.max(0.0)
            } else {
                0.0
            },
            sensed: self.sensed.clone(),
            checks: self.checks,
            deadline_misses,
        }
    }
}

/// A fixed-bin latency histogram (0.1 µs bins up to 2 ms, then one overflow bin).
#[derive(Clone)]
pub struct Histogram {
    bins: [u32; 20_001],
    /// Samples recorded.
    pub count: u64,
    /// Largest sample (µs).
    pub max_us: f64,
}

impl Default for Histogram {
    fn default() -> Self {
        Histogram {
            bins: [0; 20_001],
            count: 0,
            max_us: 0.0,
        }
    }
}

impl Histogram {
    /// Records a sample in µs.
    pub fn record(&mut self, us: f64) {
        let i = ((us * 10.0) as usize).min(20_000);
        if let Some(b) = self.bins.get_mut(i) {
            *b += 1;
        }
        self.count += 1;
        self.max_us = self.max_us.max(us);
    }
    /// The q-quantile (0..=1) in µs (upper edge of its bin), `None` when empty.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        if self.count == 0 {
            return None;
        }
        let rank = ((q * self.count as f64).ceil() as u64).clamp(1, self.count);
        let mut acc = 0u64;
        for (i, b) in self.bins.iter().enumerate() {
            acc += u64::from(*b);
            if acc >= rank {
                return Some(if i == 20_000 {
                    self.max_us
                } else {
                    (i + 1) as f64 / 10.0
                });
            }
        }
        Some(self.max_us)
    }
}

/// Seconds per state from tick counts.
pub fn state_seconds(ticks_in: &[u64; 5], rate_hz: u32) -> [(&'static str, f64); 5] {
    let mut out = [("", 0.0); 5];
    for ((o, s), t) in out.iter_mut().zip(State::ALL).zip(ticks_in) {
        *o = (s.name(), *t as f64 / f64::from(rate_hz.max(1)));
    }
    out
}

/// A counting global allocator: the binary and the tests install it to prove
/// that the control loop makes no heap allocation.
#[allow(unsafe_code)]
pub mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::sync::atomic::{AtomicU64, Ordering};

    /// Allocations (and reallocations) made so far by the process.
    pub static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

    std::thread_local! {
        /// Allocations made so far by this thread (a const-initialized Cell:
        /// touching it never allocates, so it is safe inside the allocator).
        static THREAD_ALLOCATIONS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    }

    fn note() {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        let _ = THREAD_ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
    }

    /// Delegates to the system allocator and counts.
    pub struct Counting;

    // SAFETY: every call is forwarded unchanged to `System`, which upholds the
    // GlobalAlloc contract; the counter is a relaxed atomic with no other effect.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, l: Layout) -> *mut u8 {
            note();
            // SAFETY: forwarded with the caller's layout.
            unsafe { System.alloc(l) }
        }
        unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
            // SAFETY: `p` was allocated by `System` with layout `l`.
            unsafe { System.dealloc(p, l) }
        }
        unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
            note();
            // SAFETY: forwarded with the caller's layout.
            unsafe { System.alloc_zeroed(l) }
        }
        unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
            note();
            // SAFETY: forwarded unchanged.
            unsafe { System.realloc(p, l, n) }
        }
    }

    /// Allocations so far, by all threads of the process.
    pub fn count() -> u64 {
        ALLOCATIONS.load(Ordering::Relaxed)
    }

    /// Allocations so far by the calling thread (what a test of one loop
    /// must use: the test harness runs other tests on other threads).
    pub fn thread_count() -> u64 {
        THREAD_ALLOCATIONS.try_with(|c| c.get()).unwrap_or(0)
    }
}
