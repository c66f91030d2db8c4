//! `fixel._fixel`: the native half of the Python package `fixel`.
//!
//! Each function is one library call of `fixel-host`, with the GIL released
//! while it runs. Inputs are numpy arrays, or a file path or a dict of the
//! file's fields; reports come back as the JSON text the CLI's `--json`
//! prints (the pure-Python half, `python/fixel`, parses it into typed
//! objects), so a report's fields and values are the CLI's by construction.
//! Errors are the CLI's messages as [`InputError`] (exit code 2 there) or
//! [`InternalError`] (exit code 1).

mod batch;
mod capabilities;
mod inputs;

use fixel_host::error::CliError;
use pyo3::prelude::*;

pyo3::create_exception!(
    _fixel,
    InputError,
    pyo3::exceptions::PyValueError,
    "The input is wrong: the message names the file or field (the CLI's exit code 2)."
);
pyo3::create_exception!(
    _fixel,
    InternalError,
    pyo3::exceptions::PyRuntimeError,
    "fixel itself failed on a valid input (the CLI's exit code 1)."
);

/// The Python exception of a CLI error, with the CLI's message.
pub(crate) fn py_err(e: CliError) -> PyErr {
    match e {
        CliError::Input(_) => InputError::new_err(e.to_string()),
        CliError::Internal(_) => InternalError::new_err(e.to_string()),
        CliError::Interrupted(_) => pyo3::exceptions::PyKeyboardInterrupt::new_err(e.to_string()),
    }
}

/// An [`InputError`] with the CLI's wording ("bad input: …").
pub(crate) fn input_error(msg: impl Into<String>) -> PyErr {
    py_err(CliError::Input(msg.into()))
}

/// The report as the JSON text of the CLI's `--json`.
pub(crate) fn json_of<T: serde::Serialize>(report: &T) -> PyResult<String> {
    serde_json::to_string(report)
        .map_err(|e| py_err(CliError::Internal(format!("JSON output failed: {e}"))))
}

#[pymodule]
mod _fixel {
    #[pymodule_export]
    use super::batch::{closure_batch, wrench_matrix};
    #[pymodule_export]
    use super::capabilities::{
        Catalog, analyse_grasp, deform, design, design_mesh, elastic, grasp_mesh, read_mesh,
        read_polygon, regions, unilateral, vgrip,
    };
    #[pymodule_export]
    use super::{InputError, InternalError};

    /// The version of the fixel crates this module was built from.
    #[pymodule_export]
    const VERSION: &str = env!("CARGO_PKG_VERSION");
}
