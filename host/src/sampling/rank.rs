//! The whole run: find the candidates, evaluate them and their trials in
//! batches on all cores, rank them.

use super::robust::{perturbed, trial_mu};
use super::{Candidate, MAX_SAMPLES, MAX_TRIALS, Request, SampleError, antipodal, fingers};
use super::{first_successes, in_units, mu_of, par_map, with_mu};
use crate::rigid::analysis::{Only, Options, Verdict};
use crate::rigid::batch::{Batch, Grasps, Row, analyse_batch};
use crate::rigid::grasp::ModelIn;
use crate::solid::{Solid, V3};

/// A grasp with its evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Ranked {
    /// The grasp.
    pub candidate: Candidate,
    /// Its closure verdict.
    pub verdict: Verdict,
    /// The closure LP's margin t*.
    pub margin: f64,
    /// The Ferrari–Canny epsilon (torques about the centre of mass / L).
    pub epsilon: f64,
    /// Fraction of the trials that close the part (`None`: no trials).
    pub robustness: Option<f64>,
    /// Mean epsilon over the trials, 0 for a trial that does not close.
    pub robust_epsilon: Option<f64>,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled {
    /// The grasps found, best first: by robustness, then epsilon, then attempt.
    pub grasps: Vec<Ranked>,
    /// Attempts made.
    pub attempts: usize,
}

/// The stages of a run, for progress reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Sampling candidates: attempts made of the most allowed.
    Sampling,
    /// Evaluating the candidates and their trials: trials done of all.
    Evaluating,
}

/// Samples, evaluates and ranks grasps on `solid`; `progress(stage, done,
/// of)` is called as the work goes.
pub fn sample(
    solid: &Solid,
    req: &Request,
    progress: &(dyn Fn(Stage, usize, usize) + Sync),
) -> Result<Sampled, SampleError> {
    validate(req)?;
    let most = req.attempts;
    let report = |n: usize| progress(Stage::Sampling, n, most);
    let (found, attempts) = if req.fingers == 2 {
        first_successes(
            req.samples,
            most,
            req.threads,
            |k| antipodal::attempt(solid, req, k),
            &report,
        )
    } else {
        first_successes(
            req.samples,
            most,
            req.threads,
            |k| fingers::attempt(solid, req, k),
            &report,
        )
    };
    let candidates: Vec<Candidate> = found.into_iter().map(|(_, c)| c).collect();
    let grasps = score(solid, req, candidates, progress)?;
    Ok(Sampled { grasps, attempts })
}

/// Evaluates `candidates` (sampled, or a user's own contacts on the
/// mesh) and their robustness trials under `req`, and ranks them: by
/// robustness, then epsilon, then attempt.
pub fn score(
    solid: &Solid,
    req: &Request,
    candidates: Vec<Candidate>,
    progress: &(dyn Fn(Stage, usize, usize) + Sync),
) -> Result<Vec<Ranked>, SampleError> {
    validate(req)?;
    if let Some(c) = candidates.iter().find(|c| c.contacts.len() != req.fingers) {
        return Err(SampleError::Invalid(format!(
            "grasp {}: {} contacts, but the request is for {} fingers",
            c.attempt,
            c.contacts.len(),
            req.fingers
        )));
    }
    let trials = req.robust.trials;
    progress(Stage::Evaluating, 0, trials + 1);
    let sets: Vec<Option<Vec<(V3, V3)>>> = candidates
        .iter()
        .map(|c| Some(c.contacts.clone()))
        .collect();
    let nominal = evaluate(solid, req, req.model, &sets, None)?;
    let mut closed = vec![0usize; candidates.len()];
    let mut eps_sum = vec![0.0; candidates.len()];
    for t in 0..trials {
        progress(Stage::Evaluating, t + 1, trials + 1);
        let mu = trial_mu(req.seed, t, mu_of(&req.model), &req.robust);
        let n = candidates.len();
        let sets = par_map(n, req.threads, |i| {
            perturbed(
                solid,
                &candidates[i],
                (req.seed, t, i, n),
                &req.robust,
                req.max_width,
            )
        });
        let only = (!req.robust.epsilon).then_some(Only::Closure);
        let rows = evaluate(solid, req, with_mu(req.model, mu), &sets, only)?;
        for (i, row) in rows.iter().enumerate() {
            if let Some(r) = row.filter(|r| r.verdict == Some(Verdict::Form)) {
                closed[i] += 1;
                eps_sum[i] += nan0(r.epsilon).max(0.0);
            }
        }
    }
    progress(Stage::Evaluating, trials + 1, trials + 1);
    let score = |x: f64| (trials > 0).then(|| x / trials as f64);
    let mut grasps: Vec<Ranked> = candidates
        .into_iter()
        .zip(nominal)
        .enumerate()
        .map(|(i, (candidate, row))| {
            let row = row.unwrap_or_default();
            Ranked {
                candidate,
                verdict: row.verdict.unwrap_or(Verdict::NotClosed),
                margin: row.margin,
                epsilon: row.epsilon,
                robustness: score(closed[i] as f64),
                robust_epsilon: score(eps_sum[i]).filter(|_| req.robust.epsilon),
            }
        })
        .collect();
    grasps.sort_by(|a, b| {
        let key = |g: &Ranked| (g.robustness.unwrap_or(0.0), nan0(g.epsilon));
        key(b)
            .partial_cmp(&key(a))
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.candidate.attempt.cmp(&b.candidate.attempt))
    });
    Ok(grasps)
}

fn nan0(x: f64) -> f64 {
    if x.is_nan() { 0.0 } else { x }
}

/// The analysis (all of it, or `only` a part) of every contact set that
/// exists (`None` rows for the missing ones), on `req.threads` threads.
pub(super) fn evaluate(
    solid: &Solid,
    req: &Request,
    model: ModelIn,
    sets: &[Option<Vec<(V3, V3)>>],
    only: Option<Only>,
) -> Result<Vec<Option<Row>>, SampleError> {
    let present: Vec<usize> = (0..sets.len()).filter(|&i| sets[i].is_some()).collect();
    let flat = |pick: fn(&(V3, V3)) -> V3| -> Vec<f64> {
        present
            .iter()
            .filter_map(|&i| sets[i].as_ref())
            .flat_map(|s| s.iter().flat_map(pick))
            .collect()
    };
    let (points, normals) = (flat(|c| c.0), flat(|c| c.1));
    let batch = Batch {
        grasps: Grasps::Contacts {
            dim: 3,
            points: &points,
            normals: &normals,
        },
        count: present.len(),
        per_grasp: req.fingers,
        model: in_units(model, solid.units),
        torque_scale: Some(req.torque_scale),
        reference_point: Some(&solid.com),
        outward_normals: false,
    };
    let opts = Options {
        normalize: true,
        ..Options::default()
    };
    let rows = if present.is_empty() {
        Vec::new()
    } else {
        analyse_batch(&batch, &opts, only, req.threads)
            .map_err(|e| SampleError::Analysis(e.to_string()))?
    };
    let mut out = vec![None; sets.len()];
    for (&i, r) in present.iter().zip(rows) {
        out[i] = Some(r);
    }
    Ok(out)
}

/// Refuses a request out of range, naming the field.
fn validate(req: &Request) -> Result<(), SampleError> {
    let bad = |m: String| Err(SampleError::Invalid(m));
    if !(2..=4).contains(&req.fingers) {
        return bad(format!("fingers: must be 2, 3 or 4, got {}", req.fingers));
    }
    if !(1..=MAX_SAMPLES).contains(&req.samples) {
        return bad(format!(
            "samples: must be 1..={MAX_SAMPLES}, got {}",
            req.samples
        ));
    }
    if req.attempts < req.samples || req.attempts > 1000 * MAX_SAMPLES {
        return bad(format!(
            "attempts: must be at least the samples ({}) and at most {}, got {}",
            req.samples,
            1000 * MAX_SAMPLES,
            req.attempts
        ));
    }
    if !(req.max_width > 0.0) {
        return bad(format!("max_width: must be > 0, got {}", req.max_width));
    }
    if !(req.torque_scale > 0.0 && req.torque_scale.is_finite()) {
        return bad(format!(
            "torque_scale: must be a finite number > 0, got {}",
            req.torque_scale
        ));
    }
    if req.robust.trials > MAX_TRIALS {
        return bad(format!(
            "trials: must be at most {MAX_TRIALS}, got {}",
            req.robust.trials
        ));
    }
    let u = req.robust;
    for (name, x) in [
        ("position_sigma", u.position_sigma),
        ("rotation_sigma", u.rotation_sigma),
        ("mu_sigma", u.mu_sigma),
    ] {
        if !(x >= 0.0 && x.is_finite()) {
            return bad(format!("{name}: must be a finite number >= 0, got {x}"));
        }
    }
    if matches!(req.model, ModelIn::Frictionless) {
        return bad(
            "model: frictionless contacts cannot hold a solid with 2 to 4 fingers (7 are needed in 3-D): give a friction model".into(),
        );
    }
    let mu = mu_of(&req.model);
    if !(mu > 0.0 && mu.is_finite()) {
        return bad(format!(
            "model: the friction coefficient must be a finite number > 0, got {mu}"
        ));
    }
    Ok(())
}
