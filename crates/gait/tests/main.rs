//! This crate's integration tests as one binary, a module per file of this
//! folder (why, and which tests keep a binary of their own: "Test layout"
//! in docs/development.md).

mod capture;
mod common;
mod errors;
mod lipm;
mod pendulum;
mod references;
mod replan;
mod step;
mod trajectories;
