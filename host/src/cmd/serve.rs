//! `fixel serve`: the planner service over iceoryx2 (see [`crate::service`]).

use crate::error::CliError;
use crate::io::load_catalog;
use crate::service::{Planner, Poll, ServeOptions, serve};
use std::io::{Read, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `fixel serve`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Part catalog: scenario files (`"part": {...}`) or catalogs (`"parts": [...]`), JSON or TOML.
    #[arg(long = "catalog", value_name = "FILE")]
    pub catalog: Vec<PathBuf>,
    /// iceoryx2 domain: the prefix of every shared resource (default: iceoryx2's own, or $FIXEL_IPC_DOMAIN).
    #[arg(long)]
    pub domain: Option<String>,
    /// Print the start and final lines as JSON (they always are; accepted for uniformity).
    #[arg(long)]
    pub json: bool,
    /// Also stop when standard input reaches end of file (for supervisors such as `fixel demo`).
    #[arg(long, hide = true)]
    pub until_stdin_eof: bool,
    /// How to wait between polls while traffic is recent: `yield` or
    /// `spin:N` (N spin-loop polls, then yield; for `fixel bench-link`).
    #[arg(long, hide = true, default_value_t = Poll::Yield)]
    pub poll: Poll,
}

/// Runs `fixel serve` until SIGINT / SIGTERM: one `{"event":"ready",...}`
/// line when the services are up, one `{"planner": {...}}` line at the end.
pub fn run(args: &Args) -> Result<(), CliError> {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let mut parts = Vec::new();
    for f in &args.catalog {
        parts.extend(load_catalog(f)?);
    }
    let n_parts = parts.len();
    let mut planner = Planner::new(parts);
    // The heavy plans start at once, on the planner's worker, while the
    // link is served; a terminal shows their progress.
    let heavy = planner.precompute();
    if heavy > 0 && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let bar = indicatif::ProgressBar::new(heavy as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("planning [{bar:30}] {pos}/{len} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        planner.on_progress(Box::new(move |t, left| {
            bar.inc(1);
            bar.set_message(format!("part {} ({}) in {:.0} ms", t.part_id, t.kind, t.ms));
            if left == 0 {
                bar.finish();
            }
        }));
    }
    let stop = Arc::new(AtomicBool::new(false));
    if args.until_stdin_eof {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut sink = [0u8; 64];
            let mut stdin = std::io::stdin();
            while matches!(stdin.read(&mut sink), Ok(n) if n > 0) {}
            stop.store(true, Ordering::Relaxed);
        });
    }
    let domain = args
        .domain
        .clone()
        .or_else(|| std::env::var("FIXEL_IPC_DOMAIN").ok());
    let d = domain.clone().unwrap_or_default();
    let stats = serve(
        &mut planner,
        ServeOptions {
            domain,
            stop,
            poll: args.poll,
            on_ready: Box::new(move || {
                // The planner keeps serving if nobody reads its stdout.
                let mut out = std::io::stdout().lock();
                let _ = writeln!(
                    out,
                    "{}",
                    serde_json::json!({"event": "ready", "domain": d, "parts": n_parts, "heavy_plans": heavy, "pid": std::process::id()})
                );
                let _ = out.flush();
            }),
        },
    )?;
    let line = serde_json::json!({ "planner": stats });
    super::emit(true, &line, String::new)
}
