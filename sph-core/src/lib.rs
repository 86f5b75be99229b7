//! The multiphase WCSPH solver.
