//! The one error type of fixel-core: small, `Copy`, and specific about what was wrong.

use core::fmt;

/// Everything that can go wrong in fixel-core. Every public function validates
/// its input and answers with one of these instead of panicking or returning a
/// silently wrong result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// A number in the input is NaN or infinite. `index` is the contact or wrench.
    NonFinite {
        /// Index of the offending contact or wrench.
        index: usize,
    },
    /// A contact normal has zero length.
    ZeroNormal {
        /// Index of the contact.
        index: usize,
    },
    /// A contact normal is not of unit length (|‖n‖ − 1| > 1e-3).
    NonUnitNormal {
        /// Index of the contact.
        index: usize,
    },
    /// More contacts or wrenches than the fixed capacity holds.
    TooMany {
        /// How many were given (or would be generated).
        given: usize,
        /// The capacity.
        capacity: usize,
    },
    /// No contact or wrench was given.
    Empty,
    /// A wrench has a different dimension from the first one, or a dimension outside 1..=6.
    Dimension {
        /// Index of the offending wrench (or contact).
        index: usize,
        /// The dimension expected.
        expected: usize,
        /// The dimension found.
        found: usize,
    },
    /// A model or frame parameter is out of range (friction coefficient, edge
    /// count, torque scale …). The string names the parameter.
    Parameter(&'static str),
    /// The soft-finger model needs spatial contacts (torsion about the normal has no planar meaning).
    SoftFingerInPlane,
    /// The LP hit its iteration bound before it could prove an answer.
    IterationLimit,
    /// A numerical check of a computed certificate failed (ill-conditioned input).
    Numerical,
    /// The epsilon computation would need more facet candidates than its budget allows.
    Budget {
        /// Candidates needed (saturating).
        needed: u64,
        /// The budget.
        budget: u64,
    },
    /// A per-wrench array (stiffnesses, preload, limits) or a wrench/twist
    /// vector has the wrong length.
    Length {
        /// The length expected (m wrenches or n wrench coordinates).
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// An entry that must be > 0 (a contact stiffness, a force limit) is not.
    NonPositive {
        /// Index of the entry (the wrench, for per-wrench arrays).
        index: usize,
    },
    /// The grasp is not (relatively) form closed, as an elastic grasp requires.
    NotClosed,
    /// A matrix that must be invertible (the system stiffness G K Gᵀ) is
    /// singular to working precision.
    Singular,
    /// A preload force is negative (contacts can only push).
    NegativePreload {
        /// Index of the wrench.
        index: usize,
    },
    /// A preload is not in equilibrium: G λ0 ≠ 0 (largest residual in this
    /// wrench coordinate).
    Unbalanced {
        /// The wrench coordinate (row of G) with the largest residual.
        row: usize,
    },
    /// A preload force exceeds its force limit.
    PreloadOverLimit {
        /// Index of the wrench.
        index: usize,
    },
    /// A load has a component outside span G: no contact force can balance it.
    OutsideSpan,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite { index } => write!(f, "item {index}: a number is NaN or infinite"),
            Error::ZeroNormal { index } => write!(f, "contact {index}: the normal has zero length"),
            Error::NonUnitNormal { index } => {
                write!(
                    f,
                    "contact {index}: the normal is not a unit vector (|‖n‖-1| > 1e-3)"
                )
            }
            Error::TooMany { given, capacity } => {
                write!(f, "{given} items given but the capacity is {capacity}")
            }
            Error::Empty => write!(f, "no contacts or wrenches given"),
            Error::Dimension {
                index,
                expected,
                found,
            } => write!(
                f,
                "item {index}: dimension {found}, expected {expected} (dimensions must agree and lie in 1..=6)"
            ),
            Error::Parameter(what) => write!(f, "parameter out of range: {what}"),
            Error::SoftFingerInPlane => write!(f, "the soft-finger model needs 3-D contacts"),
            Error::IterationLimit => write!(f, "the LP hit its iteration bound"),
            Error::Numerical => write!(f, "a computed certificate failed its numerical check"),
            Error::Budget { needed, budget } => {
                write!(
                    f,
                    "epsilon needs {needed} facet candidates, over the budget of {budget}"
                )
            }
            Error::Length { expected, found } => {
                write!(
                    f,
                    "wrong length: {found} entries given, {expected} expected"
                )
            }
            Error::NonPositive { index } => write!(f, "item {index}: must be > 0"),
            Error::NotClosed => write!(f, "the grasp is not (relatively) form closed"),
            Error::Singular => {
                write!(
                    f,
                    "the system stiffness G K G^T is singular to working precision"
                )
            }
            Error::NegativePreload { index } => {
                write!(f, "wrench {index}: negative preload force")
            }
            Error::Unbalanced { row } => write!(
                f,
                "the preload is not in equilibrium (G lambda0 != 0, worst in row {row})"
            ),
            Error::PreloadOverLimit { index } => {
                write!(f, "wrench {index}: the preload exceeds the force limit")
            }
            Error::OutsideSpan => write!(
                f,
                "the load has a component outside span G that no contact can balance"
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for Error {}
