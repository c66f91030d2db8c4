//! Batches of grasps as numpy arrays ([`fixel_host::rigid::batch`]), and a
//! grasp's wrench matrix.

use crate::capabilities::grasp_in;
use crate::inputs::Input;
use crate::{InternalError, input_error, py_err};
use fixel_host::error::CliError;
use fixel_host::rigid::analysis::{Only, Options};
use fixel_host::rigid::batch::{Batch, Grasps, MAX_THREADS, Row, analyse_batch_each};
use fixel_host::rigid::grasp::{GraspError, ModelIn};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray3, PyReadwriteArray1, PyReadwriteArray2,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;

/// A C-contiguous array's numbers and shape, or an error naming `what`.
fn numbers<'a>(a: &'a PyReadonlyArray3<'_, f64>, what: &str) -> PyResult<(&'a [f64], [usize; 3])> {
    let s = a.shape();
    let shape = [s[0], s[1], s[2]];
    let v = a
        .as_slice()
        .map_err(|_| input_error(format!("{what}: the array must be C-contiguous")))?;
    Ok((v, shape))
}

/// The verdict's code in the batch's `verdict` array.
fn verdict_code(r: &Row) -> i8 {
    use fixel_host::rigid::analysis::Verdict;
    match r.verdict {
        None => -1,
        Some(Verdict::NotClosed) => 0,
        Some(Verdict::Relative) => 1,
        Some(Verdict::Form) => 2,
    }
}

/// `fixel.closure` on arrays: `points` and `normals` of shape (N, m, d),
/// d = 2 or 3, or `wrenches` of shape (N, m, d), d = 1..=6. Returns a dict
/// of arrays: `verdict` (int8: -1 not computed, 0 none, 1 relative, 2
/// form), `rank`, `margin`, `epsilon`, `sigma_min` (NaN where not computed
/// or null) and `direction` (N, n), n the wrench space's dimension.
#[pyfunction]
#[pyo3(signature = (*, points=None, normals=None, wrenches=None, model=None,
    torque_scale=None, reference_point=None, normalize=false, outward_normals=false,
    only=None, epsilon=true, epsilon_budget=fixel_core::DEFAULT_EPSILON_BUDGET, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn closure_batch<'py>(
    py: Python<'py>,
    points: Option<PyReadonlyArray3<'py, f64>>,
    normals: Option<PyReadonlyArray3<'py, f64>>,
    wrenches: Option<PyReadonlyArray3<'py, f64>>,
    model: Option<Bound<'py, PyAny>>,
    torque_scale: Option<f64>,
    reference_point: Option<Vec<f64>>,
    normalize: bool,
    outward_normals: bool,
    only: Option<&str>,
    epsilon: bool,
    epsilon_budget: u64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let model: ModelIn = match &model {
        Some(m) => {
            pythonize::depythonize(m).map_err(|e| input_error(format!("field `model`: {e}")))?
        }
        None => ModelIn::Frictionless,
    };
    let only = match only {
        None => None,
        Some("closure") => Some(Only::Closure),
        Some("epsilon") => Some(Only::Epsilon),
        Some(o) => {
            return Err(input_error(format!(
                "only: `{o}` is not one of closure, epsilon (or None for the full report)"
            )));
        }
    };
    if only == Some(Only::Epsilon) && !epsilon {
        return Err(input_error(
            "only='epsilon' and epsilon=False contradict each other",
        ));
    }
    let (grasps, shape) = match (&points, &normals, &wrenches) {
        (Some(p), Some(n), None) => {
            let (pv, ps) = numbers(p, "points")?;
            let (nv, ns) = numbers(n, "normals")?;
            if ps != ns {
                return Err(input_error(format!(
                    "points {ps:?} and normals {ns:?} must have the same shape"
                )));
            }
            let g = Grasps::Contacts {
                dim: ps[2],
                points: pv,
                normals: nv,
            };
            (g, ps)
        }
        (None, None, Some(w)) => {
            let (wv, ws) = numbers(w, "wrenches")?;
            (
                Grasps::Wrenches {
                    dim: ws[2],
                    values: wv,
                },
                ws,
            )
        }
        _ => return Err(input_error("give `points` and `normals`, or `wrenches`")),
    };
    let batch = Batch {
        grasps,
        count: shape[0],
        per_grasp: shape[1],
        model,
        torque_scale,
        reference_point: reference_point.as_deref(),
        outward_normals,
    };
    let opts = Options {
        normalize,
        epsilon,
        epsilon_budget,
    };
    let threads = match threads {
        Some(t) if !(1..=MAX_THREADS).contains(&t) => {
            return Err(input_error(format!(
                "threads: must be 1..={MAX_THREADS}, got {t}"
            )));
        }
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    // The wrench space's dimension: 3 for planar contacts, 6 for spatial
    // (0 for a dimension the batch's check refuses before any work).
    let n = match batch.grasps {
        Grasps::Contacts { dim: 2, .. } => 3,
        Grasps::Contacts { dim: 3, .. } => 6,
        Grasps::Wrenches { dim, .. } if dim <= fixel_core::MAX_DIM => dim,
        _ => 0,
    };
    let out = Columns::new(py, batch.count, n);
    {
        let mut views = out.views()?;
        let sink = Mutex::new(views.slices()?);
        py.detach(|| {
            analyse_batch_each(&batch, &opts, only, threads, |start, rows| {
                if let Ok(mut s) = sink.lock() {
                    s.put(start, rows);
                }
            })
        })
        .map_err(|e| match e.error {
            GraspError::Invalid(_) => input_error(e.to_string()),
            GraspError::Numerical(_) => py_err(CliError::Internal(e.to_string())),
        })?;
    }
    out.into_dict(py)
}

/// The batch's numpy arrays, allocated before the work (zeroed lazily by
/// the allocator, so the workers' first writes fault their pages in, in
/// parallel) and filled block by block: no array of rows in between (that
/// copy took about 8 ms of a 60 ms batch of 100,000).
struct Columns<'py> {
    verdict: Bound<'py, PyArray1<i8>>,
    rank: Bound<'py, PyArray1<i64>>,
    margin: Bound<'py, PyArray1<f64>>,
    epsilon: Bound<'py, PyArray1<f64>>,
    sigma_min: Bound<'py, PyArray1<f64>>,
    direction: Bound<'py, PyArray2<f64>>,
    n: usize,
}

/// The arrays borrowed for writing.
struct Views<'py> {
    verdict: PyReadwriteArray1<'py, i8>,
    rank: PyReadwriteArray1<'py, i64>,
    margin: PyReadwriteArray1<'py, f64>,
    epsilon: PyReadwriteArray1<'py, f64>,
    sigma_min: PyReadwriteArray1<'py, f64>,
    direction: PyReadwriteArray2<'py, f64>,
    n: usize,
}

/// Their memory, which the workers write one block at a time, under a lock.
struct Slices<'a> {
    verdict: &'a mut [i8],
    rank: &'a mut [i64],
    margin: &'a mut [f64],
    epsilon: &'a mut [f64],
    sigma_min: &'a mut [f64],
    direction: &'a mut [f64],
    n: usize,
}

impl<'py> Columns<'py> {
    fn new(py: Python<'py>, count: usize, n: usize) -> Self {
        Columns {
            verdict: PyArray1::zeros(py, count, false),
            rank: PyArray1::zeros(py, count, false),
            margin: PyArray1::zeros(py, count, false),
            epsilon: PyArray1::zeros(py, count, false),
            sigma_min: PyArray1::zeros(py, count, false),
            direction: PyArray2::zeros(py, [count, n], false),
            n,
        }
    }

    fn views(&self) -> PyResult<Views<'py>> {
        Ok(Views {
            verdict: self.verdict.try_readwrite()?,
            rank: self.rank.try_readwrite()?,
            margin: self.margin.try_readwrite()?,
            epsilon: self.epsilon.try_readwrite()?,
            sigma_min: self.sigma_min.try_readwrite()?,
            direction: self.direction.try_readwrite()?,
            n: self.n,
        })
    }

    /// The arrays by the names `fixel.ClosureBatch` reads.
    fn into_dict(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("verdict", self.verdict)?;
        d.set_item("rank", self.rank)?;
        d.set_item("margin", self.margin)?;
        d.set_item("epsilon", self.epsilon)?;
        d.set_item("sigma_min", self.sigma_min)?;
        d.set_item("direction", self.direction)?;
        Ok(d)
    }
}

impl Views<'_> {
    fn slices(&mut self) -> PyResult<Slices<'_>> {
        let contiguous = |_| InternalError::new_err("a new numpy array is not contiguous");
        Ok(Slices {
            verdict: self.verdict.as_slice_mut().map_err(contiguous)?,
            rank: self.rank.as_slice_mut().map_err(contiguous)?,
            margin: self.margin.as_slice_mut().map_err(contiguous)?,
            epsilon: self.epsilon.as_slice_mut().map_err(contiguous)?,
            sigma_min: self.sigma_min.as_slice_mut().map_err(contiguous)?,
            direction: self.direction.as_slice_mut().map_err(contiguous)?,
            n: self.n,
        })
    }
}

impl Slices<'_> {
    /// Writes the rows of grasps `start..start + rows.len()`.
    fn put(&mut self, start: usize, rows: &[Row]) {
        let n = self.n;
        for (k, r) in rows.iter().enumerate() {
            let i = start + k;
            let (Some(v), Some(rk), Some(m), Some(e), Some(s)) = (
                self.verdict.get_mut(i),
                self.rank.get_mut(i),
                self.margin.get_mut(i),
                self.epsilon.get_mut(i),
                self.sigma_min.get_mut(i),
            ) else {
                return;
            };
            *v = verdict_code(r);
            *rk = r.rank as i64;
            (*m, *e, *s) = (r.margin, r.epsilon, r.sigma_min);
            if let (Some(d), Some(src)) = (
                self.direction.get_mut(i * n..(i + 1) * n),
                r.direction.get(..n),
            ) {
                d.copy_from_slice(src);
            }
        }
    }
}

/// The wrench matrix fixel analyses for a grasp (`fixel closure
/// --wrenches`): one row per wrench, torque rows divided by the torque scale.
#[pyfunction]
#[pyo3(signature = (grasp, *, normalize=false, outward_normals=false))]
pub fn wrench_matrix(
    py: Python<'_>,
    grasp: Bound<'_, PyAny>,
    normalize: bool,
    outward_normals: bool,
) -> PyResult<Vec<Vec<f64>>> {
    let input = Input::of(&grasp)?;
    py.detach(|| {
        let g = grasp_in(&input, outward_normals)?;
        g.wrench_rows(normalize)
            .map_err(|e| CliError::from(e).at(&input.place()))
    })
    .map_err(py_err)
}
