//! Every integration test of this crate, compiled as one test binary: one link instead of
//! one per file, which was a large part of a cold `scripts/test` on a 2-core machine.
//! Each file below is a module; add new test files here.

mod cylinder_reference;
mod cylinder_steady_error;
mod env;
mod experiments;
mod gain_sweep;
mod joint_space;
mod preview;
mod report;
mod safety;
mod sinusoid_model;
mod sweeps_reference;
mod thesis_sponge_files;
mod wilcoxon_scipy;
