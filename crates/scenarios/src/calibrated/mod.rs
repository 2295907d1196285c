//! A reduced-order training environment calibrated against the paper's scene.
//!
//! * [`trace`]: recorded paper-scene runs (one sample per decision interval) and the random
//!   action sequences they follow;
//! * [`model`]: the reduced-order model, ε and v_COM as a nonlinear autoregressive response
//!   to the wave-speed history with the viscosity as an input;
//! * [`fit`]: its least-squares fit to recorded runs;
//! * [`environment`]: the model as a [`peristalsis_rl::Environment`], with the interface of
//!   [`crate::environment::PeristalsisEnvironment`];
//! * [`file`]: the calibration file (model, the runs it was fitted on, its qualification).

pub mod environment;
pub mod file;
pub mod fit;
pub mod model;
pub mod trace;

pub use environment::{CalibratedEnvironment, CalibratedFactory};
pub use file::{Calibration, CalibrationError, CALIBRATION_FORMAT, CALIBRATION_VERSION};
pub use fit::{fit, FitError};
pub use model::{ModelForm, ModelState, ReducedModel};
pub use trace::{random_actions, ActionPlan, ActionSegment, RunPlan, Trace};
