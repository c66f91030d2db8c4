//! A two-jaw deform-closure grasp as one library call: [`grasp`] builds the
//! model of a meshed part and finds the optimal jaw separation for a given
//! pair of jaws or the best pair ([`Jaws`]); [`grasp_checked`] adds the
//! refinement check and the [`Verdict`].

use crate::deform::{
    AllPairs, DeformError, Model, Optimum, Options, PairData, SetupTimes, mesh_bytes,
};
use crate::fem::mesh::Mesh;
use crate::geom::P2;
use crate::part::{Material, PartFile, size_area};
use std::time::Instant;

/// `fixel deform`'s default number of σ samples ([`Jaws::AllPairs::samples`]).
pub const DEFAULT_SAMPLES: usize = 64;
/// `fixel deform`'s default largest number of pairs solved exactly.
pub const DEFAULT_MAX_EXACT: usize = 200;

/// Where the jaws go: a given pair of boundary points, or the best pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Jaws {
    /// Jaws at these two boundary points (mesh nodes: a part file's mesh
    /// has them when they lie on its outline).
    Pair([P2; 2]),
    /// The optimal (pair, σ) over all admissible perimeter pairs.
    AllPairs {
        /// Samples of the uniform σ grid (the sampled optimum and the bounds).
        samples: usize,
        /// Largest number of pairs solved exactly.
        max_exact: usize,
    },
}

/// A solved two-jaw deform-closure grasp: the model, the chosen pair and its optimum.
pub struct Solved {
    /// The model (mesh, FEM, perimeter compliance, pair table).
    pub model: Model,
    /// How long setting up the model took.
    pub times: SetupTimes,
    /// The chosen pair's data.
    pub data: PairData,
    /// Its exact optimum σ*.
    pub exact: Optimum,
    /// The all-pairs search, when [`Jaws::AllPairs`].
    pub all: Option<AllPairs>,
    /// Wall time of the optimum search (s).
    pub optimum_secs: f64,
}

impl Solved {
    /// The jaw points of the chosen pair (perimeter nodes of the mesh).
    pub fn jaw_points(&self) -> [P2; 2] {
        let p = self.model.p();
        [
            self.model.pos(self.data.pair / p),
            self.model.pos(self.data.pair % p),
        ]
    }
}

/// Builds the deform-closure model of a meshed part and finds the optimal
/// jaw separation σ* for the given pair or the best pair. `progress(stage,
/// k, n)` is called as the all-pairs search goes.
pub fn grasp(
    mesh: Mesh,
    material: Material,
    opts: Options,
    jaws: Jaws,
    mut progress: impl FnMut(&str, usize, usize),
) -> Result<Solved, DeformError> {
    let (model, times) = Model::new(mesh, material, opts)?;
    let t = Instant::now();
    let (data, exact, all) = match jaws {
        Jaws::Pair([a, b]) => {
            let (i, j) = (model.jaw_node(a)?, model.jaw_node(b)?);
            let v = i * model.p() + j;
            let d = model.pair_data(v)?;
            let o = model.optimum_exact(&d);
            (d, o, None)
        }
        Jaws::AllPairs { samples, max_exact } => {
            let all =
                model.optimum_all_pairs(samples, max_exact, |stage, k, n| progress(stage, k, n));
            let Some((d, o)) = all.best.clone() else {
                return Err(DeformError::NoPositivePair);
            };
            (d, o, Some(all))
        }
    };
    Ok(Solved {
        model,
        times,
        data,
        exact,
        all,
        optimum_secs: t.elapsed().as_secs_f64(),
    })
}

/// A barrier of the part keeps at least this fraction of its height when the
/// element size is halved; a barrier of the mesh does not. Measured
/// (`fixel deform`, point jaws, h → h/2): the foam block's V-notch cage keeps
/// 0.88 of U_A (it falls slowly with the point-load stiffness), a plain
/// rectangle squeezed across its parallel faces keeps 0.01–0.05 (eight-graph)
/// or 0.19–0.22 (four-graph, where it shrinks like h²).
pub const PERSISTS: f64 = 0.5;

/// The escape energy of a solved grasp at its σ* on a finer mesh of the same part.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Refined {
    /// Element size of the finer mesh (None when the caller did not state it).
    pub size: Option<f64>,
    /// Nodes of the finer mesh.
    pub nodes: usize,
    /// Perimeter nodes of the finer mesh.
    pub perimeter: usize,
    /// U_A at the same jaw points and σ* on the finer mesh.
    pub u_a: f64,
    /// That U_A over the coarse one (0 where the coarse one is 0).
    pub ratio: f64,
}

/// Whether the part is held, from the grasp and its refinement check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Deform closure: a positive barrier that persists under refinement.
    Closure,
    /// No barrier at σ*: the jaws let the part escape.
    Escapes,
    /// A barrier on this mesh that collapses on the finer one: an artefact
    /// of the discretisation, not a grasp.
    MeshDependent,
    /// A barrier on this mesh, not checked on a finer one (the mesh was
    /// given, not generated from a size).
    Unrefined,
}

/// Re-solves the escape energy of `solved` on `fine`, a finer mesh of the
/// same part, at the same jaw points and separation σ*.
pub fn refine(solved: &Solved, fine: Mesh, size: Option<f64>) -> Result<Refined, DeformError> {
    let m = &solved.model;
    let p = m.p();
    let (i, j) = (solved.data.pair / p, solved.data.pair % p);
    let (a, b) = (m.pos(i), m.pos(j));
    let (fm, _) = Model::new(fine, m.material, m.opts)?;
    let v = fm.nearest_perimeter(a) * fm.p() + fm.nearest_perimeter(b);
    let u_a = fm.u_a_t(v, fm.to_t(solved.exact.sigma));
    let coarse = solved.exact.escape_energy;
    Ok(Refined {
        size,
        nodes: fm.mesh.nodes.len(),
        perimeter: fm.p(),
        u_a,
        ratio: if coarse > 0.0 { u_a / coarse } else { 0.0 },
    })
}

/// The verdict of a solved grasp and (where the mesh could be refined) its
/// refinement check.
pub fn verdict(solved: &Solved, refined: Option<&Refined>) -> Verdict {
    if !(solved.exact.quality > 0.0) {
        return Verdict::Escapes;
    }
    match refined {
        None => Verdict::Unrefined,
        Some(r) if r.ratio >= PERSISTS => Verdict::Closure,
        Some(_) => Verdict::MeshDependent,
    }
}

/// A grasp with its refinement check and verdict ([`grasp_checked`]).
pub struct Checked {
    /// The grasp on the given mesh.
    pub solved: Solved,
    /// Its barrier on the mesh of half the element size (None: not checked).
    pub refinement: Option<Refined>,
    /// Whether the part is held.
    pub verdict: Verdict,
    /// All-pairs optima whose barrier did not persist, in the order tried
    /// (the search then looked past their pair of boundary runs).
    pub rejected: Vec<Rejected>,
}

/// An all-pairs optimum whose barrier collapsed on the finer mesh.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rejected {
    /// Its jaw points.
    pub points: [P2; 2],
    /// Its quality Q on the given mesh.
    pub quality: f64,
    /// Its refinement check.
    pub refinement: Refined,
}

/// Optima the all-pairs search tries in turn for one whose barrier persists:
/// each try costs one solve on the mesh of half the element size.
pub const MAX_TRIES: usize = 4;

/// Solves the grasp on `mesh` ([`grasp`]) and gives its [`Verdict`]. With
/// `refine_on` = (the part, the element size of `mesh`), the barrier is
/// re-solved ([`refine`]) on the part meshed at half that size with the jaw
/// points as nodes; without it the verdict is at most
/// [`Verdict::Unrefined`]. For [`Jaws::AllPairs`], an optimum whose barrier
/// collapses is rejected and the search looks past it, up to [`MAX_TRIES`]
/// optima ([`Checked::rejected`]). A finer mesh over `opts.memory_limit`
/// (four times the bytes of this one: twice the perimeter) is refused
/// before any work.
pub fn grasp_checked(
    mesh: Mesh,
    material: Material,
    opts: Options,
    jaws: Jaws,
    refine_on: Option<(&PartFile, f64)>,
    progress: impl FnMut(&str, usize, usize),
) -> Result<Checked, DeformError> {
    if refine_on.is_some() {
        let (need, p) = mesh_bytes(&mesh)?;
        if need.saturating_mul(4) > opts.memory_limit {
            return Err(DeformError::TooLarge {
                need: need.saturating_mul(4),
                limit: opts.memory_limit,
                perimeter: 2 * p,
                refining: true,
            });
        }
    }
    let mut progress = progress;
    let mut solved = grasp(mesh, material, opts, jaws, &mut progress)?;
    let Some((part, h)) = refine_on.filter(|_| solved.exact.quality > 0.0) else {
        return Ok(Checked {
            verdict: verdict(&solved, None),
            solved,
            refinement: None,
            rejected: vec![],
        });
    };
    let check = |s: &Solved| -> Result<Refined, DeformError> {
        let fine = part.mesh_outline(size_area(0.5 * h), &s.jaw_points())?;
        refine(s, fine, Some(0.5 * h))
    };
    let refinement = check(&solved)?;
    let (refinement, rejected) = match jaws {
        Jaws::AllPairs { samples, max_exact } => {
            let search = |m: &Model, skip: &dyn Fn(usize) -> bool| {
                m.optimum_all_pairs_except(samples, max_exact, skip, &mut progress)
            };
            look_past(&mut solved, refinement, search, check)?
        }
        Jaws::Pair(_) => (refinement, vec![]),
    };
    Ok(Checked {
        verdict: verdict(&solved, Some(&refinement)),
        solved,
        refinement: Some(refinement),
        rejected,
    })
}

/// While the all-pairs optimum's barrier is the mesh's, searches again
/// (`search`) with the pairs of boundary runs of every rejected optimum
/// skipped, up to [`MAX_TRIES`] optima, and re-`check`s the new one. When
/// none persists, `solved` is put back to the first (the best on this
/// mesh) and every optimum tried is in the list.
fn look_past(
    solved: &mut Solved,
    first: Refined,
    mut search: impl FnMut(&Model, &dyn Fn(usize) -> bool) -> AllPairs,
    check: impl Fn(&Solved) -> Result<Refined, DeformError>,
) -> Result<(Refined, Vec<Rejected>), DeformError> {
    let first_try = (solved.data.clone(), solved.exact, solved.all.clone());
    let runs = solved.model.runs();
    let p = solved.model.p();
    let mut rejected: Vec<Rejected> = vec![];
    let mut refinement = first;
    while verdict(solved, Some(&refinement)) == Verdict::MeshDependent {
        rejected.push(Rejected {
            points: solved.jaw_points(),
            quality: solved.exact.quality,
            refinement,
        });
        if rejected.len() == MAX_TRIES {
            break;
        }
        let families: Vec<(usize, usize)> = rejected
            .iter()
            .map(|r| r.points.map(|q| runs[solved.model.nearest_perimeter(q)]))
            .map(|[a, b]| (a, b))
            .collect();
        let skip = |v: usize| {
            let (a, b) = (runs[v / p], runs[v % p]);
            families.iter().any(|&f| f == (a, b) || f == (b, a))
        };
        let all = search(&solved.model, &skip);
        let Some((d, o)) = all.best.clone().filter(|(_, o)| o.quality > 0.0) else {
            break;
        };
        (solved.data, solved.exact, solved.all) = (d, o, Some(all));
        refinement = check(solved)?;
    }
    if verdict(solved, Some(&refinement)) == Verdict::Closure {
        return Ok((refinement, rejected));
    }
    (solved.data, solved.exact, solved.all) = first_try;
    Ok((first, rejected))
}
