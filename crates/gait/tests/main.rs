//! The integration tests of this crate as one binary: one link and one
//! copy of the generics instead of one per file. Each module is a file of
//! this folder. Tests that need a binary of their own (a counting global
//! allocator, or insta snapshots, whose names carry the module path) are
//! `[[test]]` targets of their own in Cargo.toml; `autotests = false`, and
//! `xtask/tests/layout.rs` checks that no file of this folder is left out.

mod capture;
mod common;
mod errors;
mod lipm;
mod pendulum;
mod references;
mod replan;
mod step;
mod trajectories;
