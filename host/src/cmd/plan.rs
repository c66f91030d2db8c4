//! `fixel plan CATALOG`: every part of a catalog planned on all cores, one
//! JSON line per part ([`crate::service::catalog::PlanRow`]), in catalog order.

use crate::cmd::check_outputs;
use crate::error::{CliError, input_err};
use crate::io::load_catalog;
use crate::service::catalog::plan_all;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `fixel plan`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The catalog (`"parts": [...]`) or a scenario file (`"part": {...}`), JSON or TOML.
    pub catalog: PathBuf,
    /// Write the results here (one JSON line per part) instead of standard output.
    #[arg(long, value_name = "FILE.jsonl")]
    pub out: Option<PathBuf>,
    /// Worker threads, 1..=256 (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `fixel plan`: the rows, then a summary line on stderr.
pub fn run(args: &Args) -> Result<(), CliError> {
    check_outputs(&[("--out", args.out.as_deref())])?;
    let threads = match args.threads {
        Some(t) if !(1..=super::closure::MAX_THREADS).contains(&t) => {
            return Err(input_err(format!(
                "--threads: must be 1..={}, got {t}",
                super::closure::MAX_THREADS
            )));
        }
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let entries = load_catalog(&args.catalog)?;
    let bar = if args.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(entries.len() as u64).with_style(
            ProgressStyle::with_template("planning [{bar:40}] {pos}/{len} parts {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        )
    };
    let t0 = Instant::now();
    let rows = plan_all(&entries, threads, |k, _| bar.set_position(k as u64));
    bar.finish_and_clear();
    let mut text = String::new();
    for r in &rows {
        let line = serde_json::to_string(r)
            .map_err(|e| CliError::Internal(format!("JSON output failed: {e}")))?;
        text.push_str(&line);
        text.push('\n');
    }
    match &args.out {
        Some(p) => super::write_output(p, &text)?,
        None => std::io::stdout()
            .lock()
            .write_all(text.as_bytes())
            .map_err(|e| CliError::Internal(format!("writing the results: {e}")))?,
    }
    let failed = rows.iter().filter(|r| r.plan.is_none()).count();
    eprintln!(
        "{}: {} parts planned on {threads} threads in {:.2} s: {} plans, {failed} without a plan",
        args.catalog.display(),
        rows.len(),
        t0.elapsed().as_secs_f64(),
        rows.len() - failed
    );
    Ok(())
}
