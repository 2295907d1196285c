//! The M4 cubic B-spline kernel (Monaghan & Lattanzio 1985; Monaghan 1992).
//!
//! With smoothing length ℓ = H/2 and s = r/ℓ ∈ [0, 2):
//! W = σ (1 − 1.5s² + 0.75s³) for s < 1, W = σ·0.25(2 − s)³ for 1 ≤ s < 2,
//! σ = 10/(7πℓ²) in 2D and 1/(πℓ³) in 3D.
//! W' = (σ/ℓ)(−3s + 2.25s²) resp. −(σ/ℓ)·0.75(2 − s)²; F = W'/r = (σ/ℓ²)(−3 + 2.25s) for s < 1.
//!
//! Reference: J. J. Monaghan, Annu. Rev. Astron. Astrophys. 30 (1992) 543.

use super::{check, Kernel};
use crate::SphError;
use std::f64::consts::PI;

/// The cubic spline kernel with support radius `H` (= 2ℓ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicSpline {
    support: f64,
    inv_length: f64,
    sigma: f64,
    dimension: usize,
}

impl CubicSpline {
    /// A cubic spline of support radius `support_radius` (m; smoothing length is half of it).
    pub fn new(support_radius: f64, dimension: usize) -> Result<Self, SphError> {
        check(support_radius, dimension)?;
        let l = 0.5 * support_radius;
        let sigma = if dimension == 3 { 1.0 / (PI * l * l * l) } else { 10.0 / (7.0 * PI * l * l) };
        Ok(Self { support: support_radius, inv_length: 1.0 / l, sigma, dimension })
    }
}

impl Kernel for CubicSpline {
    fn support_radius(&self) -> f64 {
        self.support
    }
    fn dimension(&self) -> usize {
        self.dimension
    }
    #[inline]
    fn value(&self, r: f64) -> f64 {
        let s = r * self.inv_length;
        if r >= self.support {
            0.0
        } else if s >= 1.0 {
            // (H − r)/ℓ, not 2 − r/ℓ: exactly zero at r = H.
            let t = (self.support - r) * self.inv_length;
            self.sigma * 0.25 * t * t * t
        } else {
            self.sigma * (1.0 - 1.5 * s * s + 0.75 * s * s * s)
        }
    }
    #[inline]
    fn derivative(&self, r: f64) -> f64 {
        let s = r * self.inv_length;
        if r >= self.support {
            0.0
        } else if s >= 1.0 {
            // (H − r)/ℓ, not 2 − r/ℓ: exactly zero at r = H.
            let t = (self.support - r) * self.inv_length;
            -0.75 * self.sigma * self.inv_length * t * t
        } else {
            self.sigma * self.inv_length * (-3.0 * s + 2.25 * s * s)
        }
    }
    #[inline]
    fn derivative_over_r(&self, r: f64) -> f64 {
        let s = r * self.inv_length;
        if r >= self.support {
            0.0
        } else if s >= 1.0 {
            // (H − r)/ℓ, not 2 − r/ℓ: exactly zero at r = H.
            let t = (self.support - r) * self.inv_length;
            -0.75 * self.sigma * self.inv_length * self.inv_length * t * t / s
        } else {
            self.sigma * self.inv_length * self.inv_length * (-3.0 + 2.25 * s)
        }
    }
}
