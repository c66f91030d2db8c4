//! The controller checks the Cortex-M4F firmware runs, one function per
//! check, generic over the float type so that the host runs the very same
//! code in f32 and f64 to compare (`tests/tests/firmware_m4.rs` includes
//! this file). Inputs are little-endian f32 words (or bytes, for the wire
//! checks) from a vector file; each check returns an [`Out`].
//!
//! Vector file: records of `[check: u8][len: u24 LE][payload: len bytes]`.

use fixel_core::check::{Sensed, check};
use fixel_core::elastic::{Capacity, Elastic};
use fixel_core::planar4::{Interval, Regions4, planar4};
use fixel_core::vgrip::{self, Kind as VKind, Notch};
use fixel_core::wire::{self, Contact, MAX_CONTACTS, Message, Plan, SafeReason, State, Telemetry};
use fixel_core::{
    Contact2, Contact3, ContactModel, Frame, Options, Real, Verdict, Wrenches, analyze, closure,
    epsilon,
};

/// What a check gives: a verdict code, up to six numbers (NaN where there
/// is none) and one integer (a length or hash).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Out<T> {
    /// The check's verdict (its meaning per check in [`CHECKS`]); negative: an error code.
    pub verdict: i32,
    /// The numbers the check computed.
    pub values: [T; 6],
    /// An integer result.
    pub word: u32,
}

impl<T: Real> Out<T> {
    fn new(verdict: i32) -> Self {
        Out {
            verdict,
            values: [T::c(f64::NAN); 6],
            word: 0,
        }
    }
}

/// The checks, by record tag: name and what the verdict means.
pub const CHECKS: [(&str, &str); 13] = [
    (
        "closure7",
        "7 frictionless 3-D contacts: 2 form, 1 relative, 0 not closed; margin, rank",
    ),
    (
        "analysis7",
        "full analysis of 7 contacts: verdict; margin, sigma_min, sigma_max, epsilon, volume",
    ),
    (
        "epsilon7",
        "epsilon of 7 contacts, budget 64 facets: 1; value, direction[0..2]",
    ),
    (
        "elastic4",
        "elastic planar grasp: membership of u (1/0); capacity t*(u)",
    ),
    ("planar4", "four-contact test: form closed (1/0); margin"),
    ("regions4", "region membership: inside all four (1/0)"),
    (
        "vgrip",
        "v-grip test: 1 contracting, -1 expanding, 0 none; margin",
    ),
    (
        "wire",
        "plan decode + telemetry encode: 1; plan id, contacts, margin; word = FNV-1a of telemetry",
    ),
    (
        "wrenches7",
        "part of closure7: the 7 wrenches alone: 1; their first entry",
    ),
    (
        "simplex7",
        "part of closure7: the simplex-grasp analysis: 1 closed, 0 not; min λ",
    ),
    (
        "tick_regions",
        "per-tick check of a regions plan (4 arcs): reason code (0 none); region slack, margin",
    ),
    (
        "tick_jaws",
        "per-tick check of a two-jaw plan: reason code (0 none); region slack, margin",
    ),
    (
        "tick_vgrip",
        "per-tick check of a v-grip plan: reason code (0 none); seat slack, margin",
    ),
];

/// A per-tick check's input: the plan (decoded when it arrived) and what
/// the controller sensed this tick.
#[derive(Clone, Debug)]
pub struct TickIn {
    /// The plan.
    pub plan: Plan,
    /// The sensed contacts.
    pub sensed: heapless::Vec<Contact, MAX_CONTACTS>,
    /// The clamp force.
    pub force: f32,
    /// The jaw separation.
    pub jaw: f32,
}

/// A tick record's payload: `[frame length: u16 LE][plan frame][n: u8][n × 6 f32][force][jaw]`.
fn tick_in(b: &[u8]) -> Option<TickIn> {
    let len = usize::from(u16::from_le_bytes([*b.first()?, *b.get(1)?]));
    let frame = b.get(2..2 + len)?;
    let plan = match wire::decode(frame) {
        Ok(wire::Frame {
            msg: Message::Plan(p),
            ..
        }) => p,
        _ => return None,
    };
    let rest = b.get(2 + len..)?;
    let n = usize::from(*rest.first()?);
    let words = rest.get(1..)?;
    let f = |i: usize| word::<f32>(words, i);
    let mut sensed = heapless::Vec::new();
    for k in 0..n {
        let c = Contact {
            p: [f(6 * k), f(6 * k + 1), f(6 * k + 2)],
            n: [f(6 * k + 3), f(6 * k + 4), f(6 * k + 5)],
        };
        sensed.push(c).ok()?;
    }
    Some(TickIn {
        plan,
        sensed,
        force: f(6 * n),
        jaw: f(6 * n + 1),
    })
}

/// A safe reason as a small code (0: none), for the verdict of the tick checks.
pub fn reason_code(r: SafeReason) -> i32 {
    match r {
        SafeReason::None => 0,
        SafeReason::ClosureLost => 1,
        SafeReason::MarginLow => 2,
        SafeReason::SigmaLow => 3,
        SafeReason::OutOfRegion { contact } => 100 + i32::from(contact),
        SafeReason::ContactLost => 4,
        SafeReason::ForceLimit => 5,
        SafeReason::JawLimit => 6,
        SafeReason::CheckError => 7,
        SafeReason::ElasticLimit => 8,
        SafeReason::NotSeated { jaw } => 200 + i32::from(jaw),
        SafeReason::CrossCheck => 9,
        _ => 99,
    }
}

/// One control tick's checks of a plan ([`fixel_core::check::check`],
/// holding: the force and jaw bands too), with the wrench capacity of
/// [`closure7`] (8: frictionless contacts); f32 only, as the wire is.
#[inline(never)]
pub fn tick_check(t: &TickIn) -> Out<f32> {
    let s = Sensed {
        contacts: &t.sensed,
        force: t.force,
        jaw: t.jaw,
    };
    let (ck, reason) = check::<8>(&t.plan, &s, true);
    let mut o = Out::new(reason_code(reason));
    o.values[0] = ck.region_slack;
    o.values[1] = ck.margin;
    o
}

/// The i-th little-endian f32 of `b` as T (0 past the end).
fn word<T: Real>(b: &[u8], i: usize) -> T {
    let mut w = [0u8; 4];
    if let Some(s) = b.get(4 * i..4 * i + 4) {
        w.copy_from_slice(s);
    }
    T::c(f64::from(f32::from_le_bytes(w)))
}

/// A check's input as a controller holds it, decoded from its record
/// beforehand: the decoding is not part of the check's cost.
// No heap: a tick's plan cannot be boxed, and an input lives once, on the stack.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Input<'a, T> {
    /// 7 spatial contacts.
    Seven([Contact3<T>; 7]),
    /// 4 planar contacts.
    Four([Contact2<T>; 4]),
    /// 4 planar contacts and a load.
    Loaded([Contact2<T>; 4], [T; 3]),
    /// 4 regions and 4 contact parameters.
    Regions([Interval<T>; 4], [T; 4]),
    /// Two notches: vertex, then the two edge normals.
    Notches([[T; 6]; 2]),
    /// A wire frame.
    Bytes(&'a [u8]),
    /// A plan and one tick's sensing.
    Tick(TickIn),
}

fn seven<T: Real>(b: &[u8]) -> [Contact3<T>; 7] {
    core::array::from_fn(|k| Contact3 {
        p: [word(b, 6 * k), word(b, 6 * k + 1), word(b, 6 * k + 2)],
        n: [word(b, 6 * k + 3), word(b, 6 * k + 4), word(b, 6 * k + 5)],
    })
}

fn four<T: Real>(b: &[u8]) -> [Contact2<T>; 4] {
    core::array::from_fn(|k| Contact2 {
        p: [word(b, 4 * k), word(b, 4 * k + 1)],
        n: [word(b, 4 * k + 2), word(b, 4 * k + 3)],
    })
}

/// The input of check `id` from its record's payload.
pub fn decode<T: Real>(id: u8, b: &[u8]) -> Option<Input<'_, T>> {
    Some(match id {
        0 | 1 | 2 | 8 | 9 => Input::Seven(seven(b)),
        3 => Input::Loaded(four(b), [word(b, 16), word(b, 17), word(b, 18)]),
        4 => Input::Four(four(b)),
        5 => Input::Regions(
            core::array::from_fn(|k| Interval {
                lo: word(b, 2 * k),
                hi: word(b, 2 * k + 1),
            }),
            [word(b, 8), word(b, 9), word(b, 10), word(b, 11)],
        ),
        6 => Input::Notches(core::array::from_fn(|k| {
            core::array::from_fn(|i| word(b, 6 * k + i))
        })),
        7 => Input::Bytes(b),
        10..=12 => Input::Tick(tick_in(b)?),
        _ => return None,
    })
}

fn verdict_code(v: Verdict) -> i32 {
    match v {
        Verdict::Form => 2,
        Verdict::Relative { .. } => 1,
        Verdict::NotClosed => 0,
    }
}

fn wrenches_of<T: Real>(cs: &[Contact3<T>; 7]) -> Result<Wrenches<T, 8>, fixel_core::Error> {
    Wrenches::from_spatial(cs, ContactModel::Frictionless, Frame::default())
}

/// 7-contact closure verdict with margin.
#[inline(never)]
pub fn closure7<T: Real>(cs: &[Contact3<T>; 7]) -> Out<T> {
    let Ok(g) = wrenches_of(cs) else {
        return Out::new(-1);
    };
    let Ok(c) = closure(&g) else {
        return Out::new(-2);
    };
    let mut o = Out::new(verdict_code(c.verdict));
    o.values[0] = c.margin.unwrap_or(T::c(f64::NAN));
    o.values[1] = T::c(c.rank as f64);
    o
}

/// The full 7-contact analysis, epsilon on a 64-facet budget.
#[inline(never)]
pub fn analysis7<T: Real>(cs: &[Contact3<T>; 7]) -> Out<T> {
    let Ok(g) = wrenches_of(cs) else {
        return Out::new(-1);
    };
    let opts = Options {
        epsilon: true,
        epsilon_budget: 64,
    };
    let Ok(a) = analyze(&g, &opts) else {
        return Out::new(-2);
    };
    let mut o = Out::new(verdict_code(a.closure.verdict));
    let nan = T::c(f64::NAN);
    o.values[0] = a.closure.margin.unwrap_or(nan);
    o.values[1] = a.singular.min;
    o.values[2] = a.singular.max;
    o.values[3] = match a.epsilon {
        Some(Ok(e)) => e.value,
        _ => nan,
    };
    o.values[4] = a.simplex.map_or(nan, |s| s.volume);
    o
}

/// Epsilon of 7 contacts within a 64-facet budget.
#[inline(never)]
pub fn epsilon7<T: Real>(cs: &[Contact3<T>; 7]) -> Out<T> {
    let Ok(g) = wrenches_of(cs) else {
        return Out::new(-1);
    };
    let Ok(e) = epsilon(&g, 64) else {
        return Out::new(-2);
    };
    let mut o = Out::new(1);
    o.values[0] = e.value;
    o.values[1..4].copy_from_slice(&e.direction[..3]);
    o
}

/// Elastic planar grasp (unit stiffness, auto preload, force limits 4):
/// membership of the load u and the capacity along it.
#[inline(never)]
pub fn elastic4<T: Real>(cs: &[Contact2<T>; 4], u: &[T; 3]) -> Out<T> {
    let Ok(g) = Wrenches::<T, 8>::from_planar(cs, ContactModel::Frictionless, Frame::default())
    else {
        return Out::new(-1);
    };
    let Ok(e) = Elastic::new(&g, &[T::one(); 4]) else {
        return Out::new(-2);
    };
    let Ok(pre) = e.auto_preload(T::one()) else {
        return Out::new(-3);
    };
    let Ok(env) = e.envelope(&pre[..4], &[T::c(4.0); 4], None) else {
        return Out::new(-4);
    };
    let Ok(m) = env.load_membership(u) else {
        return Out::new(-5);
    };
    let mut o = Out::new(i32::from(m.all()));
    o.values[0] = match env.capacity(u) {
        Ok(Capacity::Limited { scale, .. }) => scale,
        Ok(Capacity::Unbounded) => T::c(f64::INFINITY),
        Err(_) => T::c(f64::NAN),
    };
    o
}

/// The four-contact test of Cornellà–Suárez on 4 planar contacts.
#[inline(never)]
pub fn planar4_test<T: Real>(cs: &[Contact2<T>; 4]) -> Out<T> {
    let Ok(p) = planar4(cs) else {
        return Out::new(-1);
    };
    let mut o = Out::new(i32::from(p.form_closed));
    o.values[0] = p.margin;
    o
}

/// Four independent regions (no period) and four contact parameters.
#[inline(never)]
pub fn regions4<T: Real>(regions: &[Interval<T>; 4], u: &[T; 4]) -> Out<T> {
    let Ok(r) = Regions4::new(*regions, None) else {
        return Out::new(-1);
    };
    Out::new(i32::from(r.contains(*u)))
}

/// The v-grip test of two notches (vertex, then the two edge normals).
#[inline(never)]
pub fn vgrip_test<T: Real>(notches: &[[T; 6]; 2]) -> Out<T> {
    let notch = |w: &[T; 6]| Notch::new([w[0], w[1]], [w[2], w[3]], [w[4], w[5]], T::zero());
    let (Ok(a), Ok(c)) = (notch(&notches[0]), notch(&notches[1])) else {
        return Out::new(-1);
    };
    let Ok(t) = vgrip::test(&a, &c) else {
        return Out::new(-2);
    };
    let mut o = Out::new(match t.kind {
        Some(VKind::Contracting) => 1,
        Some(VKind::Expanding) => -1,
        None => 0,
    });
    o.values[0] = t.margin;
    o
}

/// The wrench matrix of 7 contacts alone (a part of [`closure7`]'s cost).
#[inline(never)]
pub fn wrenches7<T: Real>(cs: &[Contact3<T>; 7]) -> Out<T> {
    let Ok(g) = wrenches_of(cs) else {
        return Out::new(-1);
    };
    let mut o = Out::new(1);
    o.values[0] = g.columns().first().map_or(T::zero(), |c| c[0]);
    o
}

/// The simplex-grasp analysis of 7 contacts (a part of [`closure7`]'s cost).
#[inline(never)]
pub fn simplex7<T: Real>(cs: &[Contact3<T>; 7]) -> Out<T> {
    let Ok(g) = wrenches_of(cs) else {
        return Out::new(-1);
    };
    match fixel_core::simplex_grasp(&g) {
        Ok(Some(s)) => {
            let mut o = Out::new(i32::from(s.is_closed()));
            o.values[0] = s.min;
            o
        }
        Ok(None) => Out::new(-2),
        Err(_) => Out::new(-3),
    }
}

/// FNV-1a of bytes: a hash the host recomputes to compare encodings.
pub fn fnv1a(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0x811c_9dc5u32, |h, b| {
        (h ^ u32::from(*b)).wrapping_mul(0x0100_0193)
    })
}

/// Decodes a plan frame, then encodes the telemetry of holding it (its
/// contacts sensed where planned); f32 only, as the wire is.
#[inline(never)]
pub fn wire_check(b: &[u8]) -> Out<f32> {
    let plan = match wire::decode(b) {
        Ok(wire::Frame {
            msg: Message::Plan(p),
            ..
        }) => p,
        Ok(_) => return Out::new(-1),
        Err(e) => return Out::new(-(i32::from(e.code()) + 100)),
    };
    let mut sensed = heapless::Vec::new();
    for c in &plan.contacts {
        if sensed.push(c.at).is_err() {
            return Out::new(-2);
        }
    }
    let t = Telemetry {
        tick: 1,
        state: State::Hold,
        reason: SafeReason::None,
        plan_id: plan.plan_id,
        jaw: plan.jaw_separation.min,
        sensed,
        checks: wire::Checks::default(),
        deadline_misses: 0,
    };
    let frame = wire::Frame {
        request_id: 1,
        msg: Message::Telemetry(t),
    };
    let mut buf = [0u8; wire::MAX_FRAME];
    let Ok(bytes) = wire::encode(&frame, &mut buf) else {
        return Out::new(-3);
    };
    let mut o = Out::new(1);
    o.values[0] = plan.plan_id as f32;
    o.values[1] = plan.contacts.len() as f32;
    o.values[2] = plan.planned_margin;
    o.word = fnv1a(bytes);
    o
}

/// Runs check `id` on its decoded input (`None`: no such check, an input
/// of another check, or the wire check, which is f32 only: [`wire_check`]).
#[inline(always)]
pub fn run<T: Real>(id: u8, input: &Input<'_, T>) -> Option<Out<T>> {
    Some(match (id, input) {
        (0, Input::Seven(c)) => closure7(c),
        (1, Input::Seven(c)) => analysis7(c),
        (2, Input::Seven(c)) => epsilon7(c),
        (3, Input::Loaded(c, u)) => elastic4(c, u),
        (4, Input::Four(c)) => planar4_test(c),
        (5, Input::Regions(r, u)) => regions4(r, u),
        (6, Input::Notches(n)) => vgrip_test(n),
        (8, Input::Seven(c)) => wrenches7(c),
        (9, Input::Seven(c)) => simplex7(c),
        _ => return None,
    })
}

/// The records of a vector file: (tag, payload).
pub fn records(mut v: &[u8]) -> impl Iterator<Item = (u8, &[u8])> {
    core::iter::from_fn(move || {
        let (&id, rest) = v.split_first()?;
        let len = rest.get(..3)?;
        let n = usize::from(len[0]) | usize::from(len[1]) << 8 | usize::from(len[2]) << 16;
        let payload = rest.get(3..3 + n)?;
        v = rest.get(3 + n..)?;
        Some((id, payload))
    })
}
