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
    };
    if let Err(e) = res {
        eprintln!("fixel: {e}");
        std::process::exit(e.exit_code());
    }
}
