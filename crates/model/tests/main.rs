//! This crate's integration tests as one binary, a module per file of this
//! folder (why, and which tests keep a binary of their own: "Test layout"
//! in docs/development.md).

mod common;
mod dsp;
mod dynamics;
mod kinematics;
mod maps;
mod params;
mod zmp;
