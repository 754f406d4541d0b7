//! The test suite, as one binary: each module is a file beside this one, and
//! every module links the library once, here (23 binaries each linking
//! rapier took most of the suite's build on two cores). Helpers shared by
//! the modules are in `util/`.
//!
//! Run one group with a filter, e.g. `cargo test --release --test
//! integration direct_shear::`. Rig runs and diagnoses hold the cores they
//! use (`util::Cores`), so that two of them never split a core.
//!
//! - Contact physics on one or two spheres: `resting_and_bouncing`,
//!   `chung_ooi`, `rolling_resistance`, `bonded_clumps`; one contact's
//!   tangential dashpot: `tangential_damping`.
//! - Shapes and gradings: `shape_mass_properties`, `shape_scanned`,
//!   `shape_stl_errors`, `psd_grading`.
//! - Loads and control: `load_functions`, `load_train_passage`,
//!   `control_servo`.
//! - Input: `scenario_errors`, `rig_input_errors`, `cli_exit_codes`; fuzzing
//!   of the readers (`fuzz_scenario`, `fuzz_measured`, `fuzz_stl`, with
//!   proptest: `PROPTEST_CASES=20000` for a long run).
//! - Output and replay: `output_series`, `determinism_and_replay`,
//!   `fault_tolerant_runs` (checkpoints, kills, signals), `run_cache_admin`
//!   (the cache on disk: killed runs, list, prune).
//! - Rigs: `direct_shear`, `push_test`, `cyclic_box`, `calibration`, `triaxial_cell` (the cyclic triaxial cell as a rig file), `triaxial_membrane` (the same cell with a membrane).
//! - Comparison and diagnosis: `compare_metrics`, `compare_measured`,
//!   `compare_rigs`, `diagnose`.
//! - `preview`: the rig drawn and checked without a time step.
//! - Many runs: `sweep` (its input), `slurm_executor` (against a Slurm
//!   cluster on this machine, which `util::slurm` starts).

mod util;

mod bonded_clumps;
mod calibration;
mod chung_ooi;
mod cli_exit_codes;
mod compare_measured;
mod compare_metrics;
mod compare_rigs;
mod control_servo;
mod custom_rig;
mod cyclic_box;
mod determinism_and_replay;
mod diagnose;
mod direct_shear;
mod fault_tolerant_runs;
mod fuzz_measured;
mod fuzz_scenario;
mod fuzz_stl;
mod load_functions;
mod load_train_passage;
mod membrane;
mod output_series;
mod preview;
mod prismoidal_box;
mod psd_grading;
mod push_test;
mod resting_and_bouncing;
mod rig_input_errors;
mod rolling_resistance;
mod run_cache_admin;
mod scenario_errors;
mod shape_mass_properties;
mod shape_scanned;
mod shape_stl_errors;
mod slurm_executor;
mod sweep;
mod tangential_damping;
mod triaxial_cell;
mod triaxial_membrane;
