//! The report of a sampling run, as `fixel grasp --json` prints it (field
//! names are the CLI contract).

use super::Request;
use super::rank::{Ranked, Sampled};
use super::robust::Uncertainty;
use crate::rigid::grasp::ModelIn;
use crate::solid::{Repairs, Solid, Units, V3};
use serde::Serialize;

/// The mesh as the run saw it.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct MeshInfo {
    /// The file read.
    pub file: String,
    /// The coordinates' unit.
    pub units: Units,
    /// Triangles after the repairs.
    pub triangles: usize,
    /// Surface area.
    pub area: f64,
    /// Enclosed volume.
    pub volume: f64,
    /// Centre of mass (uniform density): the torque reference point.
    pub com: V3,
    /// Inertia tensor about the centre of mass, per unit density.
    pub inertia: [[f64; 3]; 3],
    /// Bounding-box diagonal.
    pub diagonal: f64,
    /// Farthest vertex from the centre of mass (the default torque scale).
    pub radius: f64,
    /// What the mesh check repaired.
    pub repairs: Repairs,
}

impl MeshInfo {
    /// The summary of `solid`, read from `file`.
    pub fn of(solid: &Solid, file: &str) -> MeshInfo {
        MeshInfo {
            file: file.to_string(),
            units: solid.units,
            triangles: solid.triangles(),
            area: solid.area,
            volume: solid.volume,
            com: solid.com,
            inertia: solid.inertia,
            diagonal: solid.diagonal,
            radius: solid.radius,
            repairs: solid.repairs,
        }
    }
}

/// One contact of a reported grasp.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct ContactOut {
    /// Contact point.
    pub p: V3,
    /// Inward unit normal.
    pub n: V3,
}

/// The jaws of a parallel-jaw grasp.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct JawOut {
    /// Unit direction from the first contact to the second.
    pub axis: V3,
    /// The opening at the contacts.
    pub width: f64,
}

/// One reported grasp.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct GraspOut {
    /// 1 for the best.
    pub rank: usize,
    /// The attempt that found it (with the seed, it reproduces the grasp).
    pub attempt: usize,
    /// Its contacts.
    pub contacts: Vec<ContactOut>,
    /// The jaws (2 fingers).
    pub jaw: Option<JawOut>,
    /// `"form"` (force closure with friction) or `"none"`.
    pub closure: &'static str,
    /// The closure LP's margin.
    pub margin: f64,
    /// The Ferrari–Canny epsilon.
    pub epsilon: f64,
    /// Fraction of the trials that close the part.
    pub robustness: Option<f64>,
    /// Mean epsilon over the trials (0 for open ones; with `--robust-epsilon`).
    pub robust_epsilon: Option<f64>,
}

/// The whole report of `fixel grasp`.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Report {
    /// The mesh.
    pub mesh: MeshInfo,
    /// Fingers per grasp.
    pub fingers: usize,
    /// The contact model.
    pub model: ModelIn,
    /// Torque scale L (torques about the centre of mass, divided by L).
    pub torque_scale: f64,
    /// The widest jaw opening (null: any).
    pub max_width: Option<f64>,
    /// The Monte Carlo uncertainty.
    pub uncertainty: Uncertainty,
    /// The seed of every random stream.
    pub seed: u64,
    /// Grasps wanted.
    pub samples: usize,
    /// Attempts made to find them.
    pub attempts: usize,
    /// Grasps found.
    pub found: usize,
    /// The best grasps, best first (all found unless limited).
    pub grasps: Vec<GraspOut>,
}

/// The report of `sampled` on `solid`, with its best `top` grasps.
pub fn report(solid: &Solid, file: &str, req: &Request, sampled: &Sampled, top: usize) -> Report {
    Report {
        mesh: MeshInfo::of(solid, file),
        fingers: req.fingers,
        model: req.model,
        torque_scale: req.torque_scale,
        max_width: req.max_width.is_finite().then_some(req.max_width),
        uncertainty: req.robust,
        seed: req.seed,
        samples: req.samples,
        attempts: sampled.attempts,
        found: sampled.grasps.len(),
        grasps: sampled
            .grasps
            .iter()
            .take(top)
            .enumerate()
            .map(|(i, g)| grasp_out(i + 1, g))
            .collect(),
    }
}

fn grasp_out(rank: usize, g: &Ranked) -> GraspOut {
    GraspOut {
        rank,
        attempt: g.candidate.attempt,
        contacts: g
            .candidate
            .contacts
            .iter()
            .map(|&(p, n)| ContactOut { p, n })
            .collect(),
        jaw: g.candidate.jaw.map(|(axis, width)| JawOut { axis, width }),
        closure: g.verdict.name(),
        margin: g.margin,
        epsilon: g.epsilon,
        robustness: g.robustness,
        robust_epsilon: g.robust_epsilon,
    }
}
