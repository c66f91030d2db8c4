//! # fixel-host
//!
//! The workstation side of fixel: the `fixel` command line, input files and
//! reports, and (as they land) the heavy planners: meshing, FEM, deform
//! closure, independent regions, fixture search, and the planner service.
//!
//! Every subcommand lives in [`cmd`], one module each, with a clap `Args`
//! struct and a `run` function. Input files are JSON or TOML ([`input`]);
//! errors carry the file, the field and what is wrong ([`error::CliError`]).

pub mod cmd;
pub mod concave;
pub mod deform;
pub mod design;
pub mod dspace;
pub mod dxf;
pub mod elastic;
pub mod error;
pub mod fem;
pub mod grasp;
pub mod input;
pub mod mesh;
pub mod part;
pub mod planner;
pub mod plate;
pub mod regions;
pub mod unilateral;
