//! One module per `fixel` subcommand: each has a clap `Args` and a `run`.

pub mod closure;
