//! One module per `fixel` subcommand: each has a clap `Args` and a `run`.
//! The helpers here are the one way the subcommands print a report and
//! write an output file.

use crate::error::CliError;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

pub mod bench_link;
pub mod closure;
pub mod deform;
pub mod demo;
pub mod design;
pub mod elastic;
pub mod grasp;
pub mod plan;
pub mod regions;
pub mod serve;
pub mod unilateral;
pub mod vgrip;

/// The options of the subcommands that read a grasp-like file of contacts
/// (`fixel elastic`, `fixel design`), flattened into their `Args`.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct GraspOpts {
    /// Print one JSON object instead of a report.
    #[arg(long)]
    pub json: bool,
    /// Scale contact normals to unit length instead of rejecting non-unit ones.
    #[arg(long)]
    pub normalize: bool,
}

/// Prints a report on stdout: with `json` one JSON object on one line (the
/// CLI contract), otherwise the text `human` makes. A failed write (a closed
/// pipe) is an internal error, not a panic.
pub fn emit<T: Serialize>(
    json: bool,
    report: &T,
    human: impl FnOnce() -> String,
) -> Result<(), CliError> {
    let out = std::io::stdout();
    let mut out = out.lock();
    let io = |e: std::io::Error| CliError::Internal(format!("writing the report: {e}"));
    if json {
        serde_json::to_writer(&mut out, report)
            .map_err(|e| CliError::Internal(format!("JSON output failed: {e}")))?;
        writeln!(out).map_err(io)?;
    } else {
        out.write_all(human().as_bytes()).map_err(io)?;
    }
    out.flush().map_err(io)
}

/// Writes an output file (a picture or a mesh); failure names the file and
/// is the user's to fix (exit 2), like a bad input path.
pub fn write_output(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text)
        .map_err(|e| CliError::Input(format!("{}: cannot write: {e}", path.display())))
}

/// Checks, before any work, that each output file named by an option can
/// be written where it is: its directory exists and it is not a directory.
/// A run of minutes is not lost to a typo in `--svg`.
pub fn check_outputs(outputs: &[(&str, Option<&Path>)]) -> Result<(), CliError> {
    for (option, path) in outputs {
        let Some(path) = path else { continue };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let problem = if path.is_dir() {
            Some("is a directory")
        } else if !dir.is_dir() {
            Some("its directory does not exist")
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(CliError::Input(format!(
                "{option} {}: cannot write: {problem}",
                path.display()
            )));
        }
    }
    Ok(())
}
