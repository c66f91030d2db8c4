//! The controller link protocol: what a controller and the planner say to each other.
//!
//! Every message travels as one **frame** of at most [`MAX_FRAME`] bytes:
//!
//! ```text
//! frame  = header body
//! header = version: u16 (varint)  kind: u8 (the Kind code, one byte)  request_id: u32 (varint)
//! body   = the postcard encoding of the struct that `kind` names
//! ```
//!
//! All encodings are [postcard] (varint integers, little-endian `f32`, length-
//! prefixed `heapless::Vec`s, enum discriminants as varints). The header is
//! decoded first, so a frame of another protocol version is rejected as
//! [`WireError::Version`] whatever its body looks like.
//!
//! [`decode`] accepts any byte string and answers either a [`Frame`] whose
//! every field is in range (finite numbers, unit normals, bounded counts,
//! ordered bands, …) or a typed [`WireError`]; it never panics. [`encode`]
//! applies the same validation, so a peer never sends what it would reject.
//!
//! A [`Plan`] says what the controller checks by its [`Spec`]: a rigid grasp
//! (closure and margin of the sensed contacts, each near its planned point),
//! four contacts in independent boundary [`Arc`]s, a deformable part between
//! two [`Jaws`] (separation and force bands, the elastic limit), a
//! [`VGrip`] (both jaws seated at their vertices), or a designed fixture
//! whose supports must stay in contact. A heavy plan that the
//! planner is still computing is answered with [`Pending`].
//!
//! Transport: the frames are sent as `[u8]` slices over iceoryx2, on the
//! services named by [`SERVICE_PLAN`] (request/response: [`Request`] in,
//! [`Plan`], [`Pending`], [`Ack`] or [`ErrorReply`] out) and [`SERVICE_TELEMETRY`]
//! (publish/subscribe: [`Telemetry`] from the controller). This crate never
//! depends on iceoryx2: the constants are all the two sides have to agree on.

use serde::{Deserialize, Serialize};

/// Protocol version carried in every header. Bumped on any incompatible change
/// (2: the header's kind is the documented [`Kind`] code, no longer the variant index;
/// 3: plans carry a [`Spec`], the [`Pending`] answer, five more [`SafeReason`]s).
pub const PROTOCOL_VERSION: u16 = 3;

/// Largest frame, header included, in bytes. Both ends size their buffers with it.
pub const MAX_FRAME: usize = 512;

/// Most contacts in a plan, a request or a telemetry message.
pub const MAX_CONTACTS: usize = 8;

/// Most points of one region [`Arc`].
pub const MAX_ARC_POINTS: usize = 8;

/// Most support points of a sheet-metal fixture ([`Spec::Sheet`]).
pub const MAX_SUPPORTS: usize = 4;

/// Request/response service: requests from controllers, plans / acks / errors back.
pub const SERVICE_PLAN: &str = "fixel/planner/plan";

/// Publish/subscribe service: telemetry from controllers.
pub const SERVICE_TELEMETRY: &str = "fixel/controller/telemetry";

/// iceoryx2 node name of the planner (`fixel serve`): controllers look for it to tell a dead planner from a slow one.
pub const PLANNER_NODE: &str = "fixel-planner";

/// iceoryx2 node name of a controller.
pub const CONTROLLER_NODE: &str = "fixel-controller";

/// Service limits both ends must create / open the services with.
pub mod limits {
    /// Clients (controllers, benchmarks, probes) of the plan service.
    pub const MAX_CLIENTS: usize = 8;
    /// Servers of the plan service (a restarted planner needs a second slot while the dead one is cleaned up).
    pub const MAX_SERVERS: usize = 4;
    /// Outstanding requests per client.
    pub const MAX_ACTIVE_REQUESTS: usize = 4;
    /// Nodes that may use one service.
    pub const MAX_NODES: usize = 16;
    /// Telemetry samples buffered per subscriber (one second at 1 kHz).
    pub const TELEMETRY_BUFFER: usize = 1024;
    /// Telemetry publishers and subscribers.
    pub const TELEMETRY_PORTS: usize = 8;
}

/// Largest coordinate magnitude accepted anywhere (positions, lengths), in the scenario's units.
pub const MAX_COORD: f32 = 1.0e6;
/// Largest force accepted anywhere.
pub const MAX_FORCE: f32 = 1.0e6;
/// Tolerance on ‖n‖ = 1 for normals (the same as fixel-core's contact validation).
pub const NORMAL_TOL: f32 = 1.0e-3;

/// What a frame holds. On the wire it is the one-byte code declared here
/// (requests 1–4, answers 16–18, telemetry 32, errors 48), not the variant index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// [`Request::PlanPart`].
    PlanPart = 1,
    /// [`Request::PlanContacts`].
    PlanContacts = 2,
    /// [`Request::Replan`].
    Replan = 3,
    /// [`Request::Heartbeat`].
    Heartbeat = 4,
    /// [`Plan`].
    Plan = 16,
    /// [`Ack`] (answer to a heartbeat).
    Ack = 17,
    /// [`Pending`] (the plan is still being computed).
    Pending = 18,
    /// [`Telemetry`].
    Telemetry = 32,
    /// [`ErrorReply`].
    Error = 48,
}

impl Kind {
    /// The code this kind has on the wire.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The kind with this wire code, if any.
    pub const fn from_code(code: u8) -> Option<Kind> {
        Some(match code {
            1 => Kind::PlanPart,
            2 => Kind::PlanContacts,
            3 => Kind::Replan,
            4 => Kind::Heartbeat,
            16 => Kind::Plan,
            17 => Kind::Ack,
            18 => Kind::Pending,
            32 => Kind::Telemetry,
            48 => Kind::Error,
            _ => return None,
        })
    }
}

// By hand, not derived: the derive would put the variant index on the wire,
// and the documented codes are the contract.
impl Serialize for Kind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(self.code())
    }
}

impl<'de> Deserialize<'de> for Kind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Kind, D::Error> {
        let code = u8::deserialize(d)?;
        Kind::from_code(code).ok_or_else(|| {
            serde::de::Error::invalid_value(
                serde::de::Unexpected::Unsigned(u64::from(code)),
                &"a Kind code (1-4, 16-18, 32, 48)",
            )
        })
    }
}

/// The frame header.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    /// [`PROTOCOL_VERSION`].
    pub version: u16,
    /// What the body is.
    pub kind: Kind,
    /// Chosen by the requester, echoed in the reply (telemetry: the sequence number).
    pub request_id: u32,
}

/// A contact point and inward unit normal. Planar contacts have `p[2] = n[2] = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Contact {
    /// Contact point.
    pub p: [f32; 3],
    /// Inward unit normal (the direction the contact pushes the part).
    pub n: [f32; 3],
}

/// Contact model (as in fixel-core's `ContactModel`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum Model {
    /// Frictionless point contacts.
    #[default]
    Frictionless,
    /// Coulomb friction, cone linearized by `edges` (3..=16).
    Coulomb {
        /// Friction coefficient, in [0, 10].
        mu: f32,
        /// Cone edges.
        edges: u8,
    },
    /// Soft finger (spatial only).
    SoftFinger {
        /// Friction coefficient, in [0, 10].
        mu: f32,
        /// Cone edges.
        edges: u8,
        /// Torsional coefficient (a length), finite, ≥ 0.
        torsion: f32,
    },
}

/// A set of contacts with their model and frame, as a controller senses them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct ContactSet {
    /// 2 (planar) or 3 (spatial).
    pub dim: u8,
    /// Contact model.
    pub model: Model,
    /// Torque length scale L (> 0).
    pub torque_scale: f32,
    /// The contacts (1..=[`MAX_CONTACTS`]).
    pub contacts: heapless::Vec<Contact, MAX_CONTACTS>,
}

/// Why a controller asks for a new plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReplanReason {
    /// The plan's validity ran out.
    Expired,
    /// A check failed against the plan.
    CheckFailed,
    /// The controller restarted or lost the planner.
    Reconnect,
}

/// Requests (controller → planner).
// No heap: the large variant cannot be boxed, and a request lives on the stack once.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// Plan a grasp for a part the planner knows.
    PlanPart {
        /// Part id (from the planner's catalog).
        part_id: u32,
    },
    /// Plan (check and set thresholds for) a grasp on these contacts.
    PlanContacts(ContactSet),
    /// Ask again for a part, invalidating the planner's cached plan.
    Replan {
        /// Part id.
        part_id: u32,
        /// Why.
        reason: ReplanReason,
    },
    /// Liveness probe: the planner answers with an [`Ack`] echoing `t_us`.
    Heartbeat {
        /// The sender's clock (µs), echoed back.
        t_us: u64,
    },
}

/// A closed interval `[min, max]`, `min ≤ max`, both finite.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Band {
    /// Lower bound.
    pub min: f32,
    /// Upper bound.
    pub max: f32,
}

impl Band {
    /// `min ≤ x ≤ max` (false for NaN).
    pub fn contains(&self, x: f32) -> bool {
        x >= self.min && x <= self.max
    }
}

/// One planned contact with the region it must stay in.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct PlannedContact {
    /// Planned location and normal.
    pub at: Contact,
    /// Region: the sensed point must stay within this distance of `at.p` (> 0).
    pub radius: f32,
    /// The sensed normal must have `n · at.n ≥ min_cos` (in [-1, 1]).
    pub min_cos: f32,
}

/// A stretch of the part's boundary as a polyline, with the part on its
/// left (points counter-clockwise around an outline). A sensed contact is in
/// the arc when its point lies within `tol` of the polyline, between its
/// ends, and its normal has `n · m ≥ min_cos` with the inward normal `m` of
/// the nearest segment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Arc {
    /// The polyline (2..=[`MAX_ARC_POINTS`] points, consecutive ones distinct).
    pub points: heapless::Vec<[f32; 2], MAX_ARC_POINTS>,
    /// Largest distance of a sensed point from the polyline (> 0): the
    /// chords' deviation from the curve plus the sensing tolerance.
    pub tol: f32,
    /// Smallest cosine between a sensed normal and its segment's normal (in [-1, 1]).
    pub min_cos: f32,
}

/// A deformable part squeezed between two jaws (contracting): the plan's
/// `jaw_separation` is the band where the quality stays at least
/// `quality_fraction` × Q(σ*), never below `elastic_limit`, and its
/// `clamp_force` the force band the stiffness gives on that band.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Jaws {
    /// Undeformed jaw distance σ0 (the jaws touch without force).
    pub sigma0: f32,
    /// The optimal separation σ*.
    pub sigma_star: f32,
    /// Separation at the elastic limit σ_L: squeezing past it yields the part.
    pub elastic_limit: f32,
    /// Effective stiffness k of the pair: force = k (σ0 − σ).
    pub stiffness: f32,
    /// The band's quality fraction (in (0, 1]).
    pub quality_fraction: f32,
}

/// Two round jaws seated in concave vertices (a v-grip); the plan's
/// contacts are the four contacts of the jaws (a's two, then b's two), and
/// its `jaw_separation` the openings that keep the part's orientation within
/// the planned tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct VGrip {
    /// The concave vertices, a then b.
    pub vertices: [[f32; 2]; 2],
    /// The jaw centres when seated.
    pub centres: [[f32; 2]; 2],
    /// Jaw radius (≥ 0).
    pub radius: f32,
    /// A jaw is seated while its sensed centre is within this of its planned one (> 0).
    pub seat_tol: f32,
    /// Orientation sensitivity R: relaxing the jaws by δ turns the part by at most R δ (rad per unit).
    pub sensitivity: f32,
}

/// What a plan asks the controller to check, by the planner that made it.
// No heap: the arcs cannot be boxed, and a plan lives in one place.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum Spec {
    /// A rigid grasp: closure, margin and σ_min of the sensed contacts, each
    /// within its contact's `radius` of the planned point.
    #[default]
    Grasp,
    /// Four frictionless fingers in independent regions (one [`Arc`] per
    /// contact, in order): any four sensed contacts in their arcs hold the part.
    Regions(heapless::Vec<Arc, 4>),
    /// Two jaws on a deformable part (the plan's two contacts).
    Jaws(Jaws),
    /// A v-grip.
    VGrip(VGrip),
    /// A designed fixture (Xiong et al.): the plan's contacts are its
    /// locators, its clamp, then `supports` supports, which must stay in contact.
    Fixture {
        /// How many of the last contacts are supports.
        supports: u8,
    },
    /// Sheet metal held from one side (Gopalakrishnan–Goldberg): primary
    /// jaws seated as a v-grip (the plan's four contacts, their projection
    /// on the sheet), and support points under the sheet. The controller
    /// senses the four jaw contacts, then one contact per support in place.
    Sheet {
        /// The primary jaws.
        jaws: VGrip,
        /// Where the supports touch the sheet (x, y).
        supports: heapless::Vec<[f32; 2], MAX_SUPPORTS>,
        /// A support is in contact while a sensed one is within this of it (> 0).
        support_tol: f32,
    },
}

impl Spec {
    /// The plan kind's name (`grasp`, `regions`, `jaws`, `vgrip`, `fixture`, `sheet`).
    pub fn name(&self) -> &'static str {
        match self {
            Spec::Grasp => "grasp",
            Spec::Regions(_) => "regions",
            Spec::Jaws(_) => "jaws",
            Spec::VGrip(_) => "vgrip",
            Spec::Fixture { .. } => "fixture",
            Spec::Sheet { .. } => "sheet",
        }
    }
}

/// A grasp plan (planner → controller).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Plan {
    /// The part this plan is for (0 for a plan of given contacts).
    pub part_id: u32,
    /// The planner's id for this plan (changes when the plan changes).
    pub plan_id: u32,
    /// 2 or 3.
    pub dim: u8,
    /// Contact model the thresholds were computed with.
    pub model: Model,
    /// Torque length scale L.
    pub torque_scale: f32,
    /// Planned contacts and their regions (1..=[`MAX_CONTACTS`]).
    pub contacts: heapless::Vec<PlannedContact, MAX_CONTACTS>,
    /// Allowed jaw separation while holding.
    pub jaw_separation: Band,
    /// Force to reach before holding.
    pub preload: f32,
    /// Allowed clamp force band while holding (`min ≤ preload ≤ max`).
    pub clamp_force: Band,
    /// The margin t* of the planned contacts.
    pub planned_margin: f32,
    /// The sensed contacts must keep a margin t* ≥ this (in [0, 1]).
    pub min_margin: f32,
    /// The sensed contacts must keep σ_min(G) ≥ this (≥ 0).
    pub min_sigma: f32,
    /// How long the plan stays valid after it is received, in ms (≥ 1).
    pub valid_ms: u32,
    /// What the controller checks.
    pub spec: Spec,
}

/// Answer to a plan request whose plan is still being computed: ask again
/// after `retry_ms`, and stay safe meanwhile.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Pending {
    /// The part asked for.
    pub part_id: u32,
    /// When to ask again, in ms (≥ 1).
    pub retry_ms: u32,
    /// How long the plan has been computing, in ms.
    pub elapsed_ms: u32,
}

/// Answer to a heartbeat.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Ack {
    /// The heartbeat's `t_us`, echoed.
    pub t_us: u64,
    /// Plans the planner holds in its cache.
    pub cached_plans: u16,
}

/// Controller states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum State {
    /// No plan yet.
    Idle,
    /// Moving the jaws to the planned separation.
    Approach,
    /// Closing on the part, forces ramping to the preload.
    Grasp,
    /// Holding: every check passes.
    Hold,
    /// Stopped in a safe state; `reason` says why.
    Safe,
}

impl State {
    /// All states, in order.
    pub const ALL: [State; 5] = [
        State::Idle,
        State::Approach,
        State::Grasp,
        State::Hold,
        State::Safe,
    ];
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            State::Idle => "idle",
            State::Approach => "approach",
            State::Grasp => "grasp",
            State::Hold => "hold",
            State::Safe => "safe",
        }
    }
    /// Index into [`State::ALL`].
    pub fn index(self) -> usize {
        match self {
            State::Idle => 0,
            State::Approach => 1,
            State::Grasp => 2,
            State::Hold => 3,
            State::Safe => 4,
        }
    }
}

/// Why the controller is (or went) safe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SafeReason {
    /// Not safe.
    None,
    /// The sensed contacts are no longer (relatively) form closed.
    ClosureLost,
    /// The margin t* fell below the plan's threshold.
    MarginLow,
    /// σ_min(G) fell below the plan's threshold.
    SigmaLow,
    /// A sensed contact left its region (point or normal).
    OutOfRegion {
        /// Index of the contact.
        contact: u8,
    },
    /// A sensed contact was lost (fewer contacts than planned).
    ContactLost,
    /// The clamp force left its band.
    ForceLimit,
    /// The jaw separation left its band.
    JawLimit,
    /// The core check itself failed (bad sensed data).
    CheckError,
    /// The planner did not answer within the deadline.
    PlannerDeadline,
    /// The planner process is gone (dead or absent node).
    PlannerGone,
    /// The plan's validity ran out and no new plan came.
    PlanExpired,
    /// The planner answered with an error.
    PlanRejected,
    /// The jaws squeezed the part past its elastic-limit separation.
    ElasticLimit,
    /// A v-grip jaw left its vertex.
    NotSeated {
        /// Jaw index (0: a, 1: b).
        jaw: u8,
    },
    /// The independent cross-check (the four-contact test) disagreed: the
    /// sensed contacts are in their regions but not form closed.
    CrossCheck,
    /// The first plan did not come within the controller's plan deadline.
    PlanLate,
    /// A fixture's support is no longer in contact.
    SupportLost {
        /// Index of the support's contact in the plan (a sheet's supports
        /// count on from its four jaw contacts: 4, 5, …).
        contact: u8,
    },
}

impl SafeReason {
    /// snake_case name.
    pub fn name(self) -> &'static str {
        match self {
            SafeReason::None => "none",
            SafeReason::ClosureLost => "closure_lost",
            SafeReason::MarginLow => "margin_low",
            SafeReason::SigmaLow => "sigma_low",
            SafeReason::OutOfRegion { .. } => "contact_out_of_region",
            SafeReason::ContactLost => "contact_lost",
            SafeReason::ForceLimit => "force_limit",
            SafeReason::JawLimit => "jaw_limit",
            SafeReason::CheckError => "check_error",
            SafeReason::PlannerDeadline => "planner_deadline",
            SafeReason::PlannerGone => "planner_gone",
            SafeReason::PlanExpired => "plan_expired",
            SafeReason::PlanRejected => "plan_rejected",
            SafeReason::ElasticLimit => "elastic_limit",
            SafeReason::NotSeated { .. } => "jaw_not_seated",
            SafeReason::CrossCheck => "cross_check",
            SafeReason::PlanLate => "plan_late",
            SafeReason::SupportLost { .. } => "support_lost",
        }
    }
    /// A failed grasp check (as opposed to a link problem): a safety violation.
    pub fn is_check_failure(self) -> bool {
        matches!(
            self,
            SafeReason::ClosureLost
                | SafeReason::MarginLow
                | SafeReason::SigmaLow
                | SafeReason::OutOfRegion { .. }
                | SafeReason::ContactLost
                | SafeReason::ForceLimit
                | SafeReason::JawLimit
                | SafeReason::CheckError
                | SafeReason::ElasticLimit
                | SafeReason::NotSeated { .. }
                | SafeReason::CrossCheck
                | SafeReason::SupportLost { .. }
        )
    }
}

/// The verdict of the per-tick closure check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Verdict {
    /// Not checked this tick (no contacts yet).
    Unchecked,
    /// Form closed.
    Form,
    /// Relatively form closed with this rank.
    Relative {
        /// Rank of G.
        rank: u8,
    },
    /// Not closed.
    NotClosed,
}

/// The check results of one tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    /// Closure verdict of the sensed contacts.
    pub verdict: Verdict,
    /// Margin t* of the sensed contacts (0 when none).
    pub margin: f32,
    /// margin − plan.min_margin (negative: failing).
    pub margin_slack: f32,
    /// σ_min(G) of the sensed contacts.
    pub sigma_min: f32,
    /// Smallest (radius − distance) over the contacts (negative: a contact is outside).
    pub region_slack: f32,
    /// Total clamp force.
    pub force: f32,
}

impl Default for Checks {
    fn default() -> Self {
        Checks {
            verdict: Verdict::Unchecked,
            margin: 0.0,
            margin_slack: 0.0,
            sigma_min: 0.0,
            region_slack: 0.0,
            force: 0.0,
        }
    }
}

/// Telemetry (controller → planner), one per tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Telemetry {
    /// Tick number since the controller started.
    pub tick: u64,
    /// Controller state.
    pub state: State,
    /// Why it is safe ([`SafeReason::None`] otherwise).
    pub reason: SafeReason,
    /// The plan in use (0: none).
    pub plan_id: u32,
    /// Jaw separation.
    pub jaw: f32,
    /// Sensed contacts.
    pub sensed: heapless::Vec<Contact, MAX_CONTACTS>,
    /// This tick's checks.
    pub checks: Checks,
    /// Planner deadline misses so far.
    pub deadline_misses: u32,
}

/// Error codes of an [`ErrorReply`] and of [`decode`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ErrorCode {
    /// The request frame could not be decoded (the detail is the [`WireError`] code).
    BadFrame,
    /// The frame was a valid non-request frame sent to the planner.
    NotARequest,
    /// The part id is not in the planner's catalog.
    UnknownPart,
    /// The given contacts do not hold the part (not form closed).
    NotClosed,
    /// The planner cannot plan this (capacity, dimension, model).
    Unsupported,
    /// The planner failed internally.
    Internal,
}

/// An error answer (planner → controller).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ErrorReply {
    /// What went wrong.
    pub code: ErrorCode,
    /// A code-specific detail (for `BadFrame`, [`WireError::code`]).
    pub detail: u16,
}

/// A message body.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Message {
    /// A request.
    Request(Request),
    /// A plan.
    Plan(Plan),
    /// A heartbeat answer.
    Ack(Ack),
    /// A plan still being computed.
    Pending(Pending),
    /// Telemetry.
    Telemetry(Telemetry),
    /// An error answer.
    Error(ErrorReply),
}

impl Message {
    /// The header kind of this message.
    pub fn kind(&self) -> Kind {
        match self {
            Message::Request(Request::PlanPart { .. }) => Kind::PlanPart,
            Message::Request(Request::PlanContacts(_)) => Kind::PlanContacts,
            Message::Request(Request::Replan { .. }) => Kind::Replan,
            Message::Request(Request::Heartbeat { .. }) => Kind::Heartbeat,
            Message::Plan(_) => Kind::Plan,
            Message::Ack(_) => Kind::Ack,
            Message::Pending(_) => Kind::Pending,
            Message::Telemetry(_) => Kind::Telemetry,
            Message::Error(_) => Kind::Error,
        }
    }
}

/// A decoded frame: a request id and a validated message.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The header's request id.
    pub request_id: u32,
    /// The body.
    pub msg: Message,
}

/// Why a frame was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum WireError {
    /// Longer than [`MAX_FRAME`] (decode), or does not fit the buffer (encode).
    TooLong,
    /// The bytes end before the frame does.
    Truncated,
    /// Bytes left over after the body.
    TrailingBytes,
    /// Not a valid postcard encoding of the header or body (bad varint, bad enum tag, bad length …).
    Malformed,
    /// Unknown message kind in the header.
    UnknownKind,
    /// Another protocol version.
    Version {
        /// The version found.
        found: u16,
    },
    /// A field is out of range; names the field.
    OutOfRange(&'static str),
}

impl WireError {
    /// A stable numeric code (sent as [`ErrorReply::detail`]).
    pub fn code(self) -> u16 {
        match self {
            WireError::TooLong => 1,
            WireError::Truncated => 2,
            WireError::TrailingBytes => 3,
            WireError::Malformed => 4,
            WireError::UnknownKind => 5,
            WireError::Version { .. } => 6,
            WireError::OutOfRange(_) => 7,
        }
    }
}

impl core::fmt::Display for WireError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            WireError::TooLong => write!(f, "frame longer than {MAX_FRAME} bytes"),
            WireError::Truncated => write!(f, "frame truncated"),
            WireError::TrailingBytes => write!(f, "bytes after the end of the frame"),
            WireError::Malformed => write!(f, "malformed frame"),
            WireError::UnknownKind => write!(f, "unknown message kind"),
            WireError::Version { found } => {
                write!(f, "protocol version {found}, expected {PROTOCOL_VERSION}")
            }
            WireError::OutOfRange(what) => write!(f, "field `{what}` out of range"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for WireError {}

fn pc_err(e: postcard::Error) -> WireError {
    match e {
        postcard::Error::DeserializeUnexpectedEnd => WireError::Truncated,
        postcard::Error::SerializeBufferFull => WireError::TooLong,
        _ => WireError::Malformed,
    }
}

// ---------------------------------------------------------------- validation

fn check(ok: bool, what: &'static str) -> Result<(), WireError> {
    if ok {
        Ok(())
    } else {
        Err(WireError::OutOfRange(what))
    }
}

fn coord(x: f32) -> bool {
    x.is_finite() && x.abs() <= MAX_COORD
}

fn valid_contact(c: &Contact, dim: u8) -> Result<(), WireError> {
    check(c.p.iter().all(|x| coord(*x)), "contact.p")?;
    check(c.n.iter().all(|x| x.is_finite()), "contact.n")?;
    if dim == 2 {
        check(c.p[2] == 0.0 && c.n[2] == 0.0, "contact.z")?;
    }
    let l2 = c.n[0] * c.n[0] + c.n[1] * c.n[1] + c.n[2] * c.n[2];
    check((l2 - 1.0).abs() <= 2.0 * NORMAL_TOL, "contact.n")
}

fn valid_model(m: &Model, dim: u8) -> Result<(), WireError> {
    let mu_ok = |mu: f32| mu.is_finite() && (0.0..=10.0).contains(&mu);
    let edges_ok = |e: u8| (3..=16).contains(&e);
    match *m {
        Model::Frictionless => Ok(()),
        Model::Coulomb { mu, edges } => {
            check(mu_ok(mu), "model.mu")?;
            check(edges_ok(edges), "model.edges")
        }
        Model::SoftFinger { mu, edges, torsion } => {
            check(dim == 3, "model")?;
            check(mu_ok(mu), "model.mu")?;
            check(edges_ok(edges), "model.edges")?;
            check(
                torsion.is_finite() && (0.0..=MAX_COORD).contains(&torsion),
                "model.torsion",
            )
        }
    }
}

fn valid_band(b: &Band, lo: f32, hi: f32, what: &'static str) -> Result<(), WireError> {
    check(
        b.min.is_finite() && b.max.is_finite() && lo <= b.min && b.min <= b.max && b.max <= hi,
        what,
    )
}

/// The fields a contact set and a plan share: dimension 2 or 3, a model
/// valid in it, a torque scale in (0, MAX_COORD], at least one contact.
fn valid_grasp(
    dim: u8,
    model: &Model,
    torque_scale: f32,
    contacts: usize,
) -> Result<(), WireError> {
    check(dim == 2 || dim == 3, "dim")?;
    valid_model(model, dim)?;
    check(
        torque_scale.is_finite() && torque_scale > 0.0 && torque_scale <= MAX_COORD,
        "torque_scale",
    )?;
    check(contacts > 0, "contacts")
}

impl ContactSet {
    /// Checks every field (see [`decode`]).
    pub fn validate(&self) -> Result<(), WireError> {
        valid_grasp(
            self.dim,
            &self.model,
            self.torque_scale,
            self.contacts.len(),
        )?;
        self.contacts
            .iter()
            .try_for_each(|c| valid_contact(c, self.dim))
    }
}

impl Plan {
    /// Checks every field (see [`decode`]).
    pub fn validate(&self) -> Result<(), WireError> {
        valid_grasp(
            self.dim,
            &self.model,
            self.torque_scale,
            self.contacts.len(),
        )?;
        for c in &self.contacts {
            valid_contact(&c.at, self.dim)?;
            check(
                c.radius.is_finite() && c.radius > 0.0 && c.radius <= MAX_COORD,
                "radius",
            )?;
            check(
                c.min_cos.is_finite() && (-1.0..=1.0).contains(&c.min_cos),
                "min_cos",
            )?;
        }
        valid_band(&self.jaw_separation, 0.0, MAX_COORD, "jaw_separation")?;
        valid_band(&self.clamp_force, 0.0, MAX_FORCE, "clamp_force")?;
        check(self.clamp_force.contains(self.preload), "preload")?;
        check(
            self.planned_margin.is_finite() && (0.0..=1.0).contains(&self.planned_margin),
            "planned_margin",
        )?;
        check(
            self.min_margin.is_finite() && (0.0..=1.0).contains(&self.min_margin),
            "min_margin",
        )?;
        check(
            self.min_sigma.is_finite() && (0.0..=MAX_FORCE).contains(&self.min_sigma),
            "min_sigma",
        )?;
        check(self.valid_ms >= 1, "valid_ms")?;
        self.validate_spec()
    }

    /// The spec's fields, and what it needs of the plan (dimension, contact count).
    fn validate_spec(&self) -> Result<(), WireError> {
        let n = self.contacts.len();
        let planar = self.dim == 2;
        let pos = |x: f32| coord(x) && x >= 0.0;
        match &self.spec {
            Spec::Grasp => Ok(()),
            Spec::Regions(arcs) => {
                check(planar && n == 4 && arcs.len() == 4, "spec.regions")?;
                check(self.model == Model::Frictionless, "spec.regions")?;
                arcs.iter().try_for_each(valid_arc)
            }
            Spec::Jaws(j) => {
                check(planar && n == 2, "spec.jaws")?;
                check(
                    [j.sigma0, j.sigma_star, j.elastic_limit]
                        .iter()
                        .all(|x| pos(*x)),
                    "spec.jaws",
                )?;
                let band = &self.jaw_separation;
                check(
                    j.elastic_limit <= band.min
                        && band.contains(j.sigma_star)
                        && band.max <= j.sigma0,
                    "spec.jaws.band",
                )?;
                check(
                    j.stiffness.is_finite() && j.stiffness > 0.0 && j.stiffness <= MAX_FORCE,
                    "spec.jaws.stiffness",
                )?;
                check(
                    j.quality_fraction > 0.0 && j.quality_fraction <= 1.0,
                    "spec.jaws.quality_fraction",
                )
            }
            Spec::VGrip(v) => {
                check(planar && n == 4, "spec.vgrip")?;
                valid_vgrip(v)
            }
            Spec::Sheet {
                jaws,
                supports,
                support_tol,
            } => {
                check(planar && n == 4, "spec.sheet")?;
                valid_vgrip(jaws)?;
                check(
                    supports.iter().flatten().all(|x| coord(*x)),
                    "spec.sheet.supports",
                )?;
                check(
                    pos(*support_tol) && *support_tol > 0.0,
                    "spec.sheet.support_tol",
                )
            }
            Spec::Fixture { supports } => {
                check(usize::from(*supports) < n, "spec.fixture.supports")
            }
        }
    }
}

/// A v-grip's points in range, radius ≥ 0, seat tolerance > 0, sensitivity ≥ 0.
fn valid_vgrip(v: &VGrip) -> Result<(), WireError> {
    let pos = |x: f32| coord(x) && x >= 0.0;
    let pts = v.vertices.iter().chain(v.centres.iter());
    check(pts.flatten().all(|x| coord(*x)), "spec.vgrip")?;
    check(pos(v.radius), "spec.vgrip.radius")?;
    check(pos(v.seat_tol) && v.seat_tol > 0.0, "spec.vgrip.seat_tol")?;
    check(pos(v.sensitivity), "spec.vgrip.sensitivity")
}

/// An arc: 2.. points in range, consecutive ones distinct, `tol` > 0, `min_cos` a cosine.
fn valid_arc(a: &Arc) -> Result<(), WireError> {
    check(a.points.len() >= 2, "arc.points")?;
    check(a.points.iter().flatten().all(|x| coord(*x)), "arc.points")?;
    check(
        a.points.windows(2).all(|w| match w {
            [p, q] => p != q,
            _ => true,
        }),
        "arc.points",
    )?;
    check(
        a.tol.is_finite() && a.tol > 0.0 && a.tol <= MAX_COORD,
        "arc.tol",
    )?;
    check(
        a.min_cos.is_finite() && (-1.0..=1.0).contains(&a.min_cos),
        "arc.min_cos",
    )
}

impl Checks {
    fn validate(&self) -> Result<(), WireError> {
        let fin = |x: f32| x.is_finite() && x.abs() <= MAX_FORCE;
        if let Verdict::Relative { rank } = self.verdict {
            check((1..=6).contains(&rank), "checks.verdict")?;
        }
        check(
            fin(self.margin) && (0.0..=1.0).contains(&self.margin),
            "checks.margin",
        )?;
        check(fin(self.margin_slack), "checks.margin_slack")?;
        check(
            fin(self.sigma_min) && self.sigma_min >= 0.0,
            "checks.sigma_min",
        )?;
        check(fin(self.region_slack), "checks.region_slack")?;
        check(fin(self.force) && self.force >= 0.0, "checks.force")
    }
}

impl Telemetry {
    /// Checks every field (see [`decode`]).
    pub fn validate(&self) -> Result<(), WireError> {
        check(
            (self.state == State::Safe) == (self.reason != SafeReason::None),
            "reason",
        )?;
        if let SafeReason::OutOfRegion { contact } = self.reason {
            check(usize::from(contact) < MAX_CONTACTS, "reason.contact")?;
        }
        if let SafeReason::NotSeated { jaw } = self.reason {
            check(jaw < 2, "reason.jaw")?;
        }
        if let SafeReason::SupportLost { contact } = self.reason {
            check(usize::from(contact) < MAX_CONTACTS, "reason.contact")?;
        }
        check(coord(self.jaw) && self.jaw >= 0.0, "jaw")?;
        // Sensed contacts may be planar or spatial; a planar one has zeros in z.
        self.sensed.iter().try_for_each(|c| valid_contact(c, 3))?;
        self.checks.validate()
    }
}

impl ErrorReply {
    fn validate(&self) -> Result<(), WireError> {
        Ok(())
    }
}

impl Message {
    /// Checks every field of the body.
    pub fn validate(&self) -> Result<(), WireError> {
        match self {
            Message::Request(Request::PlanContacts(c)) => c.validate(),
            Message::Request(_) => Ok(()),
            Message::Plan(p) => p.validate(),
            Message::Ack(_) => Ok(()),
            Message::Pending(p) => check(p.retry_ms >= 1, "retry_ms"),
            Message::Telemetry(t) => t.validate(),
            Message::Error(e) => e.validate(),
        }
    }
}

// ---------------------------------------------------------------- encode / decode

#[derive(Serialize, Deserialize)]
struct PartBody {
    part_id: u32,
}

#[derive(Serialize, Deserialize)]
struct ReplanBody {
    part_id: u32,
    reason: ReplanReason,
}

#[derive(Serialize, Deserialize)]
struct HeartbeatBody {
    t_us: u64,
}

fn put<S: Serialize>(v: &S, buf: &mut [u8], at: usize) -> Result<usize, WireError> {
    let rest = buf.get_mut(at..).ok_or(WireError::TooLong)?;
    let n = postcard::to_slice(v, rest).map_err(pc_err)?.len();
    Ok(at + n)
}

/// Encodes `frame` into `buf` (validated first) and returns the bytes written.
/// A frame never exceeds [`MAX_FRAME`] bytes.
pub fn encode<'b>(frame: &Frame, buf: &'b mut [u8]) -> Result<&'b [u8], WireError> {
    frame.msg.validate()?;
    let cap = buf.len().min(MAX_FRAME);
    let buf = buf.get_mut(..cap).ok_or(WireError::TooLong)?;
    let header = Header {
        version: PROTOCOL_VERSION,
        kind: frame.msg.kind(),
        request_id: frame.request_id,
    };
    let at = put(&header, buf, 0)?;
    let end = match &frame.msg {
        Message::Request(Request::PlanPart { part_id }) => {
            put(&PartBody { part_id: *part_id }, buf, at)?
        }
        Message::Request(Request::PlanContacts(c)) => put(c, buf, at)?,
        Message::Request(Request::Replan { part_id, reason }) => put(
            &ReplanBody {
                part_id: *part_id,
                reason: *reason,
            },
            buf,
            at,
        )?,
        Message::Request(Request::Heartbeat { t_us }) => {
            put(&HeartbeatBody { t_us: *t_us }, buf, at)?
        }
        Message::Plan(p) => put(p, buf, at)?,
        Message::Ack(a) => put(a, buf, at)?,
        Message::Pending(p) => put(p, buf, at)?,
        Message::Telemetry(t) => put(t, buf, at)?,
        Message::Error(e) => put(e, buf, at)?,
    };
    buf.get(..end).ok_or(WireError::TooLong)
}

/// Decodes only the header (to answer a bad frame with its request id when the header is readable).
pub fn decode_header(bytes: &[u8]) -> Result<(Header, &[u8]), WireError> {
    if bytes.len() > MAX_FRAME {
        return Err(WireError::TooLong);
    }
    // The version goes first so that it can be read whatever follows.
    let (version, _) = postcard::take_from_bytes::<u16>(bytes).map_err(pc_err)?;
    if version != PROTOCOL_VERSION {
        return Err(WireError::Version { found: version });
    }
    let (_, rest) = postcard::take_from_bytes::<u16>(bytes).map_err(pc_err)?;
    let (code, rest) = postcard::take_from_bytes::<u8>(rest).map_err(pc_err)?;
    let kind = Kind::from_code(code).ok_or(WireError::UnknownKind)?;
    let (request_id, rest) = postcard::take_from_bytes::<u32>(rest).map_err(pc_err)?;
    let header = Header {
        version,
        kind,
        request_id,
    };
    Ok((header, rest))
}

fn body<'a, T: Deserialize<'a>>(rest: &'a [u8]) -> Result<T, WireError> {
    let (v, tail) = postcard::take_from_bytes::<T>(rest).map_err(pc_err)?;
    if tail.is_empty() {
        Ok(v)
    } else {
        Err(WireError::TrailingBytes)
    }
}

/// Decodes and validates one frame. Any byte string gives either a valid
/// frame or a [`WireError`]; no input panics.
pub fn decode(bytes: &[u8]) -> Result<Frame, WireError> {
    let (h, rest) = decode_header(bytes)?;
    let msg = match h.kind {
        Kind::PlanPart => {
            let b: PartBody = body(rest)?;
            Message::Request(Request::PlanPart { part_id: b.part_id })
        }
        Kind::PlanContacts => Message::Request(Request::PlanContacts(body(rest)?)),
        Kind::Replan => {
            let b: ReplanBody = body(rest)?;
            Message::Request(Request::Replan {
                part_id: b.part_id,
                reason: b.reason,
            })
        }
        Kind::Heartbeat => {
            let b: HeartbeatBody = body(rest)?;
            Message::Request(Request::Heartbeat { t_us: b.t_us })
        }
        Kind::Plan => Message::Plan(body(rest)?),
        Kind::Ack => Message::Ack(body(rest)?),
        Kind::Pending => Message::Pending(body(rest)?),
        Kind::Telemetry => Message::Telemetry(body(rest)?),
        Kind::Error => Message::Error(body(rest)?),
    };
    msg.validate()?;
    Ok(Frame {
        request_id: h.request_id,
        msg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        let mut contacts = heapless::Vec::new();
        for (p, n) in [
            ([-1.0, 0.5, 0.0], [1.0, 0.0, 0.0]),
            ([1.0, -0.5, 0.0], [-1.0, 0.0, 0.0]),
        ] {
            contacts
                .push(PlannedContact {
                    at: Contact { p, n },
                    radius: 0.05,
                    min_cos: 0.95,
                })
                .unwrap();
        }
        Plan {
            part_id: 7,
            plan_id: 1,
            dim: 2,
            model: Model::Frictionless,
            torque_scale: 1.0,
            contacts,
            jaw_separation: Band { min: 1.9, max: 2.1 },
            preload: 5.0,
            clamp_force: Band {
                min: 1.0,
                max: 20.0,
            },
            planned_margin: 0.25,
            min_margin: 0.1,
            min_sigma: 0.0,
            valid_ms: 500,
            spec: Spec::Grasp,
        }
    }

    /// The largest plan of each spec: every field at its longest encoding.
    fn largest_plans() -> [Plan; 6] {
        let big = 1.0e5f32;
        let contact = PlannedContact {
            at: Contact {
                p: [big, -big, 0.0],
                n: [0.6, 0.8, 0.0],
            },
            radius: big,
            min_cos: -0.5,
        };
        let full = |n: usize| {
            let mut v = heapless::Vec::new();
            for _ in 0..n {
                v.push(contact).unwrap();
            }
            v
        };
        let mut grasp = plan();
        (grasp.part_id, grasp.plan_id, grasp.valid_ms) = (u32::MAX, u32::MAX, u32::MAX);
        grasp.model = Model::Coulomb { mu: 0.5, edges: 16 };
        grasp.contacts = full(MAX_CONTACTS);
        let mut arc = Arc {
            points: heapless::Vec::new(),
            tol: big,
            min_cos: 0.5,
        };
        for k in 0..MAX_ARC_POINTS {
            arc.points.push([big + k as f32, -big]).unwrap();
        }
        let mut regions = grasp.clone();
        regions.model = Model::Frictionless;
        regions.contacts = full(4);
        regions.spec = Spec::Regions((0..4).map(|_| arc.clone()).collect());
        let mut jaws = regions.clone();
        jaws.contacts = full(2);
        jaws.jaw_separation = Band { min: 2.0, max: 3.0 };
        jaws.spec = Spec::Jaws(Jaws {
            sigma0: 4.0,
            sigma_star: 2.5,
            elastic_limit: 1.0,
            stiffness: big,
            quality_fraction: 0.5,
        });
        let mut vgrip = regions.clone();
        vgrip.spec = Spec::VGrip(VGrip {
            vertices: [[big; 2]; 2],
            centres: [[-big; 2]; 2],
            radius: big,
            seat_tol: big,
            sensitivity: big,
        });
        let mut fixture = grasp.clone();
        fixture.spec = Spec::Fixture { supports: 7 };
        let mut sheet = vgrip.clone();
        if let Spec::VGrip(v) = vgrip.spec {
            sheet.spec = Spec::Sheet {
                jaws: v,
                supports: (0..MAX_SUPPORTS).map(|_| [big, -big]).collect(),
                support_tol: big,
            };
        }
        [grasp, regions, jaws, vgrip, fixture, sheet]
    }

    /// Every spec's largest plan fits in a frame: [`encode`] of a valid plan never runs out of room.
    #[test]
    fn the_largest_plan_of_every_spec_fits_a_frame() {
        let mut buf = [0u8; MAX_FRAME];
        for p in largest_plans() {
            let name = p.spec.name();
            let f = Frame {
                request_id: u32::MAX,
                msg: Message::Plan(p),
            };
            let n = encode(&f, &mut buf).map(<[u8]>::len);
            assert!(matches!(n, Ok(n) if n <= MAX_FRAME), "{name}: {n:?}");
            assert_eq!(decode(buf.get(..n.unwrap_or(0)).unwrap_or(&[])), Ok(f));
        }
    }

    /// A spec that does not fit its plan (contact count, dimension, bands) is refused.
    #[test]
    fn specs_are_validated_against_their_plan() {
        let [_, regions, jaws, vgrip, mut fixture, mut sheet] = largest_plans();
        if let Spec::Sheet { support_tol, .. } = &mut sheet.spec {
            *support_tol = f32::NAN;
        }
        assert_eq!(
            sheet.validate(),
            Err(WireError::OutOfRange("spec.sheet.support_tol"))
        );
        fixture.spec = Spec::Fixture { supports: 8 }; // no locator or clamp left
        assert_eq!(
            fixture.validate(),
            Err(WireError::OutOfRange("spec.fixture.supports"))
        );
        let mut p = regions.clone();
        p.contacts.pop();
        assert_eq!(p.validate(), Err(WireError::OutOfRange("spec.regions")));
        let mut p = regions.clone();
        if let Spec::Regions(a) = &mut p.spec {
            a[1].points.truncate(1);
        }
        assert_eq!(p.validate(), Err(WireError::OutOfRange("arc.points")));
        let mut p = jaws.clone();
        if let Spec::Jaws(j) = &mut p.spec {
            j.elastic_limit = 2.1; // above the band's lower end
        }
        assert_eq!(p.validate(), Err(WireError::OutOfRange("spec.jaws.band")));
        let mut p = vgrip.clone();
        if let Spec::VGrip(v) = &mut p.spec {
            v.seat_tol = 0.0;
        }
        assert_eq!(
            p.validate(),
            Err(WireError::OutOfRange("spec.vgrip.seat_tol"))
        );
        let pending = Message::Pending(Pending {
            part_id: 1,
            retry_ms: 0,
            elapsed_ms: 0,
        });
        assert_eq!(pending.validate(), Err(WireError::OutOfRange("retry_ms")));
    }

    #[test]
    fn round_trip_and_header_layout() {
        let f = Frame {
            request_id: 300,
            msg: Message::Plan(plan()),
        };
        let mut buf = [0u8; MAX_FRAME];
        let bytes = encode(&f, &mut buf).unwrap();
        // version 3 (varint 0x03), kind Plan = code 16 (0x10), request id 300 = 0xAC 0x02.
        assert_eq!(&bytes[..4], &[3, 16, 0xAC, 0x02]);
        assert_eq!(decode(bytes).unwrap(), f);
        // Every strict prefix is rejected as truncated.
        for k in 0..bytes.len() {
            assert_eq!(decode(&bytes[..k]), Err(WireError::Truncated), "prefix {k}");
        }
        // A trailing byte is rejected.
        let mut long = bytes.to_vec();
        long.push(0);
        assert_eq!(decode(&long), Err(WireError::TrailingBytes));
    }

    #[test]
    fn out_of_range_values_are_rejected_both_ways() {
        let mut p = plan();
        p.min_margin = f32::NAN;
        let f = Frame {
            request_id: 1,
            msg: Message::Plan(p.clone()),
        };
        let mut buf = [0u8; MAX_FRAME];
        assert_eq!(
            encode(&f, &mut buf),
            Err(WireError::OutOfRange("min_margin"))
        );
        // Encode a valid plan, then patch the last f32 field region by hand: set preload above the band.
        p.min_margin = 0.1;
        p.preload = 50.0;
        assert_eq!(p.validate(), Err(WireError::OutOfRange("preload")));
        let mut q = plan();
        q.contacts[0].at.n = [0.8, 0.0, 0.0];
        assert_eq!(q.validate(), Err(WireError::OutOfRange("contact.n")));
    }

    #[test]
    fn other_version_is_rejected_before_the_body() {
        assert_eq!(decode(&[1, 0xff]), Err(WireError::Version { found: 1 }));
        assert_eq!(decode(&[2, 0xff]), Err(WireError::Version { found: 2 }));
        assert_eq!(decode(&[4, 0xff]), Err(WireError::Version { found: 4 }));
        assert_eq!(decode(&[3, 9, 0]), Err(WireError::UnknownKind));
        // 0 was PlanPart's variant index in version 1; it is no code now.
        assert_eq!(decode(&[3, 0, 0]), Err(WireError::UnknownKind));
        assert_eq!(decode(&[]), Err(WireError::Truncated));
        assert_eq!(decode(&[0u8; MAX_FRAME + 1]), Err(WireError::TooLong));
    }

    #[test]
    fn the_header_carries_the_documented_kind_codes() {
        let mut buf = [0u8; MAX_FRAME];
        let cases = [
            (Message::Request(Request::PlanPart { part_id: 7 }), 1),
            (Message::Request(Request::Heartbeat { t_us: 5 }), 4),
            (Message::Plan(plan()), 16),
            (
                Message::Pending(Pending {
                    part_id: 7,
                    retry_ms: 20,
                    elapsed_ms: 3,
                }),
                18,
            ),
        ];
        for (msg, code) in cases {
            let frame = Frame { request_id: 3, msg };
            let bytes = encode(&frame, &mut buf).map(<[u8]>::to_vec);
            let bytes = bytes.unwrap_or_default();
            // version 3 is one varint byte; the kind code follows it.
            assert_eq!(bytes.get(..2), Some(&[3u8, code][..]));
            assert_eq!(decode(&bytes).map(|f| f.msg.kind().code()), Ok(code));
        }
        for code in 0..=u8::MAX {
            if let Some(k) = Kind::from_code(code) {
                assert_eq!(k.code(), code);
            }
        }
        let known = (0..=u8::MAX).filter(|c| Kind::from_code(*c).is_some());
        assert_eq!(known.count(), 9);
    }
}
