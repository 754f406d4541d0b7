//! `ballast`: a discrete-element engine for railway ballast on rapier.

pub mod bench;
pub mod cli;
pub mod compare;
pub mod contact;
pub mod control;
pub mod diagnose;
pub mod error;
pub mod load;
pub mod material;
pub mod math;
pub mod output;
pub mod replay;
pub mod rig;
pub mod run;
pub mod run_cache;
pub mod scenario;
pub mod sense;
pub mod shape;
pub mod specimen;
pub mod team;
pub mod timestep;
pub mod world;
