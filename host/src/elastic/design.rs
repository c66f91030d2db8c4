//! Fixture design (Xiong, Ding & Wang §5; ALGORITHMS.md §2.9): from
//! candidate fixel sites choose locators, a clamp and supplementary supports.
//!
//! 1. **Locators**: n sites (n = 3 planar, 6 spatial) with rank G_L = n
//!    (C-determinacy), maximizing the locating-accuracy score
//!    √det(G_L G_Lᵀ) = |det G_L| (D-optimal: the volume of the error
//!    ellipsoid d = G_L⁻ᵀ ε_L for unit normal errors is 1/|det G_L|).
//!    All n-subsets are scored when there are at most [`EXHAUSTIVE`] of
//!    them, otherwise a greedy pick plus best-swap exchange is used.
//! 2. **Clamp**: a site p with −p ∈ int R(G_L) (the one-clamp relative
//!    form-closure test of §2.9 step 3: λ = −G_L⁻¹p > 0), among them the
//!    one with the most uniform inner forces (largest min λ̂_i of the
//!    simplex grasp, Σλ̂ = 1; §2.4 MMI). Locator sets are tried in
//!    decreasing score until one admits a clamp.
//! 3. **Preload**: the simplex grasp's inner forces scaled so that the
//!    clamp pushes with `clamp_force` (Prop. 1).
//! 4. **Supports** (§2.9 step 7): greedily, the remaining site whose
//!    Sherman–Morrison update [`fixel_core::elastic::Elastic::with_support`]
//!    most shrinks the motion under the task loads (Σ_w ‖d(w)‖), or without
//!    loads most lowers the compliance trace, subject to: it never pulls
//!    (its force A_a·w ≥ 0 under every task load: supports touch with zero
//!    preload and can only push), no contact of the fixture lifts off under
//!    a task load, and locators plus support are not form closed
//!    (int R*\[G_a\] ≠ ∅: the part can still be put in). C-determinacy is kept
//!    (rank cannot drop).

use crate::elastic::HostElastic;
use crate::elastic::analysis::{ElasticError, PerWrench};
use crate::rigid::grasp::{CAPACITY, GraspError, GraspIn, HostWrenches};
use fixel_core::combination::next_combination;
use fixel_core::elastic::Elastic;
use fixel_core::linalg::{MAX_SQ, solve};
use fixel_core::{Verdict, Wrenches, closure};
use serde::{Deserialize, Serialize};

/// Largest number of locator subsets scored exhaustively.
pub const EXHAUSTIVE: u64 = 200_000;

/// What a candidate site may be used for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Anything.
    #[default]
    Any,
    /// Locators only.
    Locator,
    /// Clamps only.
    Clamp,
    /// Supports only.
    Support,
}

/// The design problem.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The wrench matrix G: one wrench per candidate site (frictionless contacts).
    pub wrenches: HostWrenches,
    /// Roles of the candidates.
    pub roles: Vec<Role>,
    /// Stiffness of each candidate.
    pub stiffness: Vec<f64>,
    /// Force of the clamp in the preload.
    pub clamp_force: f64,
    /// Task loads (external wrenches on the part).
    pub loads: Vec<Vec<f64>>,
    /// Largest number of supports to add.
    pub max_supports: usize,
}

/// A support that was added.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SupportOut {
    /// Candidate index.
    pub index: usize,
    /// Motion shrink Σ_w (‖d(w)‖ − ‖d⁺(w)‖) (with loads) or compliance-trace drop.
    pub gain: f64,
    /// Its force under each task load.
    pub forces: Vec<f64>,
    /// max |Sherman–Morrison compliance − full recomputation| (a check).
    pub update_residual: f64,
}

/// A support candidate that was not used, and why.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Rejected {
    /// Candidate index.
    pub index: usize,
    /// Why.
    pub reason: String,
}

/// Result of one task load on the final fixture.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct LoadOut {
    /// The load.
    pub wrench: Vec<f64>,
    /// Total contact forces λ0 + A w (fixture order: locators, clamp, supports).
    pub total_forces: Vec<f64>,
    /// All ≥ 0.
    pub all_contacts_push: bool,
    /// ‖d(w)‖ without and with the supports.
    pub motion_norm: [f64; 2],
}

/// A designed fixture.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Design {
    /// Wrench-space dimension.
    pub dim: usize,
    /// Candidate indices of the locators.
    pub locators: Vec<usize>,
    /// √det(G_L G_Lᵀ).
    pub locating_score: f64,
    /// 1 / cond(G_L) is not computed; the criterion used.
    pub criterion: &'static str,
    /// Locator sets scored (rank n).
    pub locator_sets_scored: usize,
    /// Rank of the locator sets tried before the chosen one (0 = best score).
    pub locator_sets_skipped: usize,
    /// Whether the locator search was exhaustive.
    pub exhaustive: bool,
    /// Candidate index of the clamp.
    pub clamp: usize,
    /// All clamp sites feasible for the chosen locators.
    pub feasible_clamps: Vec<usize>,
    /// Simplex inner forces (Σ = 1), locators then clamp.
    pub inner_forces: Vec<f64>,
    /// Preload (clamp = clamp_force), locators, clamp, supports (0).
    pub preload: Vec<f64>,
    /// Supports added, in order.
    pub supports: Vec<SupportOut>,
    /// Supports not used.
    pub rejected_supports: Vec<Rejected>,
    /// Candidate indices of the whole fixture in order.
    pub fixture: Vec<usize>,
    /// Closure of the final fixture ("form" | "relative").
    pub closure: &'static str,
    /// Rank of the final fixture = n.
    pub c_determinate: bool,
    /// Stiffness matrix of the final fixture.
    pub stiffness_matrix: Vec<Vec<f64>>,
    /// Task loads on the final fixture.
    pub loads: Vec<LoadOut>,
}

fn sub(g: &HostWrenches, idx: &[usize]) -> HostWrenches {
    let n = g.dim();
    let cols: Vec<&[f64]> = idx.iter().map(|&i| &g.columns()[i][..n]).collect();
    Wrenches::from_raw(&cols).unwrap_or_else(|_| Wrenches::new(n).unwrap_or_else(|_| g.clone()))
}

/// |det| of the n × n matrix with columns `idx` (0 when singular).
fn det_cols(g: &HostWrenches, idx: &[usize]) -> f64 {
    let n = g.dim();
    let mut a = [[0.0; MAX_SQ]; MAX_SQ];
    for (c, &i) in idx.iter().enumerate() {
        for (row, x) in a.iter_mut().zip(&g.columns()[i][..n]) {
            row[c] = *x;
        }
    }
    solve(n, a, [0.0; MAX_SQ], 1e-10).map_or(0.0, |(_, d)| d.abs())
}

/// λ = −G_L⁻¹ p.
fn clamp_coeffs(g: &HostWrenches, loc: &[usize], c: usize) -> Option<Vec<f64>> {
    let n = g.dim();
    let mut a = [[0.0; MAX_SQ]; MAX_SQ];
    let mut b = [0.0; MAX_SQ];
    for (col, &i) in loc.iter().enumerate() {
        for (row, x) in a.iter_mut().zip(&g.columns()[i][..n]) {
            row[col] = *x;
        }
    }
    for (br, x) in b.iter_mut().zip(&g.columns()[c][..n]) {
        *br = -x;
    }
    solve(n, a, b, 1e-10).map(|(x, _)| x[..n].to_vec())
}

fn binom(n: usize, k: usize) -> u64 {
    if k > n {
        return 0;
    }
    let mut r: u64 = 1;
    for i in 0..k as u64 {
        r = r.saturating_mul(n as u64 - i) / (i + 1);
    }
    r
}

/// Rank-n locator sets with their scores, best first.
fn locator_sets(g: &HostWrenches, pool: &[usize]) -> (Vec<(f64, Vec<usize>)>, bool) {
    let n = g.dim();
    let scale = g
        .columns()
        .iter()
        .map(|c| c[..n].iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    let tol = 1e-9 * scale.powi(n as i32);
    let mut out = Vec::new();
    if pool.len() < n {
        return (out, true);
    }
    if binom(pool.len(), n) <= EXHAUSTIVE {
        let mut comb: Vec<usize> = (0..n).collect();
        loop {
            let idx: Vec<usize> = comb.iter().map(|&c| pool[c]).collect();
            let d = det_cols(g, &idx);
            if d > tol {
                out.push((d, idx));
            }
            if !next_combination(&mut comb, pool.len()) {
                break;
            }
        }
        out.sort_by(|a, b| b.0.total_cmp(&a.0));
        return (out, true);
    }
    // Greedy start (columns that add the most Gram volume), then best swaps.
    let mut chosen: Vec<usize> = Vec::new();
    for _ in 0..n {
        let best = pool
            .iter()
            .copied()
            .filter(|p| !chosen.contains(p))
            .map(|p| {
                let mut t = chosen.clone();
                t.push(p);
                (gram_det(g, &t), p)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, p)) = best {
            chosen.push(p);
        }
    }
    let mut cur = det_cols(g, &chosen);
    loop {
        let mut improved = false;
        for k in 0..n {
            for &p in pool {
                if chosen.contains(&p) {
                    continue;
                }
                let mut t = chosen.clone();
                t[k] = p;
                let d = det_cols(g, &t);
                if d > cur * (1.0 + 1e-12) {
                    chosen = t;
                    cur = d;
                    improved = true;
                }
            }
        }
        if !improved {
            break;
        }
    }
    if cur > tol {
        out.push((cur, chosen));
    }
    (out, false)
}

/// det of the Gram matrix of columns `idx` (k × k).
fn gram_det(g: &HostWrenches, idx: &[usize]) -> f64 {
    let n = g.dim();
    let k = idx.len();
    let mut a = [[0.0; MAX_SQ]; MAX_SQ];
    for (i, &p) in idx.iter().enumerate() {
        for (j, &q) in idx.iter().enumerate() {
            a[i][j] = (0..n).map(|r| g.columns()[p][r] * g.columns()[q][r]).sum();
        }
    }
    solve(k, a, [0.0; MAX_SQ], 1e-12).map_or(0.0, |(_, d)| d.abs())
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn motion_norm(e: &HostElastic, w: &[f64]) -> f64 {
    e.motion(w).map_or(f64::INFINITY, |d| norm(&d[..e.dim()]))
}

fn trace(e: &HostElastic) -> f64 {
    let c = e.compliance();
    (0..e.dim()).map(|i| c[i][i]).sum()
}

/// Designs a fixture, or says why none exists.
pub fn design(p: &Problem) -> Result<Design, String> {
    let g = &p.wrenches;
    let n = g.dim();
    let m = g.len();
    let pool: Vec<usize> = (0..m)
        .filter(|&i| matches!(p.roles[i], Role::Any | Role::Locator))
        .collect();
    let (sets, exhaustive) = locator_sets(g, &pool);
    if sets.is_empty() {
        let max_rank = fixel_core::linalg::span::<f64, CAPACITY>(
            &pool.iter().map(|&i| g.columns()[i]).collect::<Vec<_>>(),
            n,
        )
        .rank;
        return Err(format!(
            "no C-determinate locator set: the {} locator candidates span only rank {max_rank} of the {n}-dimensional wrench space (need {n} independent ones)",
            pool.len()
        ));
    }
    let clamps: Vec<usize> = (0..m)
        .filter(|&i| matches!(p.roles[i], Role::Any | Role::Clamp))
        .collect();
    for (skipped, (score, loc)) in sets.iter().enumerate() {
        let mut feasible = Vec::new();
        let mut best: Option<(f64, usize, Vec<f64>)> = None;
        for &c in clamps.iter().filter(|c| !loc.contains(c)) {
            let Some(l) = clamp_coeffs(g, loc, c) else {
                continue;
            };
            let mx = l.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1.0);
            if l.iter().all(|x| *x > 1e-9 * mx) {
                feasible.push(c);
                let s: f64 = l.iter().sum::<f64>() + 1.0;
                let mut inner: Vec<f64> = l.iter().map(|x| x / s).collect();
                inner.push(1.0 / s);
                let mn = inner.iter().fold(f64::INFINITY, |a, x| a.min(*x));
                if best.as_ref().is_none_or(|b| mn > b.0) {
                    best = Some((mn, c, inner));
                }
            }
        }
        let Some((_, clamp, inner)) = best else {
            continue;
        };
        return finish(
            p,
            loc.clone(),
            *score,
            sets.len(),
            skipped,
            exhaustive,
            clamp,
            feasible,
            inner,
        );
    }
    Err(format!(
        "no clamp site: for none of the {} C-determinate locator sets does a clamp candidate p satisfy −p ∈ int R(G_L) (λ = −G_L⁻¹p > 0), so no one-clamp fixture is relatively form closed",
        sets.len()
    ))
}

/// The candidate support that stiffens the fixture most (its gain, index,
/// updated grasp and forces under the task loads), or, when none may be
/// added, why each candidate was rejected.
#[allow(clippy::type_complexity)]
fn best_support(
    p: &Problem,
    e: &HostElastic,
    loc: &[usize],
    pool: &[usize],
    preload: &[f64],
) -> Result<(f64, usize, HostElastic, Vec<f64>), Vec<(usize, String)>> {
    let g = &p.wrenches;
    let n = g.dim();
    let mut best: Option<(f64, usize, HostElastic, Vec<f64>)> = None;
    let mut reasons: Vec<(usize, String)> = Vec::new();
    for &c in pool {
        let col = &g.columns()[c][..n];
        let mut acc = loc.to_vec();
        acc.push(c);
        if closure(&sub(g, &acc)).is_ok_and(|cl| cl.verdict == Verdict::Form) {
            reasons.push((c, "locators plus this support are form closed: the part could not be put in (int R*[G_a] = ∅)".into()));
            continue;
        }
        let Ok(ep) = e.with_support(col, p.stiffness[c]) else {
            reasons.push((c, "the rank-1 update failed".into()));
            continue;
        };
        let forces = match support_forces(p, &ep, preload) {
            Ok(f) => f,
            Err(r) => {
                reasons.push((c, r));
                continue;
            }
        };
        let gain = if p.loads.is_empty() {
            trace(e) - trace(&ep)
        } else {
            p.loads
                .iter()
                .map(|w| motion_norm(e, w) - motion_norm(&ep, w))
                .sum()
        };
        if best.as_ref().is_none_or(|b| gain > b.0) {
            best = Some((gain, c, ep, forces));
        }
    }
    best.ok_or(reasons)
}

/// The force of the new support (the last contact of `ep`) under each task
/// load, or why it may not be added: it would pull, or another contact
/// would lift off.
fn support_forces(p: &Problem, ep: &HostElastic, preload: &[f64]) -> Result<Vec<f64>, String> {
    let m1 = ep.len();
    let mut forces = Vec::new();
    for (wi, w) in p.loads.iter().enumerate() {
        let Ok(ls) = ep.effective_forces(w) else {
            return Err(format!("task load {wi} is outside span G"));
        };
        let fa = ls[m1 - 1];
        forces.push(fa);
        if fa < 0.0 {
            return Err(format!(
                "it would pull under task load {wi} (force {fa:.4e}): unilateral supports only push"
            ));
        }
        if let Some(j) = (0..m1 - 1).find(|&j| preload[j] + ls[j] < 0.0) {
            return Err(format!(
                "fixture contact {j} would lift off under task load {wi}"
            ));
        }
    }
    Ok(forces)
}

/// The largest entry of the difference of two grasps' n × n compliances
/// (the rank-1 update against a fresh factorization).
fn compliance_gap(a: &HostElastic, b: &HostElastic, n: usize) -> f64 {
    let (ca, cb) = (a.compliance(), b.compliance());
    let mut res = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            res = res.max((ca[i][j] - cb[i][j]).abs());
        }
    }
    res
}

/// The contact forces (preload + load) and motions of the final fixture
/// under each task load.
fn load_outcomes(
    loads: &[Vec<f64>],
    base: &HostElastic,
    e: &HostElastic,
    preload: &[f64],
) -> Vec<LoadOut> {
    loads
        .iter()
        .map(|w| {
            let ls = e
                .effective_forces(w)
                .map(|l| l[..e.len()].to_vec())
                .unwrap_or_default();
            let total: Vec<f64> = ls.iter().zip(preload).map(|(a, b)| a + b).collect();
            LoadOut {
                wrench: w.clone(),
                all_contacts_push: total.iter().all(|x| *x >= 0.0),
                total_forces: total,
                motion_norm: [motion_norm(base, w), motion_norm(e, w)],
            }
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn finish(
    p: &Problem,
    loc: Vec<usize>,
    score: f64,
    scored: usize,
    skipped: usize,
    exhaustive: bool,
    clamp: usize,
    feasible: Vec<usize>,
    inner: Vec<f64>,
) -> Result<Design, String> {
    let g = &p.wrenches;
    let n = g.dim();
    let mut fixture = loc.clone();
    fixture.push(clamp);
    let gs = sub(g, &fixture);
    let k: Vec<f64> = fixture.iter().map(|&i| p.stiffness[i]).collect();
    let base: HostElastic = Elastic::new(&gs, &k)
        .map_err(|e| format!("the locators and clamp do not form an elastic grasp: {e}"))?;
    let lc = inner[n];
    let mut preload: Vec<f64> = inner.iter().map(|x| x / lc * p.clamp_force).collect();
    let mut e = base.clone();
    let mut supports = Vec::new();
    let mut rejected = Vec::new();
    let mut pool: Vec<usize> = (0..g.len())
        .filter(|i| !fixture.contains(i) && matches!(p.roles[*i], Role::Any | Role::Support))
        .collect();
    for _ in 0..p.max_supports {
        let best = best_support(p, &e, &loc, &pool, &preload);
        let (gain, c, ep, forces) = match best {
            Ok(b) => b,
            Err(reasons) => {
                for (c, r) in reasons {
                    rejected.push(Rejected {
                        index: c,
                        reason: r,
                    });
                }
                pool.clear();
                break;
            }
        };
        if !(gain > 0.0) {
            break;
        }
        fixture.push(c);
        let full: HostElastic = Elastic::new(
            &sub(g, &fixture),
            &fixture.iter().map(|&i| p.stiffness[i]).collect::<Vec<_>>(),
        )
        .map_err(|er| format!("recomputation failed: {er}"))?;
        supports.push(SupportOut {
            index: c,
            gain,
            forces,
            update_residual: compliance_gap(&ep, &full, n),
        });
        preload.push(0.0);
        e = ep;
        pool.retain(|&x| x != c);
    }
    for &c in &pool {
        if !rejected.iter().any(|r| r.index == c) && !fixture.contains(&c) {
            rejected.push(Rejected {
                index: c,
                reason: "not needed (support budget used, or it would not stiffen)".into(),
            });
        }
    }
    let gf = sub(g, &fixture);
    let cl = closure(&gf).map_err(|er| er.to_string())?;
    let closure_s = match cl.verdict {
        Verdict::Form => "form",
        Verdict::Relative { .. } => "relative",
        Verdict::NotClosed => return Err("internal: the final fixture is not closed".into()),
    };
    e.check_preload(&preload)
        .map_err(|er| format!("internal: preload check failed: {er}"))?;
    let ks = e.stiffness();
    let loads = load_outcomes(&p.loads, &base, &e, &preload);
    Ok(Design {
        dim: n,
        locators: loc,
        locating_score: score,
        criterion: "sqrt(det(G_L G_L^T)) = |det G_L| (D-optimal)",
        locator_sets_scored: scored,
        locator_sets_skipped: skipped,
        exhaustive,
        clamp,
        feasible_clamps: feasible,
        inner_forces: inner,
        preload,
        supports,
        rejected_supports: rejected,
        fixture,
        closure: closure_s,
        c_determinate: cl.rank == n,
        stiffness_matrix: (0..n).map(|a| ks[a][..n].to_vec()).collect(),
        loads,
    })
}

/// A candidate site.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CandidateIn {
    /// Point.
    pub p: Vec<f64>,
    /// Inward unit normal.
    pub n: Vec<f64>,
    /// "any" (default) | "locator" | "clamp" | "support".
    #[serde(default)]
    pub role: Role,
}

/// A design problem as written in a file (the input of `fixel design`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignIn {
    /// Candidate sites, all planar or all spatial.
    pub candidates: Vec<CandidateIn>,
    /// Optional part outline (planar) for the SVG.
    #[serde(default)]
    pub outer: Option<Vec<[f64; 2]>>,
    /// Stiffness per candidate (default 1).
    #[serde(default)]
    pub stiffness: Option<PerWrench>,
    /// Clamp force of the preload (default 1).
    #[serde(default)]
    pub clamp_force: Option<f64>,
    /// Task loads (external wrenches on the part).
    #[serde(default)]
    pub loads: Vec<Vec<f64>>,
    /// Most supports to add (default 2).
    #[serde(default)]
    pub supports: Option<usize>,
    /// Torque length scale L.
    #[serde(default)]
    pub torque_scale: Option<f64>,
    /// Torque reference point.
    #[serde(default)]
    pub reference_point: Option<Vec<f64>>,
    /// Free-form description.
    #[serde(default)]
    pub description: Option<String>,
}

/// The outcome of [`analyse`] (the JSON report of `fixel design`).
#[derive(Serialize, Debug)]
pub struct Report {
    /// Whether a fixture was found.
    pub found: bool,
    /// Why not, when none was found.
    pub reason: Option<String>,
    /// The design.
    #[serde(flatten)]
    pub design: Option<Design>,
}

/// Builds the [`Problem`] from the input, validating every field.
pub fn problem(input: &DesignIn, normalize: bool) -> Result<Problem, ElasticError> {
    let grasp = GraspIn {
        contacts: Some(
            input
                .candidates
                .iter()
                .map(|c| crate::rigid::grasp::ContactIn {
                    p: c.p.clone(),
                    n: c.n.clone(),
                })
                .collect(),
        ),
        torque_scale: input.torque_scale,
        reference_point: input.reference_point.clone(),
        ..GraspIn::default()
    };
    // Frictionless contacts: the candidates' wrench matrix is the grasp's.
    // Points and normals are validated with field names (reported as `contacts`).
    let g = grasp.wrenches(normalize).map_err(|e| match e {
        GraspError::Invalid(m) => ElasticError::Invalid(m.replace("contacts", "candidates")),
        o => o.into(),
    })?;
    let stiffness = match &input.stiffness {
        None => vec![1.0; g.len()],
        Some(k) => k.expand(g.len(), "stiffness", "candidate")?,
    };
    if let Some(i) = stiffness.iter().position(|k| !(k.is_finite() && *k > 0.0)) {
        return Err(invalid(format!(
            "field `stiffness[{i}]`: must be a finite number > 0"
        )));
    }
    let clamp_force = input.clamp_force.unwrap_or(1.0);
    if !(clamp_force.is_finite() && clamp_force > 0.0) {
        return Err(invalid("field `clamp_force`: must be a finite number > 0"));
    }
    for (i, w) in input.loads.iter().enumerate() {
        if w.len() != g.dim() || !w.iter().all(|x| x.is_finite()) {
            return Err(invalid(format!(
                "field `loads[{i}]`: must be {} finite numbers",
                g.dim()
            )));
        }
    }
    Ok(Problem {
        wrenches: g,
        roles: input.candidates.iter().map(|c| c.role).collect(),
        stiffness,
        clamp_force,
        loads: input.loads.clone(),
        max_supports: input.supports.unwrap_or(2),
    })
}

/// Designs the fixture of a design input: found, or why not.
pub fn analyse(input: &DesignIn, normalize: bool) -> Result<Report, ElasticError> {
    let p = problem(input, normalize)?;
    Ok(match design(&p) {
        Ok(d) => Report {
            found: true,
            reason: None,
            design: Some(d),
        },
        Err(r) => Report {
            found: false,
            reason: Some(r),
            design: None,
        },
    })
}

fn invalid(msg: impl Into<String>) -> ElasticError {
    ElasticError::Invalid(msg.into())
}
