//! This crate's integration tests as one binary, a module per file of this
//! folder (why, and which tests keep a binary of their own: "Test layout"
//! in docs/development.md).

mod claims;
mod figure_layout;
mod figures;
mod maps;
#[path = "../../cli/tests/mutate/mod.rs"]
mod mutate;
mod scenarios;
mod sweep_input;
mod tuning;
