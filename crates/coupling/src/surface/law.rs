//! The wall force law and the named rule for its strength.

use crate::CouplingError;
use serde::{Deserialize, Serialize};

/// Parameters of the surface contact; the strength comes from the rule, never per scene.
///
/// Rule: the barrier `U(d_stop)`, the work the wall force does on a particle brought from the
/// range r0 to `d_stop = stop_fraction · r0`, is `safety_factor · ½ m v_ref²`, m the liquid
/// particle's mass and v_ref the largest wall speed the scene reaches. A particle arriving at
/// v_ref normal to the wall turns back well outside d_stop; one arriving with `safety_factor`
/// times that kinetic energy still turns at d_stop; none can reach the surface (U → ∞).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurfaceContactParameters {
    /// Range r0 of the wall force, m. Default 3.1416e-3 (half the paper's pitch dL: the wall
    /// acts within the half spacing a liquid particle keeps from its neighbours; a scene
    /// must start with no liquid closer than r0 to the surface — the paper's bath lattice
    /// has 2,400 of its 12,100 sites inside, the nearest 0.13 mm away). Valid: (0, 0.1].
    pub range: f64,
    /// Reference speed v_ref, the largest wall speed the scene reaches, m/s. Default 0.4
    /// (the paper scene's wall, docs/model.md §1.4). Valid: (0, 10].
    pub reference_speed: f64,
    /// Barrier over the reference kinetic energy ½ m v_ref². Default 10. Valid: [10, 1e6].
    pub safety_factor: f64,
    /// d_stop / r0, where the barrier is measured. Default 0.5. Valid: (0, 1).
    pub stop_fraction: f64,
    /// Repulsive exponent p1. Default 4. Valid: 2..=16, above `attractive_exponent`.
    pub repulsive_exponent: u32,
    /// Second exponent p2 (makes F vanish at r0). Default 2. Valid: 1..p1. Monaghan (1994)
    /// used (12, 4); (4, 2) gives the same barrier with a lower stiffness at the turning
    /// point, so a larger stable time step.
    pub attractive_exponent: u32,
}

impl Default for SurfaceContactParameters {
    fn default() -> Self {
        Self {
            range: 0.5 * 2.0 * std::f64::consts::PI * 0.025 / 25.0,
            reference_speed: 0.4,
            safety_factor: 10.0,
            stop_fraction: 0.5,
            repulsive_exponent: 4,
            attractive_exponent: 2,
        }
    }
}

fn invalid(field: &'static str, value: f64, limit: &'static str) -> CouplingError {
    CouplingError::Invalid { field, value, limit }
}

impl SurfaceContactParameters {
    /// Checks every field against its range.
    pub fn validate(&self) -> Result<(), CouplingError> {
        if !(self.range.is_finite() && self.range > 0.0 && self.range <= 0.1) {
            return Err(invalid("surface.range", self.range, "must lie in (0, 0.1] m"));
        }
        if !(self.reference_speed.is_finite() && self.reference_speed > 0.0 && self.reference_speed <= 10.0) {
            return Err(invalid("surface.reference_speed", self.reference_speed, "must lie in (0, 10] m/s"));
        }
        if !(self.safety_factor.is_finite() && (10.0..=1e6).contains(&self.safety_factor)) {
            return Err(invalid("surface.safety_factor", self.safety_factor, "must lie in [10, 1e6]"));
        }
        if !(self.stop_fraction.is_finite() && self.stop_fraction > 0.0 && self.stop_fraction < 1.0) {
            return Err(invalid("surface.stop_fraction", self.stop_fraction, "must lie in (0, 1)"));
        }
        if !(2..=16).contains(&self.repulsive_exponent) {
            return Err(invalid("surface.repulsive_exponent", f64::from(self.repulsive_exponent), "must lie in 2..=16"));
        }
        if !(1..self.repulsive_exponent).contains(&self.attractive_exponent) {
            return Err(invalid(
                "surface.attractive_exponent",
                f64::from(self.attractive_exponent),
                "must be at least 1 and below repulsive_exponent",
            ));
        }
        Ok(())
    }
}

/// The wall force along the surface normal (Monaghan 1994's Lennard-Jones-type boundary
/// force, repulsive only):
///
/// `F(d) = D_s [(r0/d)^p1 − (r0/d)^p2] / d` for `0 < d < r0`, 0 beyond, with
/// `U(d) = ∫_d^{r0} F = D_s [((r0/d)^p1 − 1)/p1 − ((r0/d)^p2 − 1)/p2]` (U(r0) = 0, U → ∞ as
/// d → 0, F > 0 on (0, r0) since p1 > p2) and stiffness
/// `k(d) = −dF/dd = D_s [(p1+1)(r0/d)^p1 − (p2+1)(r0/d)^p2] / d²`.
/// From the rule: `D_s = safety · ½ m v_ref² / u(s)`, `u(s) = (s^−p1 − 1)/p1 − (s^−p2 − 1)/p2`,
/// `s = stop_fraction`, so `U(d_stop) = safety · ½ m v_ref²` exactly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallForceLaw {
    /// Energy scale D_s, J.
    pub strength: f64,
    /// Range r0, m.
    pub range: f64,
    /// p1.
    pub repulsive_exponent: i32,
    /// p2.
    pub attractive_exponent: i32,
}

impl WallForceLaw {
    /// The law from the rule of [`SurfaceContactParameters`] for liquid particles of mass
    /// `liquid_mass` (kg; the heaviest, if masses differ).
    pub fn from_rule(params: &SurfaceContactParameters, liquid_mass: f64) -> Result<Self, CouplingError> {
        params.validate()?;
        if !(liquid_mass.is_finite() && liquid_mass > 0.0) {
            return Err(invalid("liquid_mass", liquid_mass, "must be positive (kg)"));
        }
        let (p1, p2) = (params.repulsive_exponent as i32, params.attractive_exponent as i32);
        let s = params.stop_fraction;
        let u = (s.powi(-p1) - 1.0) / f64::from(p1) - (s.powi(-p2) - 1.0) / f64::from(p2);
        let barrier = params.safety_factor * 0.5 * liquid_mass * params.reference_speed.powi(2);
        Ok(Self { strength: barrier / u, range: params.range, repulsive_exponent: p1, attractive_exponent: p2 })
    }

    /// Force magnitude at distance `d` from the surface, N (∞ at d ≤ 0, 0 at d ≥ r0).
    #[inline]
    pub fn force(&self, d: f64) -> f64 {
        if d >= self.range {
            return 0.0;
        }
        if d <= 0.0 {
            return f64::INFINITY;
        }
        let q = self.range / d;
        self.strength * (q.powi(self.repulsive_exponent) - q.powi(self.attractive_exponent)) / d
    }

    /// Potential energy at distance `d`, J (the work of F from r0 to d).
    #[inline]
    pub fn energy(&self, d: f64) -> f64 {
        if d >= self.range {
            return 0.0;
        }
        if d <= 0.0 {
            return f64::INFINITY;
        }
        let q = self.range / d;
        let (p1, p2) = (self.repulsive_exponent, self.attractive_exponent);
        self.strength * ((q.powi(p1) - 1.0) / f64::from(p1) - (q.powi(p2) - 1.0) / f64::from(p2))
    }

    /// Stiffness −dF/dd at distance `d`, N/m.
    pub fn stiffness(&self, d: f64) -> f64 {
        if d >= self.range || d <= 0.0 {
            return if d <= 0.0 { f64::INFINITY } else { 0.0 };
        }
        let q = self.range / d;
        let (p1, p2) = (self.repulsive_exponent, self.attractive_exponent);
        self.strength * (f64::from(p1 + 1) * q.powi(p1) - f64::from(p2 + 1) * q.powi(p2)) / (d * d)
    }

    /// The turning distance of a particle of mass `mass` arriving normal to a fixed wall at
    /// `speed`: the d with `U(d) = ½ m v²` (bisection; U decreases monotonically in d).
    pub fn turning_distance(&self, mass: f64, speed: f64) -> f64 {
        let e = 0.5 * mass * speed * speed;
        let (mut lo, mut hi) = (0.0, self.range);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.energy(mid) > e {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The explicit time-step limit `2/√(k(d_turn)/m)` of a particle of `mass` arriving at
    /// `speed` (the stiffness where it turns; a larger dt lets it step past the barrier), s.
    pub fn time_step_limit(&self, mass: f64, speed: f64) -> f64 {
        2.0 / (self.stiffness(self.turning_distance(mass, speed)) / mass).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_sets_the_barrier_and_energy_integrates_the_force() {
        let p = SurfaceContactParameters::default();
        let law = WallForceLaw::from_rule(&p, 2.48e-4).unwrap();
        let barrier = law.energy(p.stop_fraction * p.range);
        assert!((barrier / (10.0 * 0.5 * 2.48e-4 * 0.16) - 1.0).abs() < 1e-12, "{barrier}");
        // ∫ F over [d, r0] by the trapezoid rule equals U(d).
        let d = 0.3 * p.range;
        let n = 200_000;
        let h = (p.range - d) / n as f64;
        let integral: f64 = (0..n).map(|i| 0.5 * h * (law.force(d + i as f64 * h) + law.force(d + (i + 1) as f64 * h))).sum();
        assert!((integral / law.energy(d) - 1.0).abs() < 1e-6, "{integral} vs {}", law.energy(d));
        // Stiffness is −dF/dd.
        let fd = -(law.force(d + 1e-9) - law.force(d - 1e-9)) / 2e-9;
        assert!((fd / law.stiffness(d) - 1.0).abs() < 1e-5);
        let turn = law.turning_distance(2.48e-4, 0.4);
        assert!((law.energy(turn) / (0.5 * 2.48e-4 * 0.16) - 1.0).abs() < 1e-9 && turn > p.stop_fraction * p.range);
    }

    #[test]
    fn diverges_and_vanishes_beyond_range() {
        let law = WallForceLaw::from_rule(&SurfaceContactParameters::default(), 2.48e-4).unwrap();
        assert_eq!(law.force(law.range), 0.0);
        assert_eq!(law.force(2.0 * law.range), 0.0);
        assert!(law.force(0.999 * law.range) > 0.0);
        let mut last: f64 = 0.0;
        for k in 1..12 {
            let f = law.force(law.range * 0.5f64.powi(k));
            assert!(f > 10.0 * last, "{f} after {last}");
            last = f;
        }
        assert!(law.force(1e-12) > 1e30);
    }

    #[test]
    fn rejects_a_weak_rule() {
        let p = SurfaceContactParameters { safety_factor: 5.0, ..Default::default() };
        assert!(matches!(WallForceLaw::from_rule(&p, 1e-4), Err(CouplingError::Invalid { field: "surface.safety_factor", .. })));
        let p = SurfaceContactParameters { attractive_exponent: 4, ..Default::default() };
        assert!(matches!(p.validate(), Err(CouplingError::Invalid { field: "surface.attractive_exponent", .. })));
    }
}
