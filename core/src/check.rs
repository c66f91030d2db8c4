//! The controller's per-tick checks of a [`Plan`] against what it senses.
//!
//! [`check`] runs what the plan's [`Spec`] promises, all in `f32`, on the
//! stack, in bounded time (one closure LP and one σ_min at most, the rest
//! O(contacts · arc points)). A regions plan needs no LP: its arcs promise
//! closure, and the O(1) four-contact test checks the promise.
//!
//! | spec | checks (first failure wins, in this order) |
//! |---|---|
//! | `Grasp` | contact lost; each contact within its radius (`OutOfRegion`); closure, margin, σ_min |
//! | `Regions` | contact lost; each contact in its arc; the four-contact test agrees (`CrossCheck`) |
//! | `Jaws` | contact lost; each jaw at its point; separation above the elastic limit (`ElasticLimit`) |
//! | `VGrip` | contact lost; each jaw seated (`NotSeated`); closure, margin, σ_min |
//! | `Fixture` | each planned contact matched by place (a support: `SupportLost`); closure, margin, σ_min |
//! | `Sheet` | both jaws seated (`NotSeated`), each support sensed in place (`SupportLost`); closure of the jaws' four contacts |
//!
//! and, while holding, the clamp force and jaw separation bands of every plan.

use crate::planar4::planar4;
use crate::wire::{
    Arc, Checks, Contact, Model, Plan, PlannedContact, SafeReason, Spec, VGrip, Verdict,
};
use crate::{Contact2, Contact3, ContactModel, Frame, Real, Verdict as CoreVerdict, Wrenches};

/// What the controller sensed this tick.
#[derive(Clone, Copy, Debug)]
pub struct Sensed<'a> {
    /// The sensed contacts: in the plan's order (a fixture's in any order,
    /// matched by place; a sheet's four jaw contacts, then its supports).
    pub contacts: &'a [Contact],
    /// The clamp force.
    pub force: f32,
    /// The jaw separation.
    pub jaw: f32,
}

/// The first failure found (later ones do not replace it).
struct First(SafeReason);

impl First {
    fn set(&mut self, r: SafeReason) {
        if self.0 == SafeReason::None {
            self.0 = r;
        }
    }
}

/// Clamps a figure into what telemetry accepts (|x| ≤ 1e6, so ±∞ → ±1e6; NaN → 0).
fn bounded(x: f32) -> f32 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-1.0e6, 1.0e6)
    }
}

fn index(i: usize) -> u8 {
    i.min(255) as u8
}

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).root()
}

/// The checks of one tick, with `W` the wrench capacity of the closure test
/// (contacts × cone edges). `holding` adds the force and jaw bands.
pub fn check<const W: usize>(plan: &Plan, s: &Sensed, holding: bool) -> (Checks, SafeReason) {
    let mut ck = Checks {
        force: bounded(s.force).max(0.0),
        ..Checks::default()
    };
    let mut fail = First(SafeReason::None);
    let fixture = matches!(plan.spec, Spec::Fixture { .. });
    // A fixture names which contact is missing (its supports by their own reason).
    if s.contacts.len() < plan.contacts.len() && !fixture {
        fail.set(SafeReason::ContactLost);
    }
    // A sheet's sensed contacts: its four jaw contacts, then its supports.
    let (grip, under) = match plan.spec {
        Spec::Sheet { .. } => s.contacts.split_at(s.contacts.len().min(4)),
        _ => (s.contacts, &[][..]),
    };
    let (slack, outside) = match &plan.spec {
        Spec::Grasp | Spec::Jaws(_) => disc_slack(plan, s.contacts),
        Spec::Regions(arcs) => arc_slack(arcs, s.contacts),
        Spec::VGrip(v) => seat_slack(v, s.contacts),
        Spec::Fixture { supports } => fixture_slack(plan, *supports, s.contacts),
        Spec::Sheet {
            jaws,
            supports,
            support_tol,
        } => {
            let (a, first) = seat_slack(jaws, grip);
            let (b, second) = support_slack(supports, *support_tol, under);
            (a.min(b), first.or(second))
        }
    };
    ck.region_slack = bounded(slack);
    if let Some(r) = outside {
        fail.set(r);
    }
    match &plan.spec {
        Spec::Jaws(j) => {
            if !(s.jaw >= j.elastic_limit) {
                fail.set(SafeReason::ElasticLimit);
            }
        }
        // The regions promise closure; the O(1) four-contact test checks the promise.
        Spec::Regions(_) => {
            let closed = four_contact_test(s.contacts);
            ck.verdict = if closed {
                Verdict::Form
            } else {
                Verdict::NotClosed
            };
            if !closed {
                fail.set(SafeReason::CrossCheck);
            }
        }
        Spec::Grasp | Spec::VGrip(_) | Spec::Fixture { .. } | Spec::Sheet { .. } => {
            if let Some(r) = closure_checks::<W>(&mut ck, plan, grip) {
                fail.set(r);
            }
        }
    }
    if holding {
        if !plan.clamp_force.contains(s.force) {
            fail.set(SafeReason::ForceLimit);
        }
        if !plan.jaw_separation.contains(s.jaw) {
            fail.set(SafeReason::JawLimit);
        }
    }
    (ck, fail.0)
}

/// How far sensed contact `s` is inside planned contact `pc`'s disc
/// (radius − distance), and whether its normal is inside the disc's cone.
fn in_disc(pc: &PlannedContact, s: &Contact) -> (f32, bool) {
    let d2: f32 = (s.p.iter().zip(pc.at.p.iter()))
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    let cos: f32 = s.n.iter().zip(pc.at.n.iter()).map(|(a, b)| a * b).sum();
    (pc.radius - d2.root(), cos >= pc.min_cos)
}

/// Least (radius − distance) over the contacts, and the first contact
/// outside its disc or normal cone.
fn disc_slack(plan: &Plan, sensed: &[Contact]) -> (f32, Option<SafeReason>) {
    let mut slack = f32::INFINITY;
    let mut outside = None;
    for (i, (s, pc)) in sensed.iter().zip(plan.contacts.iter()).enumerate() {
        let (sl, normal_ok) = in_disc(pc, s);
        slack = slack.min(sl);
        if !(sl >= 0.0 && normal_ok) && outside.is_none() {
            outside = Some(SafeReason::OutOfRegion { contact: index(i) });
        }
    }
    (slack, outside)
}

/// A fixture's contacts, matched by place: each planned contact (locators,
/// clamp, then the last `supports` supports) must have a sensed contact
/// within its radius and normal cone. Returns the least slack of the
/// matches and the first planned contact without one: a support is
/// `SupportLost`, another `ContactLost` (fewer sensed) or `OutOfRegion`.
fn fixture_slack(plan: &Plan, supports: u8, sensed: &[Contact]) -> (f32, Option<SafeReason>) {
    let n = plan.contacts.len();
    let first_support = n.saturating_sub(usize::from(supports));
    let mut slack = f32::INFINITY;
    let mut missing = None;
    for (i, pc) in plan.contacts.iter().enumerate() {
        let best = (sensed.iter())
            .map(|s| in_disc(pc, s))
            .filter(|(_, normal_ok)| *normal_ok)
            .map(|(sl, _)| sl)
            .fold(f32::NEG_INFINITY, f32::max);
        slack = slack.min(best);
        if !(best >= 0.0) && missing.is_none() {
            missing = Some(if i >= first_support {
                SafeReason::SupportLost { contact: index(i) }
            } else if sensed.len() < n {
                SafeReason::ContactLost
            } else {
                SafeReason::OutOfRegion { contact: index(i) }
            });
        }
    }
    (slack, missing)
}

/// A sheet's supports: each must have a sensed contact within `tol` of it
/// (in the sheet's plane). Returns the least slack and the first support
/// without one (`SupportLost`, counted on from the four jaw contacts).
fn support_slack(supports: &[[f32; 2]], tol: f32, sensed: &[Contact]) -> (f32, Option<SafeReason>) {
    let mut slack = f32::INFINITY;
    let mut missing = None;
    for (k, q) in supports.iter().enumerate() {
        let best = (sensed.iter())
            .map(|s| tol - dist([s.p[0], s.p[1]], *q))
            .fold(f32::NEG_INFINITY, f32::max);
        slack = slack.min(best);
        if !(best >= 0.0) && missing.is_none() {
            missing = Some(SafeReason::SupportLost {
                contact: index(4 + k),
            });
        }
    }
    (slack, missing)
}

/// How far a sensed contact is inside an arc: `tol` − its distance from
/// the polyline (−∞ past the arc's ends), and whether its normal is within
/// the nearest segment's cone.
fn in_arc(arc: &Arc, c: &Contact) -> (f32, bool) {
    let q = [c.p[0], c.p[1]];
    let mut best = (f32::INFINITY, false);
    for w in arc.points.windows(2) {
        let [a, b] = [w.first(), w.last()];
        let (Some(a), Some(b)) = (a, b) else { continue };
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        if !(len2 > 0.0) {
            continue;
        }
        let t = ((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1]) / len2;
        if !(0.0..=1.0).contains(&t) {
            continue; // past this segment's ends: another segment (or none) covers it
        }
        let foot = [a[0] + t * d[0], a[1] + t * d[1]];
        let dd = dist(q, foot);
        if dd < best.0 {
            // The part is on the left of a → b: the inward normal is the left perpendicular.
            let len = len2.root();
            let m = [-d[1] / len, d[0] / len];
            best = (dd, c.n[0] * m[0] + c.n[1] * m[1] >= arc.min_cos);
        }
    }
    (arc.tol - best.0, best.1)
}

/// Least arc slack over the contacts, and the first contact out of its arc.
fn arc_slack(arcs: &[Arc], sensed: &[Contact]) -> (f32, Option<SafeReason>) {
    let mut slack = f32::INFINITY;
    let mut outside = None;
    for (i, (arc, c)) in arcs.iter().zip(sensed).enumerate() {
        let (sl, normal_ok) = in_arc(arc, c);
        slack = slack.min(sl);
        if !(sl >= 0.0 && normal_ok) && outside.is_none() {
            outside = Some(SafeReason::OutOfRegion { contact: index(i) });
        }
    }
    (slack, outside)
}

/// Least (seat_tol − distance of a jaw centre from its planned centre), and
/// the first jaw not seated. A jaw's centre is sensed through its two
/// contacts: each lies at `c + r n_k`, so `c = p − r n` (their mean).
fn seat_slack(v: &VGrip, sensed: &[Contact]) -> (f32, Option<SafeReason>) {
    let mut slack = f32::INFINITY;
    let mut outside = None;
    for (jaw, (pair, planned)) in sensed.chunks(2).zip(v.centres.iter()).enumerate() {
        let mut c = [0.0f32; 2];
        for s in pair {
            for (ck, (p, n)) in c.iter_mut().zip(s.p.iter().zip(s.n.iter())) {
                *ck += (p - v.radius * n) / pair.len() as f32;
            }
        }
        let sl = v.seat_tol - dist(c, *planned);
        slack = slack.min(sl);
        if !(sl >= 0.0) && outside.is_none() {
            outside = Some(SafeReason::NotSeated { jaw: index(jaw) });
        }
    }
    (slack, outside)
}

/// The four-contact test of Cornellà–Suárez on four planar sensed contacts.
fn four_contact_test(sensed: &[Contact]) -> bool {
    let c = |k: usize| {
        sensed.get(k).map(|s| Contact2 {
            p: [s.p[0], s.p[1]],
            n: [s.n[0], s.n[1]],
        })
    };
    match (c(0), c(1), c(2), c(3)) {
        (Some(a), Some(b), Some(d), Some(e)) => planar4(&[a, b, d, e]).is_ok_and(|r| r.form_closed),
        _ => false,
    }
}

fn core_model(m: Model) -> ContactModel<f32> {
    match m {
        Model::Frictionless => ContactModel::Frictionless,
        Model::Coulomb { mu, edges } => ContactModel::Coulomb { mu, edges },
        Model::SoftFinger { mu, edges, torsion } => ContactModel::SoftFinger { mu, edges, torsion },
    }
}

/// The wrenches of the sensed contacts (planar or spatial as the plan says).
pub fn sensed_wrenches<const W: usize>(
    plan: &Plan,
    sensed: &[Contact],
) -> Result<Wrenches<f32, W>, crate::Error> {
    let frame = Frame {
        reference: [0.0; 3],
        torque_scale: plan.torque_scale,
    };
    let model = core_model(plan.model);
    let n = sensed.len().min(crate::wire::MAX_CONTACTS);
    if plan.dim == 2 {
        let mut cs = [Contact2 {
            p: [0.0f32; 2],
            n: [1.0, 0.0],
        }; crate::wire::MAX_CONTACTS];
        for (dst, s) in cs.iter_mut().zip(sensed) {
            *dst = Contact2 {
                p: [s.p[0], s.p[1]],
                n: [s.n[0], s.n[1]],
            };
        }
        Wrenches::from_planar(cs.get(..n).unwrap_or(&[]), model, frame)
    } else {
        let mut cs = [Contact3 {
            p: [0.0f32; 3],
            n: [1.0, 0.0, 0.0],
        }; crate::wire::MAX_CONTACTS];
        for (dst, s) in cs.iter_mut().zip(sensed) {
            *dst = Contact3 { p: s.p, n: s.n };
        }
        Wrenches::from_spatial(cs.get(..n).unwrap_or(&[]), model, frame)
    }
}

/// Closure, margin t* and σ_min(G) of the sensed contacts into `ck`, and
/// the first of them that fails the plan. Not inlined: its frame (the
/// wrench matrix, the LP's tableau) is only on the stack of the plans
/// that need it, not of the jaws' and regions' checks.
#[inline(never)]
fn closure_checks<const W: usize>(
    ck: &mut Checks,
    plan: &Plan,
    sensed: &[Contact],
) -> Option<SafeReason> {
    let g = sensed_wrenches::<W>(plan, sensed);
    let found = g.and_then(|g| Ok((crate::closure(&g)?, crate::singular_values(&g)?)));
    let Ok((c, sv)) = found else {
        return Some(SafeReason::CheckError);
    };
    ck.verdict = match c.verdict {
        CoreVerdict::Form => Verdict::Form,
        CoreVerdict::Relative { rank } => Verdict::Relative {
            rank: rank.clamp(1, 6) as u8,
        },
        CoreVerdict::NotClosed => Verdict::NotClosed,
    };
    let m = c.margin.unwrap_or(0.0);
    ck.margin = if m.is_finite() {
        m.clamp(0.0, 1.0)
    } else {
        0.0
    };
    ck.margin_slack = ck.margin - plan.min_margin;
    ck.sigma_min = bounded(sv.min).max(0.0);
    if !c.is_form_closed() {
        Some(SafeReason::ClosureLost)
    } else if ck.margin < plan.min_margin {
        Some(SafeReason::MarginLow)
    } else if ck.sigma_min < plan.min_sigma {
        Some(SafeReason::SigmaLow)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::{Band, Jaws};

    fn contact(p: [f32; 2], n: [f32; 2]) -> Contact {
        Contact {
            p: [p[0], p[1], 0.0],
            n: [n[0], n[1], 0.0],
        }
    }

    fn plan(contacts: &[Contact], spec: Spec) -> Plan {
        Plan {
            dim: 2,
            torque_scale: 1.0,
            contacts: contacts
                .iter()
                .map(|c| PlannedContact {
                    at: *c,
                    radius: 0.05,
                    min_cos: 0.98,
                })
                .collect(),
            jaw_separation: Band {
                min: 1.8,
                max: 1.95,
            },
            preload: 1.0,
            clamp_force: Band { min: 0.5, max: 2.0 },
            valid_ms: 1000,
            spec,
            ..Plan::default()
        }
    }

    fn arc(a: [f32; 2], b: [f32; 2]) -> Arc {
        Arc {
            points: [a, b].into_iter().collect(),
            tol: 0.01,
            min_cos: 0.98,
        }
    }

    /// The 2 × 2 square's four contacts (form closed) and, for each, the
    /// stretch ±0.2 of its edge around it, run counter-clockwise.
    fn square() -> ([Contact; 4], Spec) {
        let c = [
            contact([-1.0, 0.5], [1.0, 0.0]),
            contact([1.0, -0.5], [-1.0, 0.0]),
            contact([0.5, -1.0], [0.0, 1.0]),
            contact([-0.5, 1.0], [0.0, -1.0]),
        ];
        let arcs = [
            arc([-1.0, 0.7], [-1.0, 0.3]),
            arc([1.0, -0.7], [1.0, -0.3]),
            arc([0.3, -1.0], [0.7, -1.0]),
            arc([-0.3, 1.0], [-0.7, 1.0]),
        ];
        (c, Spec::Regions(arcs.into_iter().collect()))
    }

    fn run(plan: &Plan, sensed: &[Contact], jaw: f32, force: f32) -> (Checks, SafeReason) {
        let s = Sensed {
            contacts: sensed,
            force,
            jaw,
        };
        check::<16>(plan, &s, true)
    }

    #[test]
    fn contacts_anywhere_in_their_arcs_pass_and_one_past_its_end_fails() {
        let (c, spec) = square();
        let p = plan(&c, spec);
        let (ck, r) = run(&p, &c, 1.9, 1.0);
        assert_eq!((r, ck.verdict), (SafeReason::None, Verdict::Form));
        assert!((ck.region_slack - 0.01).abs() < 1e-6);
        // Slid along the edge to its arc's far end (x = 0.7): still in.
        let mut s = c;
        s[2].p[0] = 0.69;
        assert_eq!(run(&p, &s, 1.9, 1.0).1, SafeReason::None);
        // Past it, or off the edge by more than tol, or turned: out.
        s[2].p[0] = 0.71;
        assert_eq!(
            run(&p, &s, 1.9, 1.0).1,
            SafeReason::OutOfRegion { contact: 2 }
        );
        let mut s = c;
        s[0].p[0] = -1.02;
        assert_eq!(
            run(&p, &s, 1.9, 1.0).1,
            SafeReason::OutOfRegion { contact: 0 }
        );
        let mut s = c;
        s[3].n = [0.3, -0.954, 0.0];
        assert_eq!(
            run(&p, &s, 1.9, 1.0).1,
            SafeReason::OutOfRegion { contact: 3 }
        );
        // A lost contact is named before anything else.
        assert_eq!(run(&p, &c[..3], 1.9, 1.0).1, SafeReason::ContactLost);
    }

    /// Arcs that are not independent regions: the sensed contacts are in
    /// them, the four-contact test finds no closure, and the check says so.
    #[test]
    fn the_four_contact_test_catches_regions_that_do_not_hold() {
        let (mut c, _) = square();
        c[3] = contact([0.5, 1.0], [0.0, -1.0]); // torque balance lost (t* = 0)
        let (_, spec) = square();
        let Spec::Regions(mut arcs) = spec else {
            unreachable!()
        };
        arcs[3] = arc([0.7, 1.0], [0.3, 1.0]);
        let p = plan(&c, Spec::Regions(arcs));
        let (ck, r) = run(&p, &c, 1.9, 1.0);
        assert_eq!(
            (r, ck.verdict),
            (SafeReason::CrossCheck, Verdict::NotClosed)
        );
    }

    #[test]
    fn jaws_stop_at_the_elastic_limit_and_keep_their_bands() {
        let c = [
            contact([-1.0, 0.0], [1.0, 0.0]),
            contact([1.0, 0.0], [-1.0, 0.0]),
        ];
        let jaws = Jaws {
            sigma0: 2.0,
            sigma_star: 1.9,
            elastic_limit: 1.7,
            stiffness: 10.0,
            quality_fraction: 0.9,
        };
        let p = plan(&c, Spec::Jaws(jaws));
        assert_eq!(p.validate(), Ok(()));
        assert_eq!(run(&p, &c, 1.9, 1.0).1, SafeReason::None);
        assert_eq!(run(&p, &c, 1.75, 2.5).1, SafeReason::ForceLimit);
        assert_eq!(run(&p, &c, 1.75, 1.5).1, SafeReason::JawLimit);
        assert_eq!(run(&p, &c, 1.69, 3.1).1, SafeReason::ElasticLimit);
        assert_eq!(run(&p, &c, f32::NAN, 1.0).1, SafeReason::ElasticLimit);
    }

    /// The square's four contacts as a fixture whose last is a support:
    /// losing the support names it; losing another is a lost contact.
    #[test]
    fn a_fixture_names_the_support_it_lost() {
        let (c, _) = square();
        let p = plan(&c, Spec::Fixture { supports: 1 });
        assert_eq!(p.validate(), Ok(()));
        let (ck, r) = run(&p, &c, 1.9, 1.0);
        assert_eq!((r, ck.verdict), (SafeReason::None, Verdict::Form));
        // Sensed in another order: matched by place, still held.
        let shuffled = [c[2], c[0], c[3], c[1]];
        assert_eq!(run(&p, &shuffled, 1.9, 1.0).1, SafeReason::None);
        assert_eq!(
            run(&p, &c[..3], 1.9, 1.0).1,
            SafeReason::SupportLost { contact: 3 }
        );
        let no_locator = [c[0], c[2], c[3]];
        assert_eq!(run(&p, &no_locator, 1.9, 1.0).1, SafeReason::ContactLost);
        let mut moved = c;
        moved[1].p[1] += 0.2;
        assert_eq!(
            run(&p, &moved, 1.9, 1.0).1,
            SafeReason::OutOfRegion { contact: 1 }
        );
    }

    /// Two round jaws (radius 0.1) seated at (∓1, 0), each touching two
    /// edges: their four contacts (form closed) and the v-grip.
    fn two_jaws() -> ([Contact; 4], VGrip) {
        let (r, centres) = (0.1f32, [[-1.0f32, 0.0], [1.0, 0.0]]);
        let normals = [[[0.6, 0.8], [0.6, -0.8]], [[-0.6, 0.8], [-0.6, -0.8]]];
        let mut c = [Contact::default(); 4];
        for (k, s) in c.iter_mut().enumerate() {
            let (centre, n) = (centres[k / 2], normals[k / 2][k % 2]);
            *s = contact([centre[0] + r * n[0], centre[1] + r * n[1]], n);
        }
        let v = VGrip {
            vertices: centres,
            centres,
            radius: r,
            seat_tol: 0.05,
            sensitivity: 1.0,
        };
        (c, v)
    }

    /// A sheet: the v-grip's four contacts, then a contact per support.
    #[test]
    fn a_sheet_names_the_support_it_lost() {
        let (c, jaws) = two_jaws();
        let supports = [[0.0f32, 2.0], [3.0, -1.0]];
        let spec = Spec::Sheet {
            jaws,
            supports: supports.into_iter().collect(),
            support_tol: 0.1,
        };
        let p = plan(&c, spec);
        assert_eq!(p.validate(), Ok(()));
        let under = |q: [f32; 2]| Contact {
            p: [q[0], q[1], 0.0],
            n: [0.0, 0.0, 1.0],
        };
        let all = [
            c[0],
            c[1],
            c[2],
            c[3],
            under(supports[0]),
            under(supports[1]),
        ];
        let (ck, reason) = run(&p, &all, 1.9, 1.0);
        assert_eq!((reason, ck.verdict), (SafeReason::None, Verdict::Form));
        assert_eq!(
            run(&p, &all[..5], 1.9, 1.0).1,
            SafeReason::SupportLost { contact: 5 }
        );
        let first_gone = [c[0], c[1], c[2], c[3], under(supports[1])];
        assert_eq!(
            run(&p, &first_gone, 1.9, 1.0).1,
            SafeReason::SupportLost { contact: 4 }
        );
    }

    #[test]
    fn a_vgrip_jaw_that_leaves_its_vertex_is_not_seated() {
        let (c, v) = two_jaws();
        let p = plan(&c, Spec::VGrip(v));
        let (ck, reason) = run(&p, &c, 1.9, 1.0);
        assert_eq!((reason, ck.verdict), (SafeReason::None, Verdict::Form));
        let mut s = c;
        s[2].p[1] += 0.06;
        s[3].p[1] += 0.06;
        assert_eq!(run(&p, &s, 1.9, 1.0).1, SafeReason::NotSeated { jaw: 1 });
    }
}
