//! Studies and pipelines of the peristalsis model, as library functions: what the
//! `peristalsis` command line runs, reusable from any other crate.
//!
//! * [`reproduce`]: the paper end to end — a five-stage resumable pipeline (sweep, training,
//!   healthy runs, inflamed runs, report) and the report that compares every reproduction
//!   target of docs/model.md §7 with the run's own numbers;
//! * [`train`]: the cross-entropy training set-up of the ENS-shaped policy (episode
//!   scenario, environment factory, trainer, progress and learning-curve chart);
//! * [`speed_accuracy`]: what accuracy each fidelity buys for its cost;
//! * [`stability`]: where the explicit time stepping fails, against the predicted limits of
//!   docs/model.md §6;
//! * [`bench`]: throughput of the solvers, the network and the training loop;
//! * [`validate`]: the analytic validation cases behind one dispatch;
//! * [`text`]: the summary lines and terminal tables the command line prints;
//! * `distributed` (feature `mpi`): the episodes of every CEM iteration spread over MPI ranks.
//!
//! Every table is a [`peristalsis_core::table::Table`] and every file is written atomically.
//!
//! ```
//! use peristalsis_studies::reproduce::{Fidelity, Plan};
//!
//! let plan = Plan::new(Fidelity::Fast, true);
//! assert_eq!(plan.sweep_speeds.len(), 3);
//! assert_eq!("paper".parse::<Fidelity>().unwrap(), Fidelity::Paper);
//! ```
#![warn(missing_docs)]

pub mod bench;
pub mod calibrate;
#[cfg(feature = "mpi")]
pub mod distributed;
mod errors;
pub mod evaluation;
mod load;
mod progress;
pub mod reproduce;
pub mod speed_accuracy;
pub mod stability;
pub mod text;
pub mod train;
pub mod validate;

pub use errors::error_chain;
pub use load::load_scenario;
