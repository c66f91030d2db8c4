//! Cached-plan round trips while the planner computes a heavy plan, against
//! the same round trips with no plan in progress, alternated in one run
//! (`fixel bench-link --while-planning`).
//!
//! The planner (`fixel serve`) holds two parts: the bundled square block
//! (its plan cached) and a two-jaw deform plan on the foam block (jaws in
//! its V-notches), meshed to about 10,000 nodes. Each round measures the
//! square block's cached plan with no plan in progress, then touches the
//! foam block's file (the planner replans a changed file) and measures
//! again while it is replanned; a phase counts only if the replan was
//! still in progress at its end.

use super::{Peer, internal, me, percentiles, plan_service};
use crate::error::CliError;
use crate::service::Poll;
use fixel_core::wire::{self, Frame, MAX_FRAME, Message, Request};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// The foam block, the part planned in the background.
const FOAM: &str = include_str!("../../../../examples/parts/foam_block.json");
/// The bundled scenario's cached part.
const CACHED: u32 = 7;
/// The heavy part.
const HEAVY: u32 = 30;

/// The catalog and part file of the benchmark, in a directory removed on drop.
struct Files {
    dir: PathBuf,
    part: PathBuf,
    catalog: PathBuf,
}

impl Drop for Files {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Writes the foam block meshed at element size `size` and a catalog of it
/// (jaws in its notches) with the bundled square block.
fn files(size: f64) -> Result<Files, CliError> {
    let dir = std::env::temp_dir().join(format!("fixel-bench-planning-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(internal)?;
    let mut foam: Value = serde_json::from_str(FOAM).map_err(internal)?;
    foam["mesh"] = json!({ "size": size });
    let part = dir.join("foam.json");
    std::fs::write(&part, foam.to_string()).map_err(internal)?;
    let square: Value = serde_json::from_str(crate::service::BUNDLED_SCENARIO).map_err(internal)?;
    let catalog = dir.join("catalog.json");
    let heavy = json!({
        "id": HEAVY,
        "name": "foam block, fine mesh",
        "jaws": {"file": "foam.json", "pair": [2.0, 5.0, 12.0, 5.0]}
    });
    let cat = json!({ "parts": [square["part"].clone(), heavy] });
    std::fs::write(&catalog, cat.to_string()).map_err(internal)?;
    Ok(Files { dir, part, catalog })
}

/// One request and its answer over the plan service.
struct Asker {
    client: fixel_link::FrameClient,
    buf: [u8; MAX_FRAME],
}

impl Asker {
    /// Sends a plan request for `part_id`; returns when the answer came and the answer.
    fn ask(&mut self, part_id: u32) -> Result<(Instant, Message), CliError> {
        let f = Frame {
            request_id: part_id,
            msg: Message::Request(Request::PlanPart { part_id }),
        };
        let req = wire::encode(&f, &mut self.buf).map_err(internal)?;
        let pending = (self.client.loan_slice_uninit(req.len()))
            .map_err(internal)?
            .write_from_slice(req)
            .send()
            .map_err(internal)?;
        let resp = super::wait::poll_until(Poll::Yield, || pending.receive())
            .map_err(internal)?
            .ok_or_else(|| internal("no answer from the planner in 5 s"))?;
        let at = Instant::now();
        let msg = wire::decode(resp.payload()).map_err(internal)?.msg;
        Ok((at, msg))
    }

    /// Asks for the heavy part until its plan is there (up to `limit`).
    fn until_planned(&mut self, limit: Duration) -> Result<(), CliError> {
        let t0 = Instant::now();
        while !matches!(self.ask(HEAVY)?.1, Message::Plan(_)) {
            if t0.elapsed() > limit {
                return Err(internal("the heavy plan did not come in time"));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        Ok(())
    }

    /// `n` round trips of the cached part's plan, in µs.
    fn cached(&mut self, n: usize) -> Result<Vec<f64>, CliError> {
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            let t0 = Instant::now();
            let (at, msg) = self.ask(CACHED)?;
            if !matches!(msg, Message::Plan(_)) {
                return Err(internal(format!("cached part answered {msg:?}")));
            }
            v.push(at.duration_since(t0).as_secs_f64() * 1e6);
        }
        Ok(v)
    }
}

/// Sets the part file's modification time `k` seconds ahead (the planner
/// sees a changed file and replans it).
fn touch(part: &Path, k: u64) -> Result<(), CliError> {
    let f = std::fs::File::options()
        .append(true)
        .open(part)
        .map_err(internal)?;
    f.set_modified(SystemTime::now() + Duration::from_secs(k))
        .map_err(internal)
}

/// Runs the rounds; returns the report.
pub fn while_planning(domain: &str, rounds: usize, n: usize, size: f64) -> Result<Value, CliError> {
    let files = files(size)?;
    let meshed = crate::io::part_file::load_mesh(&files.part, None, &[])?;
    let nodes = meshed.mesh.nodes.len();
    let mut cmd = me()?;
    cmd.arg("serve").arg("--catalog").arg(&files.catalog);
    cmd.args(["--domain", domain, "--until-stdin-eof"]);
    let peer = Peer::spawn(cmd)?;
    let (node, service) = plan_service(domain)?;
    let client = fixel_link::frame_client(&service).map_err(internal)?;
    let mut a = Asker {
        client,
        buf: [0u8; MAX_FRAME],
    };
    let limit = Duration::from_secs(300);
    a.until_planned(limit)?;
    a.cached(n / 10)?; // warm
    let (mut idle, mut busy) = (Vec::new(), Vec::new());
    let mut counted = 0;
    for r in 0..rounds {
        idle.extend(a.cached(n)?);
        touch(&files.part, r as u64 + 1)?;
        // The planner looks at its files every 0.5 s.
        let t0 = Instant::now();
        while matches!(a.ask(HEAVY)?.1, Message::Plan(_)) {
            if t0.elapsed() > Duration::from_secs(5) {
                return Err(internal("the planner did not replan the touched file"));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let v = a.cached(n)?;
        if matches!(a.ask(HEAVY)?.1, Message::Pending(_)) {
            busy.extend(v);
            counted += 1;
        }
        a.until_planned(limit)?;
    }
    drop(a);
    drop(service);
    drop(node);
    let lines = peer.finish()?;
    let stats = lines.iter().find_map(|v| v.get("planner").cloned());
    let times: Vec<f64> = stats
        .as_ref()
        .and_then(|s| s["plan_times"].as_array().cloned())
        .unwrap_or_default()
        .iter()
        .filter_map(|t| t["ms"].as_f64())
        .collect();
    let (pi, pb) = (percentiles(&mut idle), percentiles(&mut busy));
    let ratio = match (pb["p99"].as_f64(), pi["p99"].as_f64()) {
        (Some(b), Some(i)) if i > 0.0 => json!((b / i * 100.0).round() / 100.0),
        _ => Value::Null,
    };
    Ok(json!({
        "heavy_part": {"nodes": nodes, "element_size": size, "plan_ms": times},
        "rounds": rounds,
        "rounds_counted": counted,
        "cached_plan_rtt_us": {"no_plan_in_progress": pi, "deform_plan_in_progress": pb},
        "p99_in_progress_over_idle": ratio,
    }))
}
