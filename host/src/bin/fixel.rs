//! The `fixel` command line. See README.md and `fixel help`.

use clap::{Parser, Subcommand};
use fixel_host::cmd;
use fixel_host::error::CliError;

/// fixel: will these contacts hold the part, how well, and where should they go?
#[derive(Parser, Debug)]
#[command(name = "fixel", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Form / relative form closure, inner forces and quality of a grasp.
    Closure(cmd::closure::Args),
    /// Elastic grasp: stiffness, effective forces, tolerable motions and allowable loads.
    Elastic(cmd::elastic::Args),
    /// Fixture design: locators, clamp and supports from candidate sites.
    Design(cmd::design::Args),
    /// Two-jaw deform closure of an elastic planar part: optimal jaw separation.
    Deform(cmd::deform::Args),
    /// Independent contact regions for four frictionless contacts on a curve or polygon.
    Regions(cmd::regions::Args),
    /// Plan every part of a catalog on all cores: one JSON line per part.
    Plan(cmd::plan::Args),
    /// Grasps sampled on a 3-D mesh (STL, OBJ) and ranked by robustness and epsilon.
    Grasp(cmd::grasp::Args),
    /// Run the planner service (iceoryx2) until interrupted.
    Serve(cmd::serve::Args),
    /// Run the planner and the simulated controller on a bundled scenario and print the summary.
    Demo(cmd::demo::Args),
    /// Benchmark the controller link (iceoryx2 vs UDP loopback, telemetry at 1 kHz).
    #[command(hide = true)]
    BenchLink(cmd::bench_link::Args),
    /// All v-grips of a polygonal part (jaws in concave vertices), ranked by orientation sensitivity.
    Vgrip(cmd::vgrip::Args),
    /// A unilateral fixture for a sheet part: primary grooved jaws plus pushing supports.
    Unilateral(cmd::unilateral::Args),
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    let res: Result<(), CliError> = match &cli.command {
        Command::Closure(a) => cmd::closure::run(a),
        Command::Elastic(a) => cmd::elastic::run(a),
        Command::Design(a) => cmd::design::run(a),
        Command::Deform(a) => cmd::deform::run(a),
        Command::Regions(a) => cmd::regions::run(a),
        Command::Plan(a) => cmd::plan::run(a),
        Command::Grasp(a) => cmd::grasp::run(a),
        Command::Serve(a) => cmd::serve::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::BenchLink(a) => cmd::bench_link::run(a),
        Command::Vgrip(a) => cmd::vgrip::run(a),
        Command::Unilateral(a) => cmd::unilateral::run(a),
    };
    if let Err(e) = res {
        eprintln!("fixel: {e}");
        std::process::exit(e.exit_code());
    }
}
