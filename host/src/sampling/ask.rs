//! [`Ask`]: what a user asks of a sampling run, every field optional, and
//! the one place its defaults are made into a [`Request`] for a given solid
//! (the CLI and the Python package both pass what the user gave).

use super::robust::Uncertainty;
use super::{Request, SampleError};
use crate::rigid::grasp::ModelIn;
use crate::solid::Solid;

/// The friction coefficient when none is given.
pub const DEFAULT_MU: f64 = 0.5;
/// Cone edges when none are given.
pub const DEFAULT_EDGES: u8 = 8;
/// Grasps wanted when not given.
pub const DEFAULT_SAMPLES: usize = 100;
/// Attempts per grasp wanted, when the attempts are not given.
pub const ATTEMPTS_PER_SAMPLE: usize = 100;
/// Robustness trials per grasp when not given.
pub const DEFAULT_TRIALS: usize = 20;
/// Jaw tilt (radians) when not given.
pub const DEFAULT_ROTATION_SIGMA: f64 = 0.05;
/// Relative friction error when not given.
pub const DEFAULT_MU_SIGMA: f64 = 0.1;
/// Position error as a share of the bounding-box diagonal, when not given.
pub const DEFAULT_POSITION_SHARE: f64 = 0.01;
/// Dex-Net's finger radius, in metres.
pub const DEXNET_RADIUS_M: f64 = 0.005;

/// The contact model, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// Coulomb point contacts.
    Coulomb,
    /// fixel's soft fingers (torsion up to a length × the normal force).
    SoftFinger,
    /// Dex-Net's soft fingers (pure moments ±π r² μ n).
    SoftPatch,
}

impl Contact {
    /// Parses `coulomb`, `soft-finger` or `soft-patch` (or with `_`).
    pub fn parse(s: &str) -> Option<Contact> {
        match s.replace('_', "-").as_str() {
            "coulomb" => Some(Contact::Coulomb),
            "soft-finger" => Some(Contact::SoftFinger),
            "soft-patch" => Some(Contact::SoftPatch),
            _ => None,
        }
    }
}

/// A sampling run as asked; `None` takes the default.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ask {
    /// Fingers (default 2).
    pub fingers: Option<usize>,
    /// Grasps wanted (default [`DEFAULT_SAMPLES`]).
    pub samples: Option<usize>,
    /// Most attempts (default [`ATTEMPTS_PER_SAMPLE`] × samples).
    pub attempts: Option<usize>,
    /// Model (default: soft patch for 2 fingers, Coulomb for 3 and 4).
    pub contact: Option<Contact>,
    /// Friction coefficient (default [`DEFAULT_MU`]).
    pub mu: Option<f64>,
    /// Cone edges (default [`DEFAULT_EDGES`]).
    pub edges: Option<u8>,
    /// Soft-patch radius in the mesh's units (default 5 mm).
    pub radius: Option<f64>,
    /// Soft-finger torsion length (default 2/3 μ × 5 mm).
    pub torsion: Option<f64>,
    /// Cone phase axis (default fixel's basis).
    pub axis: Option<[f64; 3]>,
    /// Widest jaw opening (default any).
    pub max_width: Option<f64>,
    /// Torque scale (default the farthest vertex from the centre of mass).
    pub torque_scale: Option<f64>,
    /// Trials per grasp (default [`DEFAULT_TRIALS`]).
    pub trials: Option<usize>,
    /// Position error (default 1 % of the diagonal).
    pub position_sigma: Option<f64>,
    /// Jaw tilt (default [`DEFAULT_ROTATION_SIGMA`]).
    pub rotation_sigma: Option<f64>,
    /// Relative friction error (default [`DEFAULT_MU_SIGMA`]).
    pub mu_sigma: Option<f64>,
    /// Mean epsilon over the trials too.
    pub robust_epsilon: bool,
    /// Seed (default 0).
    pub seed: Option<u64>,
    /// Threads, 1..=[`crate::rigid::batch::MAX_THREADS`] (default all cores).
    pub threads: Option<usize>,
}

impl Ask {
    /// The request this asks of `solid`; refuses a thread count out of
    /// range (the rest is checked by [`super::sample`]).
    pub fn request(&self, solid: &Solid) -> Result<Request, SampleError> {
        let most = crate::rigid::batch::MAX_THREADS;
        let threads = match self.threads {
            Some(t) if !(1..=most).contains(&t) => {
                return Err(SampleError::Invalid(format!(
                    "threads: must be 1..={most}, got {t}"
                )));
            }
            Some(t) => t,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let fingers = self.fingers.unwrap_or(2);
        let samples = self.samples.unwrap_or(DEFAULT_SAMPLES);
        let five_mm = DEXNET_RADIUS_M / solid.units.metres();
        let (mu, edges, axis) = (
            self.mu.unwrap_or(DEFAULT_MU),
            self.edges.unwrap_or(DEFAULT_EDGES),
            self.axis,
        );
        let contact = self.contact.unwrap_or(if fingers == 2 {
            Contact::SoftPatch
        } else {
            Contact::Coulomb
        });
        let model = match contact {
            Contact::Coulomb => ModelIn::Coulomb { mu, edges, axis },
            Contact::SoftFinger => ModelIn::SoftFinger {
                mu,
                edges,
                torsion: self.torsion.unwrap_or(2.0 / 3.0 * mu * five_mm),
                axis,
            },
            Contact::SoftPatch => ModelIn::SoftPatch {
                mu,
                edges,
                radius: self.radius.unwrap_or(five_mm),
                axis,
            },
        };
        Ok(Request {
            fingers,
            samples,
            attempts: self
                .attempts
                .unwrap_or(samples.saturating_mul(ATTEMPTS_PER_SAMPLE)),
            model,
            max_width: self.max_width.unwrap_or(f64::INFINITY),
            torque_scale: self.torque_scale.unwrap_or(solid.radius),
            robust: Uncertainty {
                trials: self.trials.unwrap_or(DEFAULT_TRIALS),
                position_sigma: self
                    .position_sigma
                    .unwrap_or(DEFAULT_POSITION_SHARE * solid.diagonal),
                rotation_sigma: self.rotation_sigma.unwrap_or(DEFAULT_ROTATION_SIGMA),
                mu_sigma: self.mu_sigma.unwrap_or(DEFAULT_MU_SIGMA),
                epsilon: self.robust_epsilon,
            },
            seed: self.seed.unwrap_or(0),
            threads,
        })
    }
}
