//! Batches of grasps as numpy arrays ([`fixel_host::rigid::batch`]), and a
//! grasp's wrench matrix.

use crate::capabilities::grasp_in;
use crate::inputs::Input;
use crate::{input_error, py_err};
use fixel_host::error::CliError;
use fixel_host::rigid::analysis::{Only, Options};
use fixel_host::rigid::batch::{Batch, Grasps, Row, analyse_batch};
use fixel_host::rigid::grasp::{GraspError, ModelIn};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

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
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let rows = py
        .detach(|| analyse_batch(&batch, &opts, only, threads))
        .map_err(|e| match e.error {
            GraspError::Invalid(_) => input_error(e.to_string()),
            GraspError::Numerical(_) => py_err(CliError::Internal(e.to_string())),
        })?;
    // The wrench space's dimension: 3 for planar contacts, 6 for spatial.
    let n = match batch.grasps {
        Grasps::Contacts { dim, .. } => 3 * (dim - 1),
        Grasps::Wrenches { dim, .. } => dim,
    };
    rows_dict(py, &rows, n)
}

/// The rows as a dict of numpy arrays.
fn rows_dict<'py>(py: Python<'py>, rows: &[Row], n: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&Row) -> f64| PyArray1::from_vec(py, rows.iter().map(f).collect());
    d.set_item(
        "verdict",
        PyArray1::from_vec(py, rows.iter().map(verdict_code).collect()),
    )?;
    d.set_item(
        "rank",
        PyArray1::from_vec(py, rows.iter().map(|r| r.rank as i64).collect()),
    )?;
    d.set_item("margin", col(|r| r.margin))?;
    d.set_item("epsilon", col(|r| r.epsilon))?;
    d.set_item("sigma_min", col(|r| r.sigma_min))?;
    let dirs: Vec<f64> = rows
        .iter()
        .flat_map(|r| r.direction.into_iter().take(n))
        .collect();
    let dirs = PyArray1::from_vec(py, dirs).reshape([rows.len(), n])?;
    d.set_item("direction", dirs)?;
    Ok(d)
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
