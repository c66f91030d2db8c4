//! Robustness by Monte Carlo: each trial moves the grasp as a gripper
//! would miss it (jaws: the jaw line's centre moved and its direction
//! tilted, then the jaws closed again on the part; fingers: each contact
//! moved and put back on the nearest surface point) and draws the
//! friction coefficient; the score is the fraction of trials that still
//! close the part (the closure LP alone, a few microseconds a trial) and,
//! when asked, the mean epsilon over the trials (0 where open; a hull a
//! trial, about 20 times the cost).

use super::antipodal::{jaws, tangents};
use super::{Candidate, stream};
use crate::solid::{Solid, V3, add, dot, scale, sub, unit};
use rand_distr::{Distribution, StandardNormal};

/// The uncertainty the trials draw from (standard deviations).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Uncertainty {
    /// Trials per grasp (0: no robustness score).
    pub trials: usize,
    /// Position error of the gripper (jaw centre) or of each finger, per
    /// axis, in the mesh's units.
    pub position_sigma: f64,
    /// Tilt of the jaw line, in radians (jaws only).
    pub rotation_sigma: f64,
    /// Relative error of the friction coefficient: μ·(1 + σ·N(0, 1)), at least 0.
    pub mu_sigma: f64,
    /// Also the mean epsilon over the trials.
    pub epsilon: bool,
}

/// Stream numbers of the trials, above every attempt's.
const TRIAL_STREAMS: u64 = 1 << 40;

/// The friction coefficient of trial `t`.
pub fn trial_mu(seed: u64, t: usize, mu: f64, u: &Uncertainty) -> f64 {
    let mut rng = stream(seed, TRIAL_STREAMS + t as u64);
    let z: f64 = StandardNormal.sample(&mut rng);
    (mu * (1.0 + u.mu_sigma * z)).max(0.0)
}

/// Candidate `i`'s contacts in trial `t` of `n` candidates; `None` when
/// the moved grasp misses the part or does not fit the jaws.
pub fn perturbed(
    solid: &Solid,
    c: &Candidate,
    (seed, t, i, n): (u64, usize, usize, usize),
    u: &Uncertainty,
    max_width: f64,
) -> Option<Vec<(V3, V3)>> {
    let mut rng = stream(seed, TRIAL_STREAMS * 2 + (t * n + i) as u64);
    let mut gauss = || -> f64 { StandardNormal.sample(&mut rng) };
    let mut offset = |s: f64| [s * gauss(), s * gauss(), s * gauss()];
    match c.jaw {
        Some((axis, _)) => {
            let [a, b] = [c.contacts[0].0, c.contacts[1].0];
            let centre = add(scale(add(a, b), 0.5), offset(u.position_sigma));
            let (t1, t2) = tangents(axis);
            let tilt = add(
                scale(t1, u.rotation_sigma * gauss()),
                scale(t2, u.rotation_sigma * gauss()),
            );
            let axis = unit(add(axis, tilt));
            let [a, b] = jaws(solid, centre, axis)?;
            let fits = dot(sub(b.point, a.point), axis) <= max_width;
            fits.then(|| {
                vec![
                    (a.point, scale(a.normal, -1.0)),
                    (b.point, scale(b.normal, -1.0)),
                ]
            })
        }
        None => c
            .contacts
            .iter()
            .map(|(p, _)| {
                let h = solid.closest(add(*p, offset(u.position_sigma)))?;
                solid
                    .has_normal(h.face)
                    .then(|| (h.point, scale(h.normal, -1.0)))
            })
            .collect(),
    }
}
