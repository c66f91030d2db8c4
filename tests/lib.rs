//! Shared helpers of the cross-crate tests (oracles live in their own test files).

pub mod ipc;
