//! Rigid grasps: contacts and contact models in, wrenches (fixel-core) out,
//! and the closure and quality analysis of a grasp ([`analysis::analyse`]).

pub mod analysis;
pub mod batch;
pub mod grasp;
pub mod hull;
