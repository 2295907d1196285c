//! The network's input normalisation: a fixed, named scale stored with the weights.
//!
//! The sensors of the peristalsis model report small numbers (radial strains of a few
//! percent, a content velocity of a few mm/s). Fed raw to a Glorot-initialised network with
//! zero biases, the input-dependent part of every pre-activation is ~100x smaller than what
//! the biases learn, so the policy first learns a constant action and its input dependence
//! ~100x more slowly (LeCun et al., "Efficient BackProp", 1998, §4.3: inputs should be
//! O(1)). The normalisation maps each feature entering the first dense layer (after
//! pooling) to `x' = (x − offset)/scale`; it is part of the network, so a policy file keeps
//! it and evaluation sees what training saw.

use crate::error::NnError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Per-feature affine normalisation `x' = (x − offset)/scale` of the first dense layer's
/// inputs (the pooled features). Empty vectors: the identity (what files written before
/// the normalisation existed hold).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputNormalisation {
    /// Subtracted from each feature, in the feature's unit. Empty or one per feature.
    pub offset: Vec<f64>,
    /// Each feature is divided by this, in the feature's unit; finite and > 0. Empty or one
    /// per feature.
    pub scale: Vec<f64>,
}

impl InputNormalisation {
    /// The identity: features enter unchanged.
    pub fn identity() -> Self {
        Self::default()
    }

    /// Division by `scale`, no offset.
    pub fn scaled(scale: Vec<f64>) -> Self {
        Self { offset: vec![0.0; scale.len()], scale }
    }

    /// Whether this is the identity (no offset, no scale given).
    pub fn is_identity(&self) -> bool {
        self.offset.is_empty() && self.scale.is_empty()
    }

    /// Checks the lengths against the number of `features` and the values.
    pub fn validate(&self, features: usize) -> Result<(), NnError> {
        let bad = |field: &str, reason: String| Err(NnError::InvalidConfig { field: format!("normalisation.{field}"), reason });
        if self.is_identity() {
            return Ok(());
        }
        for (field, v) in [("offset", &self.offset), ("scale", &self.scale)] {
            if v.len() != features {
                return bad(field, format!("needs one value per feature ({features}), found {}", v.len()));
            }
        }
        if let Some((i, o)) = self.offset.iter().enumerate().find(|(_, o)| !o.is_finite()) {
            return bad(&format!("offset[{i}]"), format!("must be finite, found {o}"));
        }
        if let Some((i, s)) = self.scale.iter().enumerate().find(|(_, s)| !(s.is_finite() && **s > 0.0)) {
            return bad(&format!("scale[{i}]"), format!("must be finite and > 0, found {s}"));
        }
        Ok(())
    }

    /// Normalises a `features × batch` matrix in place.
    pub(crate) fn apply(&self, features: &mut DMatrix<f64>) {
        if self.is_identity() {
            return;
        }
        for (r, mut row) in features.row_iter_mut().enumerate() {
            let (o, s) = (self.offset[r], self.scale[r]);
            row.apply(|v| *v = (*v - o) / s);
        }
    }
}
