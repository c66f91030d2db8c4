//! A two-jaw deform-closure grasp as one library call: [`grasp`] builds the
//! model of a meshed part and finds the optimal jaw separation for a given
//! pair of jaws or the best pair ([`Jaws`]).

use crate::deform::{AllPairs, DeformError, Model, Optimum, Options, PairData, SetupTimes};
use crate::fem::mesh::Mesh;
use crate::geom::P2;
use crate::part::Material;
use std::time::Instant;

/// Where the jaws go: a given pair of boundary points, or the best pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Jaws {
    /// Jaws at the perimeter nodes nearest these two points.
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
            let (i, j) = (model.nearest_perimeter(a), model.nearest_perimeter(b));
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
