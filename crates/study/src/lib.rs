//! The derailment study of the freight paper (`shared/papers/freight-derailment-rsm.txt`
//! §4–5) end to end: a study file ([`file`]) → its plan, a designed experiment replicated over
//! Lenoir-link states ([`plan`]) → one simulation per run, resumable, on one machine or as an
//! indexed job of Slurm or another engine ([`execute`], [`slurm`]) → EN 14363 processing per
//! wheel → second-order response surfaces with stepwise significance and their maxima
//! ([`collect`]).
//!
//! ```no_run
//! use raildyn_study::{Plan, Study, collect, execute};
//! use std::path::Path;
//!
//! let study = Study::read(Path::new("fixtures/studies/freight-derailment.toml"))?;
//! let plan = Plan::new(&study)?;
//! let dir = Path::new("target/study");
//! plan.write(dir)?;
//! let all: Vec<usize> = (0..plan.runs.len()).collect();
//! execute::run(&study, &plan, dir, &all, 2, &|o| eprintln!("{} done", o.id))?;
//! for s in collect::surfaces(&study, &plan, dir)? {
//!     println!("{} {} {:?}: max {:.3}", s.quantity.label(), s.wheel, s.level, s.optimum_value);
//! }
//! # Ok::<(), raildyn_study::StudyError>(())
//! ```

pub mod collect;
pub mod error;
pub mod execute;
pub mod file;
pub mod plan;
pub mod slurm;

pub use error::{Result, StudyError};
pub use file::Study;
pub use plan::Plan;
