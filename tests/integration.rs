//! Cross-crate validation and stability tests (run in release mode:
//! `cargo test --workspace --release`).

mod bingham;
mod dam_break;
mod dam_break_bed;
mod failure;
mod hydrostatic;
mod poiseuille;
mod stability;
mod three_d;
mod two_fluids;
