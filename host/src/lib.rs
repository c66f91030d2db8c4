//! # fixel-host
//!
//! The workstation side of fixel: the heavy planners as a library, and the
//! `fixel` command line as one front end of it. The folders, from the bottom
//! layer up (data flows `io → part → planners → service`, never back into `cmd`):
//!
//! - [`geom`]: plane geometry: points, outlines of lines and arcs ([`geom::Outline`]), the one [`geom::Polygon`] they flatten to, intersection, interval enclosures.
//! - [`part`]: the one part model: part file, material, mesh spec, smooth curves.
//! - [`io`]: files in and out: JSON/TOML, DXF, Gmsh, part files, batch lines; SVG and VTU.
//! - [`rigid`]: rigid grasps: contacts → wrenches, closure and quality.
//! - [`elastic`]: elastic grasps (G, K), their polytopes, and fixture design.
//! - [`fem`]: triangle meshes, CST plane stress and Morley plate elements, factorizations.
//! - [`deform`]: deform closure: D-space, contact graph, escape energy, jaw optimum.
//! - [`regions`]: independent regions of four frictionless fingers on a curved part.
//! - [`vgrip`]: concave vertices, v-grips and vg-grips.
//! - [`solid`]: 3-D parts on closed triangle meshes (STL, OBJ): checks, mass properties, surface queries.
//! - [`sampling`]: grasps sampled on a solid's surface (antipodal jaws, 3–4 fingers), evaluated and ranked by robustness.
//! - [`sheet`]: unilateral fixtures for sheet metal (jaws, then the fixture-tree search).
//! - [`service`]: the planner service: plans for the controller over iceoryx2.
//! - [`cmd`]: the `fixel` subcommands: clap arguments → library call → report.
//! - [`error`]: the command line's error (exit codes 1 and 2), made at the edge.

pub mod cmd;
pub mod deform;
pub mod elastic;
pub mod error;
pub mod fem;
pub mod geom;
pub mod io;
pub mod part;
pub mod regions;
pub mod rigid;
pub mod sampling;
pub mod service;
pub mod sheet;
pub mod solid;
pub mod vgrip;

/// The README's Rust snippets (`fixel-host` and `fixel-core`), compiled and
/// run as doctests so that they cannot drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;
