//! The Lucy (1977) quartic kernel in the form LAMMPS `pair_style sph/taitwater` uses.
//!
//! W(r) = σ (1 + 3q)(1 − q)³, q = r/H, σ = 105/(16πH³) in 3D and 5/(πH²) in 2D;
//! W'(r) = −12σ q (1 − q)²/H, F = W'/r = −12σ (1 − q)²/H².
//! (3D: 12·105/(16π) = 25.0669..., the constant of LAMMPS' `wfd`.)
//!
//! Reference: L. B. Lucy, Astron. J. 82 (1977) 1013; LAMMPS `src/SPH/pair_sph_taitwater.cpp`.

use super::{check, Kernel};
use crate::lanes::Lanes;
use crate::SphError;
use std::f64::consts::PI;

/// The Lucy kernel with support radius `H` (= LAMMPS' `h`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lucy {
    support: f64,
    inv_support: f64,
    sigma: f64,
    dimension: usize,
}

impl Lucy {
    /// A Lucy kernel of support radius `support_radius` (m) in `dimension` = 2 or 3.
    pub fn new(support_radius: f64, dimension: usize) -> Result<Self, SphError> {
        check(support_radius, dimension)?;
        let h = support_radius;
        let sigma = if dimension == 3 { 105.0 / (16.0 * PI * h * h * h) } else { 5.0 / (PI * h * h) };
        Ok(Self { support: h, inv_support: 1.0 / h, sigma, dimension })
    }
}

impl Kernel for Lucy {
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
        let s = 1.0 - q;
        self.sigma * (1.0 + 3.0 * q) * s * s * s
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
        // Branch-free: the pair loop calls this for every listed pair, and a data-dependent
        // branch at the support edge would mispredict for the pairs in the Verlet skin.
        // (H − r)/H, not 1 − r/H: exactly zero at r = H.
        let s = ((self.support - r) * self.inv_support).max(0.0);
        -12.0 * self.sigma * s * s * self.inv_support * self.inv_support
    }

    #[inline(always)]
    fn derivative_over_r_lanes<L: Lanes>(&self, r: L) -> L {
        let s = ((L::splat(self.support) - r) * L::splat(self.inv_support)).max(L::splat(0.0));
        L::splat(-12.0 * self.sigma) * s * s * L::splat(self.inv_support) * L::splat(self.inv_support)
    }
}
