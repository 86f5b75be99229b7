//! Output formats (VTK, PNG) for SPH runs.
