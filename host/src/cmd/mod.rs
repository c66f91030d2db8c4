//! One module per `fixel` subcommand: each has a clap `Args` and a `run`.

pub mod bench_link;
pub mod closure;
pub mod deform;
pub mod demo;
pub mod design;
pub mod elastic;
pub mod regions;
pub mod serve;
pub mod unilateral;
pub mod vgrip;
