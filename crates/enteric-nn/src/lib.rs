//! A small dense network shaped like the enteric nervous system (ENS), trained by
//! backpropagation with Adam.
//!
//! The ENS network of the peristalsis model (docs/model.md §4) reads the stretches
//! `εᵢ = (rᵢ − R)/R` of the 250 wall particles of the receiving segment, pools them into
//! their mean, and chooses one of three actions (increase, keep, decrease the wave speed):
//!
//! ```text
//! x ∈ ℝᴺ ──mean──▶ x̄ ──Dense(100, relu)──▶ ──Dense(100, relu)──▶ ──Dense(3, softmax)──▶ p
//! ```
//!
//! * Dense layer: `z = W a + b`; relu `g(z) = max(0, z)`; softmax `pₖ = e^{zₖ}/Σⱼ e^{zⱼ}`.
//! * Loss: categorical cross-entropy averaged over a batch, `L = −(1/B) Σ_b log p_{b,y_b}`;
//!   gradient `∂L/∂z_L = (p − onehot(y))/B`, back-propagated by `δₗ₋₁ = (Wₗᵀδₗ) ⊙ g'(zₗ₋₁)`.
//! * Optimiser: [`Adam`] with Keras's defaults (α = 1e-3, β₁ = 0.9, β₂ = 0.999, ε̂ = 1e-7)
//!   and Keras's update form.
//! * Initialisation: Glorot uniform `U(−√(6/(n_in+n_out)), +√(6/(n_in+n_out)))`, zero
//!   biases, drawn from a seeded `StdRng`.
//! * Input normalisation: [`InputNormalisation`], `x' = (x − offset)/scale` per pooled
//!   feature, stored in the network file so the first layer sees O(1) inputs.
//! * Perception: [`Inflammation`] maps ε to `ε/(1 − φ/100)`; [`omniscient_input`] builds the
//!   omniscient baseline's input (content position relative to the wave).
//! * Files: [`Network::save`]/[`Network::load`] write versioned JSON atomically
//!   ([`mod@file`]); every error names the file.
//!
//! Sizes are configurable through [`NetworkConfig`]; [`NetworkConfig::ens`] and
//! [`NetworkConfig::omniscient`] give the two variants of the paper.
//!
//! ```
//! use peristalsis_enteric_nn::{Adam, AdamParams, FitOptions, Network, NetworkConfig};
//! use rand::{rngs::StdRng, SeedableRng};
//!
//! let mut net = Network::new(NetworkConfig::ens(250), 42).unwrap();
//! let strains = vec![0.02; 250];
//! let p = net.probabilities(&strains).unwrap();
//! assert_eq!(p.len(), 3);
//! assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
//!
//! // One epoch on two labelled observations: stretched wall -> "decrease" (class 2).
//! let mut adam = Adam::new(AdamParams::default(), &net).unwrap();
//! let inputs = vec![vec![0.08; 250], vec![0.0; 250]];
//! let report = net
//!     .fit(&mut adam, &inputs, &[2, 0], &FitOptions::default(), &mut StdRng::seed_from_u64(1))
//!     .unwrap();
//! assert!(report.final_loss().is_finite());
//! ```
#![warn(missing_docs)]

mod adam;
mod config;
mod error;
pub mod file;
mod network;
mod normalisation;
mod perception;
mod train;

pub use adam::{Adam, AdamParams};
pub use config::{Activation, NetworkConfig, Pooling};
pub use error::{FileError, NnError};
pub use network::{Dense, DenseGradient, Gradients, Network, Trace, NETWORK_FORMAT, NETWORK_FORMAT_VERSION};
pub use normalisation::InputNormalisation;
pub use perception::{omniscient_input, Inflammation};
pub use train::{FitOptions, FitReport};

/// Re-exported so callers build batches with the same nalgebra version.
pub use nalgebra;
