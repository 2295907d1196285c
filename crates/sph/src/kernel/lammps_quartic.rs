//! The quartic density kernel of LAMMPS `pair_style sph/rhosum`.
//!
//! W(r) = σ (1 − q²)⁴, q = r/H, σ = 2.1541870227/H³ in 3D (= 1/∫₀¹4πq²(1 − q²)⁴dq) and
//! 5/(πH²) in 2D; W' = −8σ q (1 − q²)³/H, F = W'/r = −8σ (1 − q²)³/H².
//!
//! Reference: LAMMPS `src/SPH/pair_sph_rhosum.cpp`.

use super::{check, Kernel};
use crate::lanes::Lanes;
use crate::SphError;
use std::f64::consts::PI;

/// The LAMMPS `sph/rhosum` quartic kernel with support radius `H`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LammpsQuartic {
    support: f64,
    inv_support: f64,
    sigma: f64,
    dimension: usize,
}

impl LammpsQuartic {
    /// A quartic kernel of support radius `support_radius` (m) in `dimension` = 2 or 3.
    pub fn new(support_radius: f64, dimension: usize) -> Result<Self, SphError> {
        check(support_radius, dimension)?;
        let h = support_radius;
        let sigma = if dimension == 3 { 2.154_187_022_7 / (h * h * h) } else { 5.0 / (PI * h * h) };
        Ok(Self { support: h, inv_support: 1.0 / h, sigma, dimension })
    }
}

impl Kernel for LammpsQuartic {
    fn support_radius(&self) -> f64 {
        self.support
    }
    fn dimension(&self) -> usize {
        self.dimension
    }
    #[inline]
    fn value(&self, r: f64) -> f64 {
        // Compare r with H itself: r·(1/H) can round to 1 − ε at r = H.
        if r >= self.support {
            return 0.0;
        }
        let q = r * self.inv_support;
        let s = 1.0 - q * q;
        let s2 = s * s;
        self.sigma * s2 * s2
    }
    #[inline]
    fn derivative(&self, r: f64) -> f64 {
        if r >= self.support {
            return 0.0;
        }
        r * self.derivative_over_r(r)
    }
    #[inline]
    fn derivative_over_r(&self, r: f64) -> f64 {
        // Branch-free (see `Lucy::derivative_over_r`).
        // (H − r)(H + r)/H², exactly zero at r = H.
        let s = ((self.support - r).max(0.0) * (self.support + r)) * self.inv_support * self.inv_support;
        -8.0 * self.sigma * s * s * s * self.inv_support * self.inv_support
    }

    #[inline(always)]
    fn derivative_over_r_lanes<L: Lanes>(&self, r: L) -> L {
        let h = L::splat(self.support);
        let inv = L::splat(self.inv_support);
        let s = ((h - r).max(L::splat(0.0)) * (h + r)) * inv * inv;
        L::splat(-8.0 * self.sigma) * s * s * s * inv * inv
    }
}
