//! Grasps sampled on a solid's surface and ranked: parallel-jaw grasps by
//! antipodal sampling ([`antipodal`], as Dex-Net samples them) and three-
//! or four-finger contact sets ([`fingers`]), each evaluated with fixel's
//! closure and epsilon ([`crate::rigid::batch`]) and scored for
//! robustness by Monte Carlo over pose and friction ([`robust`]).
//!
//! Every random number comes from a ChaCha stream named by the seed and
//! the attempt (or trial) it serves, so results do not depend on the
//! number of threads.

pub mod antipodal;
pub mod ask;
pub mod fingers;
pub mod rank;
pub mod report;
pub mod robust;

use crate::rigid::grasp::ModelIn;
use crate::solid::V3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

pub use ask::{Ask, Contact};
pub use rank::{Ranked, Sampled, sample, score};

/// The most grasps one run may ask for (memory: about 1 kB each with
/// their trials' contacts).
pub const MAX_SAMPLES: usize = 1_000_000;
/// The most Monte Carlo trials per grasp.
pub const MAX_TRIALS: usize = 1000;

/// What to sample and how to score it.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// Fingers: 2 (parallel jaws, antipodal), 3 or 4 (contact sets).
    pub fingers: usize,
    /// Grasps wanted: antipodal ones (2 fingers) or closed sets (3, 4).
    pub samples: usize,
    /// The most attempts spent finding them.
    pub attempts: usize,
    /// The contact model; its friction coefficient also sets the cones the
    /// antipodal test uses.
    pub model: ModelIn,
    /// Widest jaw opening (2 fingers), in the mesh's units.
    pub max_width: f64,
    /// Torque scale L (moments about the centre of mass divided by it).
    pub torque_scale: f64,
    /// The Monte Carlo robustness trials.
    pub robust: robust::Uncertainty,
    /// Seed of every random stream.
    pub seed: u64,
    /// Worker threads.
    pub threads: usize,
}

/// Why a request cannot be run.
#[derive(Debug, Clone, PartialEq)]
pub enum SampleError {
    /// A field of the request is out of range: which and why.
    Invalid(String),
    /// The analysis failed on a valid grasp.
    Analysis(String),
}

impl std::fmt::Display for SampleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SampleError::Invalid(m) | SampleError::Analysis(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for SampleError {}

/// One candidate grasp: its contacts (point and inward unit normal) and,
/// for jaws, the axis from the first contact to the second.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// The attempt that found it (its random stream).
    pub attempt: usize,
    /// Contact points and inward normals.
    pub contacts: Vec<(V3, V3)>,
    /// Jaw axis (unit, first contact to second) and opening, for 2 fingers.
    pub jaw: Option<(V3, f64)>,
}

/// The friction coefficient of a model (0 for frictionless contacts).
pub fn mu_of(model: &ModelIn) -> f64 {
    match *model {
        ModelIn::Frictionless => 0.0,
        ModelIn::Coulomb { mu, .. }
        | ModelIn::SoftFinger { mu, .. }
        | ModelIn::SoftPatch { mu, .. } => mu,
    }
}

/// The model fixel-core evaluates on a mesh in `units`: Dex-Net's
/// soft-patch moments π r² μ carry a squared length (Dex-Net computes them
/// in metres), so the radius is taken in metres, r·√(metres per unit) in
/// the mesh's units, and the moments divided by the torque scale do not
/// depend on the drawing unit. The other models are dimensionally sound
/// and pass unchanged.
pub fn in_units(model: ModelIn, units: crate::solid::Units) -> ModelIn {
    match model {
        ModelIn::SoftPatch {
            mu,
            edges,
            radius,
            axis,
        } => ModelIn::SoftPatch {
            mu,
            edges,
            radius: radius * units.metres().sqrt(),
            axis,
        },
        m => m,
    }
}

/// `model` with its friction coefficient set to `mu`.
pub fn with_mu(model: ModelIn, mu: f64) -> ModelIn {
    let mut m = model;
    match &mut m {
        ModelIn::Frictionless => {}
        ModelIn::Coulomb { mu: x, .. }
        | ModelIn::SoftFinger { mu: x, .. }
        | ModelIn::SoftPatch { mu: x, .. } => *x = mu,
    }
    m
}

/// The random stream `stream` of `seed`.
pub fn stream(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// Attempts taken at a time by a worker.
const BLOCK: usize = 256;

/// Runs `attempt(k)` for k = 0, 1, … on `threads` threads until `want`
/// have succeeded or `most` were made, and returns the first `want`
/// successes by attempt index (the same whatever the threads: blocks are
/// taken in order and finished) and the attempts made. `done(n)` reports
/// attempts made so far.
pub fn first_successes<T: Send>(
    want: usize,
    most: usize,
    threads: usize,
    attempt: impl Fn(usize) -> Option<T> + Sync,
    done: &(dyn Fn(usize) + Sync),
) -> (Vec<(usize, T)>, usize) {
    let next = AtomicUsize::new(0);
    let found = AtomicUsize::new(0);
    let made = AtomicUsize::new(0);
    let out = Mutex::new(Vec::new());
    let work = || {
        while found.load(Ordering::Relaxed) < want {
            let start = next.fetch_add(BLOCK, Ordering::Relaxed);
            if start >= most {
                return;
            }
            let end = (start + BLOCK).min(most);
            let got: Vec<(usize, T)> = (start..end)
                .filter_map(|k| attempt(k).map(|t| (k, t)))
                .collect();
            found.fetch_add(got.len(), Ordering::Relaxed);
            done(made.fetch_add(end - start, Ordering::Relaxed) + end - start);
            if let Ok(mut o) = out.lock() {
                o.extend(got);
            }
        }
    };
    std::thread::scope(|s| {
        for _ in 1..threads.clamp(1, crate::rigid::batch::MAX_THREADS) {
            s.spawn(work);
        }
        work();
    });
    let mut all = out.into_inner().unwrap_or_default();
    all.sort_unstable_by_key(|x| x.0);
    // the attempts that count are those up to the last success kept
    let used = if all.len() >= want {
        all.get(want.wrapping_sub(1)).map_or(0, |x| x.0 + 1)
    } else {
        made.into_inner().min(most)
    };
    all.truncate(want);
    (all, used)
}

/// `f(0..n)` on `threads` threads, in order.
pub fn par_map<T: Send>(n: usize, threads: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let out = Mutex::new(Vec::with_capacity(n.div_ceil(BLOCK)));
    let work = || {
        loop {
            let start = next.fetch_add(BLOCK, Ordering::Relaxed);
            if start >= n {
                return;
            }
            let block: Vec<T> = (start..(start + BLOCK).min(n)).map(&f).collect();
            if let Ok(mut o) = out.lock() {
                o.push((start, block));
            }
        }
    };
    std::thread::scope(|s| {
        for _ in 1..threads.clamp(
            1,
            n.div_ceil(BLOCK).clamp(1, crate::rigid::batch::MAX_THREADS),
        ) {
            s.spawn(work);
        }
        work();
    });
    let mut blocks = out.into_inner().unwrap_or_default();
    blocks.sort_unstable_by_key(|b| b.0);
    blocks.into_iter().flat_map(|b| b.1).collect()
}
