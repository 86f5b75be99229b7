//! Cross-crate validation and stability tests (run in release mode:
//! `cargo test --workspace --release`).

mod bingham;
mod checkpoint;
#[path = "support/common.rs"]
mod common;
mod dam_break;
mod dam_break_bed;
mod failure;
mod granular;
mod guards;
mod hydrostatic;
mod motions;
mod periodic;
mod pictures;
mod poiseuille;
mod precision;
mod robustness;
mod scene_files;
mod shifting;
// The scene-file tests take its base file; its `[solver]` helpers serve
// the `riemann` and `gradient_correction` binaries.
#[allow(dead_code)]
#[path = "support/solver_section.rs"]
mod solver_section;
mod stability;
mod three_d;
mod two_fluids;
mod walls;
mod waves;
