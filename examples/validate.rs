//! The validation report: every scene with a reference at three
//! resolutions, plus the option variants that cost or buy accuracy.
//! Writes `<out>/validation.md`, `<out>/validation.csv` and one log–log PNG
//! (error against wall time) per case; the cases live in
//! [`sph::validation`].
//!
//! ```text
//! cargo run --release --example validate              # full report into docs/
//! cargo run --release --example validate -- --quick   # coarse smoke run into out/validate
//! cargo run --release --example validate -- --only couette,stability
//! ```

use clap::Parser;
use sph::cli::CommonArgs;
use sph::validation::{write_report, ValidationOptions};
use std::path::PathBuf;

/// Writes the validation report (docs/validation.md, or
/// out/validate/validation.md with --quick).
#[derive(Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// Comma-separated case names to run (default: all).
    #[arg(long, value_name = "CASES", value_delimiter = ',')]
    only: Vec<String>,
    /// Arithmetic of the pair sweep in every run: `f64` or `f32`.
    #[arg(long, default_value = "f64", value_parser = ["f64", "f32"])]
    precision: String,
}

fn main() {
    sph::cli::exit_on_error("validate", || {
        let args = Args::parse();
        // Memory limit, and rayon's global pool with this thread in it; the
        // solvers of the report step on it.
        args.common.setup()?;
        // The full report goes into docs/ unless --out says otherwise.
        let out = if args.common.quick || args.common.out.is_some() {
            args.common.out_dir("validate")
        } else {
            PathBuf::from("docs")
        };
        let summary = write_report(&ValidationOptions {
            quick: args.common.quick,
            out,
            only: args.only,
            precision: sph::core::Precision::parse(&args.precision).unwrap_or_default(),
        })?;
        println!(
            "validation report: {} (total {:.0} s)",
            summary.markdown.display(),
            summary.total_seconds
        );
        Ok(())
    });
}
