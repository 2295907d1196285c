//! The Wendland C2 kernel.
//!
//! W(r) = σ (1 − q)⁴ (1 + 4q), q = r/H, σ = 7/(πH²) in 2D and 21/(2πH³) in 3D;
//! W'(r) = −20σ q (1 − q)³/H, F = W'/r = −20σ (1 − q)³/H².
//!
//! References: H. Wendland, Adv. Comput. Math. 4 (1995) 389; W. Dehnen & H. Aly,
//! MNRAS 425 (2012) 1068, table 1.

use super::{check, Kernel};
use crate::lanes::Lanes;
use crate::SphError;
use std::f64::consts::PI;

/// The Wendland C2 kernel with support radius `H`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WendlandC2 {
    support: f64,
    inv_support: f64,
    sigma: f64,
    dimension: usize,
}

impl WendlandC2 {
    /// A Wendland C2 kernel of support radius `support_radius` (m) in `dimension` = 2 or 3.
    pub fn new(support_radius: f64, dimension: usize) -> Result<Self, SphError> {
        check(support_radius, dimension)?;
        let h = support_radius;
        let sigma = if dimension == 3 { 21.0 / (2.0 * PI * h * h * h) } else { 7.0 / (PI * h * h) };
        Ok(Self { support: h, inv_support: 1.0 / h, sigma, dimension })
    }
}

impl Kernel for WendlandC2 {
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
        let s2 = s * s;
        self.sigma * s2 * s2 * (1.0 + 4.0 * q)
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
        // (H − r)/H, not 1 − r/H: exactly zero at r = H.
        let s = ((self.support - r) * self.inv_support).max(0.0);
        -20.0 * self.sigma * s * s * s * self.inv_support * self.inv_support
    }

    #[inline(always)]
    fn derivative_over_r_lanes<L: Lanes>(&self, r: L) -> L {
        let s = ((L::splat(self.support) - r) * L::splat(self.inv_support)).max(L::splat(0.0));
        L::splat(-20.0 * self.sigma) * s * s * s * L::splat(self.inv_support) * L::splat(self.inv_support)
    }
}
