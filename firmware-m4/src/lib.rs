//! The checks of the Cortex-M4F firmware, as a `no_std` library the
//! firmware links and the host test includes ([`checks`] is the one source).
#![no_std]

mod checks;
pub use checks::*;
