//! `sph`: smoothed particle hydrodynamics for hydraulic engineering.
pub use sph_core as core;
pub use sph_eos as eos;
pub use sph_io as io;
pub use sph_kernels as kernels;
pub use sph_rheology as rheology;
