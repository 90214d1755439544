//! vipgran's parameter sweeps (docs/sweeps.md): a SWEEP.toml names a base configuration, a
//! grid of config keys (cartesian product), explicit cases and seeds; every case gets a
//! stable name from its parameters and runs `vipgran run` into `DIR/cases/<name>/`.
//! Cases run locally side by side ([`run_local`]) or as one Slurm array task each
//! ([`write_sbatch`]), both through [`run_case`], which skips a finished case and resumes a
//! killed one. [`collect`] gathers every case into `sweep.csv`, `sweep.h5`, figures and a
//! report; missing and failed cases are listed, not fatal.

#![warn(missing_docs)]

mod cases;
mod collect;
mod local;
mod run_case;
mod slurm;
mod spec;

pub use cases::{Case, Sweep};
pub use collect::{collect, CaseRow, Collected};
pub use local::run_local;
pub use run_case::{run_case, CaseOutcome};
pub use slurm::{estimate, sbatch_script, write_sbatch, SlurmOptions};
pub use spec::SweepSpec;
