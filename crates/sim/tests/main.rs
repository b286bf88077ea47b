//! This crate's integration tests as one binary, a module per file of this
//! folder (why, and which tests keep a binary of their own: "Test layout"
//! in docs/development.md).

mod adaptive;
mod closed_loop;
mod common;
mod events;
mod guard;
mod identify;
mod observer;
mod options;
mod replan;
mod spectrum;
mod split;
mod uncertainty;
