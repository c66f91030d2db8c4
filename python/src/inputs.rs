//! Inputs: a file path (`str` or `os.PathLike`) or a dict of the file's
//! fields, read by the CLI's own readers so that a dict and a file with the
//! same fields give the same result and the same errors.

use fixel_host::error::CliError;
use fixel_host::io;
use pyo3::prelude::*;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// A file, or the JSON text of a dict.
pub enum Input {
    /// A JSON or TOML file (or a DXF or Gmsh file where the reader takes one).
    File(PathBuf),
    /// The fields as JSON text.
    Text(String),
}

/// How a dict is named in error messages.
pub const DICT: &str = "<dict>";

impl Input {
    /// A path or a dict (its values JSON types; `fixel` converts numpy
    /// arrays to lists first).
    pub fn of(obj: &Bound<'_, PyAny>) -> PyResult<Input> {
        if let Ok(p) = obj.extract::<PathBuf>() {
            return Ok(Input::File(p));
        }
        if obj.cast::<pyo3::types::PyDict>().is_err() {
            return Err(crate::input_error(format!(
                "expected a file path or a dict of the file's fields, got {}",
                obj.get_type().name()?
            )));
        }
        let v: serde_json::Value =
            pythonize::depythonize(obj).map_err(|e| crate::input_error(format!("{DICT}: {e}")))?;
        Ok(Input::Text(v.to_string()))
    }

    /// The input's text and the path its format and messages come from.
    pub fn text(&self) -> Result<(String, PathBuf), CliError> {
        match self {
            Input::File(p) => Ok((io::read_text(p)?, p.clone())),
            Input::Text(t) => Ok((t.clone(), PathBuf::from(DICT))),
        }
    }

    /// The input parsed into `T`, with the CLI's field-named errors.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, CliError> {
        let (text, path) = self.text()?;
        io::parse(&text, &path)
    }

    /// Where relative paths inside the input start (a dict: the working directory).
    pub fn dir(&self) -> PathBuf {
        match self {
            Input::File(p) => p.parent().unwrap_or(Path::new(".")).to_path_buf(),
            Input::Text(_) => PathBuf::from("."),
        }
    }

    /// The input's name in messages.
    pub fn place(&self) -> String {
        match self {
            Input::File(p) => p.display().to_string(),
            Input::Text(_) => DICT.to_string(),
        }
    }
}
