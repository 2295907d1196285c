//! Rings that reopen: a ring shape stiffness, a minimum lumen and a lumen dashpot.
//!
//! The paper's ring of 25 Hookean hoop springs gives back at most `2k c0 sin(π/n)` ≈ 0.79 mN
//! per particle at full collapse, less than the actuator's 1 mN, and has no bending
//! stiffness: a contracted section closes onto the axis, folds and tangles, and never reopens
//! (docs/model.md §1.3–1.4). [`LumenSupport`] adds three per-ring terms, each computed in the
//! ring's cross-section plane (the (y, z) components of a tube, the (x, y) plane of a 2D
//! ring), each translation invariant so each ring's forces sum to zero (momentum conserved):
//!
//! * **Ring shape stiffness.** Shape matching with a similarity transform (Müller et al.
//!   2005, *Meshless deformations based on shape matching*, SIGGRAPH, §3, here with a
//!   rotation and a scale): with `d_i` the in-plane vector from the ring's centroid to
//!   particle i (as a complex number) and `u_i = e^{2πi·k/n}` its slot on the regular
//!   polygon, the best similarity is `z = (1/n) Σ d_i ū_i` and the energy
//!   `E = ½ κ Σ_i |d_i − z u_i|²` gives `F_i = −κ (d_i − z u_i)` (envelope theorem: z
//!   minimises E; the centroid's own dependence drops because `Σ_i (d_i − z u_i) = 0`).
//!   In 3D the *planarity* energy `E = ½ κ Σ_i (x_i − x̄)²` (x along the axis, x̄ the ring's
//!   mean) gives `F_i = −κ (x_i − x̄) x̂`: each ring stays a cross-section of the tube. A
//!   least-squares plane (free to tilt) was not enough: a squeezed section's rings tilted
//!   until nearly parallel to the axis (x spread 8 cm, projected radius 0.007 m, hoop springs
//!   at rest) and stayed shut.
//!   Neither resists a uniform contraction, a translation or a rotation about the axis of the
//!   ring; together they resist every other shape mode, including a reordering
//!   of the particles around the ring (a roundness-only term, `½κ Σ (ρ_i − ρ̄)²`, let a
//!   squeezed ring fold into a star polygon of winding number 3, radius 0.17 R with its hoop
//!   springs near rest, which then never reopened). Why: a contracted ring's
//!   hoop springs are compressed, `T = k (c0 − c)`, and a compressed chain buckles in any
//!   transverse mode whose stiffness is below `4T/c` (the zigzag's, the worst). Local angle
//!   bending strong enough for that (k_b ≳ T r²/(3c) for the oval mode, Levy's ring) made
//!   the bending modes stiffer than dt = 2e-3 s allows; an unsigned or in-plane-only angle
//!   let the squeezed tube buckle and blow up within 0.3–0.8 s in the membrane test, at
//!   dt = 5e-4 s too (a physical instability, not the time step).
//! * **Minimum lumen.** The shoelace area `A` of the ring (in-plane) feels the pressure
//!   `p(A) = P0 (A_min/A − 1)` for `A < A_min = π r_min²`, zero above, giving
//!   `F_i = p depth ∇_i A`, `∇_i A = ½ (x_{i+1} − x_{i−1})⊥` (so `Σ_i ∇_i A = 0`), energy
//!   `U = depth P0 [A_min ln(A_min/A) − (A_min − A)]`. On a round ring of radius r the force
//!   per particle is `P0 depth sin(2π/n) r (r_min²/r² − 1)`: it grows without bound as r → 0,
//!   so the lumen never closes to a point (a *bounded occlusion*: the real gut's wall
//!   thickness and mucosal folds). Below `A_floor = A_min/4` (r_min/2, the designed stop; a
//!   crumpled or inverted ring) the pressure is held at `p(A_floor) = 3 P0` instead of
//!   diverging or changing sign: a crumpled ring's area falls far below its radius's πr², and
//!   a floor of 10⁻² A_min (pressure 99 P0) is too stiff for the time step
//!   (docs/decisions.md, "Rings reopen by a lumen support").
//! * **Lumen dashpot.** A Rayleigh dissipation `½ η_A (dA/dt)²` on the ring's
//!   area rate, `F_i = −η_A (dA/dt) ∇_i A`, `dA/dt = Σ_i ∇_i A · v_i`: a viscous resistance
//!   to changes of the lumen (the surrounding tissue), which damps the breathing mode only
//!   (rigid motions and shape modes at constant area are untouched, and so is momentum).
//!
//! Rules for the defaults (all from the lattice and the actuator, none per scene), with
//! `n` particles per ring, R the reference radius, `c0` the hoop rest length, k the hoop
//! stiffness, m the particle mass, f the radial load to hold (the actuator's force):
//! * `r_min = minimum_lumen_fraction · R`;
//! * `P0 = f (R − r_min/2) / (depth sin(2π/n) r_min² (ln 2 − 3/8))`: the barrier's work
//!   on a round ring from r_min down to `r_min/2`,
//!   `P0 depth sin(2π/n) [r_min² ln(r_min/r) − (r_min² − r²)/2]`, equals the actuator's work
//!   `f (R − r_min/2)` over the whole collapse from R, so a ring driven shut from rest at
//!   full speed (no liquid, no hoop springs to help) still stops above r_min/2. A static
//!   balance (force `f` at `r = 0.618 r_min`) is not enough: a ring collapsing from R under
//!   1 mN arrives at the minimum lumen moving and overshoots it (docs/decisions.md, "Rings
//!   reopen by a lumen support");
//! * `κ = 8 k (R/r_min − 1)`: twice the zigzag threshold `4T/c = 4k (R/r − 1)` at the minimum
//!   lumen (the squeeze stops near r_min); its frequency √(κ/m) = 219 rad/s for the paper's
//!   wall at r_min = R/4 (dt limit 2/ω = 9e-3 s);
//! * `η_A = 2 ζ ω m / (n R² sin²(2π/n))` for a damping ratio ζ of the breathing mode
//!   `ω = 2 sin(π/n) √(k/m)` at R.

use std::f64::consts::PI;

use peristalsis_core::{ForceTerm, Vector};
use serde::{Deserialize, Serialize};

use crate::error::{non_negative, positive, LsmError};
use crate::membrane::{LatticeShape, Membrane};

/// `A_floor/A_min`: below `A_floor` the lumen pressure is held at `p(A_floor) = 3 P0` (the
/// designed stop r_min/2), so a crumpled or inverted ring is pushed open with a bounded force.
const FLOOR: f64 = 0.25;

/// Parameters of [`LumenSupport`]; each default follows the rule in the module docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LumenParameters {
    /// Minimum lumen radius over the reference radius, r_min/R. Default 0.25. Valid: (0, 1).
    pub minimum_lumen_fraction: f64,
    /// Radial force per particle the minimum lumen must hold (sets P0), N. Default 1e-3 (the
    /// actuator's force, docs/model.md §3). Valid: positive.
    pub design_force: f64,
    /// Ring shape (roundness and planarity) stiffness κ, N/m; `None` (default) = the rule
    /// `8 k (R/r_min − 1)`. Valid: non-negative.
    pub shape_stiffness: Option<f64>,
    /// Damping ratio ζ of the ring's breathing mode given by the lumen dashpot. Default 1
    /// (critical: without it a released section of the membrane alone keeps breathing at
    /// ±40% of R; the liquid adds its own damping in the coupled world). Valid: [0, 10].
    pub damping_ratio: f64,
}

impl Default for LumenParameters {
    fn default() -> Self {
        Self { minimum_lumen_fraction: 0.25, design_force: 1e-3, shape_stiffness: None, damping_ratio: 1.0 }
    }
}

impl LumenParameters {
    /// Checks every field against its range.
    pub fn validate(&self) -> Result<(), LsmError> {
        let f = self.minimum_lumen_fraction;
        if !(f.is_finite() && f > 0.0 && f < 1.0) {
            return Err(LsmError::Invalid { field: "minimum_lumen_fraction", value: f, limit: "in (0, 1)" });
        }
        positive("design_force", self.design_force)?;
        if let Some(k) = self.shape_stiffness {
            non_negative("shape_stiffness", k)?;
        }
        if !(self.damping_ratio.is_finite() && (0.0..=10.0).contains(&self.damping_ratio)) {
            return Err(LsmError::Invalid { field: "damping_ratio", value: self.damping_ratio, limit: "in [0, 10]" });
        }
        Ok(())
    }
}

/// The per-ring reopening terms (shape stiffness, minimum lumen, lumen dashpot) as one
/// [`ForceTerm`] on a tube or a 2D ring; see the module docs for the equations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LumenSupport {
    /// Ring shape (roundness and planarity) stiffness κ, N/m.
    pub shape_stiffness: f64,
    /// Minimum lumen area A_min = π r_min², m².
    pub minimum_area: f64,
    /// Barrier pressure scale P0, Pa.
    pub lumen_pressure: f64,
    /// Lumen viscosity η_A, N·s/m³ (0 = no dashpot).
    pub lumen_viscosity: f64,
    /// Out-of-plane depth a ring stands for (the layout's depth), m.
    pub depth: f64,
}

/// The two in-plane components of a ring particle: (y, z) of a tube, (x, y) of a 2D ring.
#[inline]
fn plane<const D: usize>(x: &Vector<D>) -> [f64; 2] {
    if D == 3 {
        [x[1], x[2]]
    } else {
        [x[0], x[1]]
    }
}

#[inline]
fn add_plane<const D: usize>(a: &mut Vector<D>, f: [f64; 2], scale: f64) {
    let o = if D == 3 { 1 } else { 0 };
    a[o] += f[0] * scale;
    a[o + 1] += f[1] * scale;
}

impl LumenSupport {
    /// The term for `membrane` (a tube or a 2D ring) with hoop springs of `hoop_stiffness`
    /// (N/m), the defaults from the rules of the module docs.
    pub fn from_rule<const D: usize>(params: &LumenParameters, membrane: &Membrane<D>, hoop_stiffness: f64) -> Result<Self, LsmError> {
        params.validate()?;
        positive("hoop_stiffness", hoop_stiffness)?;
        let l = &membrane.layout;
        if !matches!(l.shape, LatticeShape::Tube | LatticeShape::Ring) || l.particles_per_ring < 3 {
            return Err(LsmError::Shape { term: "lumen-support", shape: l.shape, expected: "tubes and rings of at least 3 particles" });
        }
        let n = l.particles_per_ring as f64;
        let radius = membrane.reference_radius;
        let r_min = params.minimum_lumen_fraction * radius;
        let shape = params.shape_stiffness.unwrap_or(8.0 * hoop_stiffness * (radius / r_min - 1.0));
        let mass = membrane.masses.iter().sum::<f64>() / membrane.len() as f64;
        let omega = 2.0 * (PI / n).sin() * (hoop_stiffness / mass).sqrt();
        let s2 = (2.0 * PI / n).sin();
        Ok(Self {
            shape_stiffness: shape,
            minimum_area: PI * r_min * r_min,
            lumen_pressure: params.design_force * (radius - 0.5 * r_min)
                / (l.depth * s2 * r_min * r_min * (std::f64::consts::LN_2 - 0.375)),
            lumen_viscosity: 2.0 * params.damping_ratio * omega * mass / (n * radius * radius * s2 * s2),
            depth: l.depth,
        })
    }

    /// The barrier pressure p(A), Pa (see the module docs; held at A_floor = A_min/4).
    #[inline]
    pub fn lumen_pressure_at(&self, area: f64) -> f64 {
        if area >= self.minimum_area {
            0.0
        } else {
            self.lumen_pressure * (self.minimum_area / area.max(FLOOR * self.minimum_area) - 1.0)
        }
    }

    /// Signed in-plane area of each ring (shoelace), m²; positive for the lattice's
    /// counter-clockwise order.
    pub fn ring_areas<const D: usize>(&self, membrane: &Membrane<D>) -> Vec<f64> {
        let ppr = membrane.layout.particles_per_ring;
        (0..membrane.layout.rings).map(|r| ring_area(membrane, r * ppr, ppr)).collect()
    }

    /// Energy of the shape and minimum-lumen terms, J (the dashpot dissipates, it stores none).
    pub fn energy<const D: usize>(&self, membrane: &Membrane<D>) -> f64 {
        let ppr = membrane.layout.particles_per_ring;
        let mut e = 0.0;
        for r in 0..membrane.layout.rings {
            let start = r * ppr;
            let shape = RingShape::of(membrane, start, ppr);
            e += 0.5 * self.shape_stiffness * shape.planar.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum::<f64>();
            if D == 3 {
                e += 0.5 * self.shape_stiffness * shape.residuals.iter().map(|s| s * s).sum::<f64>();
            }
            let a = ring_area(membrane, start, ppr);
            if a < self.minimum_area {
                let af = a.max(FLOOR * self.minimum_area);
                let (am, p0) = (self.minimum_area, self.lumen_pressure);
                // Below the floor the pressure is constant, so the energy grows linearly.
                let held = self.depth * p0 * (am * (am / af).ln() - (am - af));
                e += held + self.depth * self.lumen_pressure_at(af) * (af - a);
            }
        }
        e
    }
}

/// A ring's shape relative to its centroid (particles relative to its first, minimum image).
struct RingShape {
    /// In-plane residuals d_i − z u_i of the similarity fit.
    planar: Vec<[f64; 2]>,
    /// Axial offsets x_i − x̄ (3D; empty in 2D).
    residuals: Vec<f64>,
}

impl RingShape {
    fn of<const D: usize>(membrane: &Membrane<D>, start: usize, ppr: usize) -> Self {
        let n = ppr as f64;
        let rel: Vec<Vector<D>> = (0..ppr).map(|j| membrane.separation(start, start + j)).collect();
        let centroid = rel.iter().sum::<Vector<D>>() / n;
        let d: Vec<Vector<D>> = rel.iter().map(|x| x - centroid).collect();
        let slot = |k: usize| {
            let t = 2.0 * PI * k as f64 / n;
            [t.cos(), t.sin()]
        };
        let (mut zr, mut zi) = (0.0, 0.0);
        for (k, v) in d.iter().enumerate() {
            let (p, u) = (plane(v), slot(k));
            zr += (p[0] * u[0] + p[1] * u[1]) / n;
            zi += (p[1] * u[0] - p[0] * u[1]) / n;
        }
        let planar = d
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let (p, u) = (plane(v), slot(k));
                [p[0] - (zr * u[0] - zi * u[1]), p[1] - (zr * u[1] + zi * u[0])]
            })
            .collect();
        let residuals = if D == 3 { d.iter().map(|v| v[0]).collect() } else { Vec::new() };
        Self { planar, residuals }
    }
}

/// Shoelace area of the ring of `ppr` particles starting at `start`, from in-plane
/// separations relative to its first particle (so a periodic wrap cannot break it).
fn ring_area<const D: usize>(membrane: &Membrane<D>, start: usize, ppr: usize) -> f64 {
    let mut sum = 0.0;
    for j in 0..ppr {
        let a = plane(&membrane.separation(start, start + j));
        let b = plane(&membrane.separation(start, start + (j + 1) % ppr));
        sum += a[0] * b[1] - a[1] * b[0];
    }
    0.5 * sum
}

/// ∇_j A = ½ (x_{j+1} − x_{j−1})⊥ of the ring's shoelace area.
#[inline]
fn area_gradient<const D: usize>(membrane: &Membrane<D>, prev: usize, next: usize) -> [f64; 2] {
    let d = plane(&membrane.separation(prev, next));
    [0.5 * d[1], -0.5 * d[0]]
}

impl<const D: usize> ForceTerm<D, Membrane<D>> for LumenSupport {
    fn name(&self) -> &str {
        "lumen-support"
    }

    /// The ring shape stiffness κ (docs/sealed-wall.md §4): the lumen pressure acts on the
    /// ring's area, whose stiffness per particle is of the order of the hoop springs'.
    fn max_stiffness(&self, _membrane: &Membrane<D>) -> f64 {
        self.shape_stiffness
    }

    fn add_accelerations(&self, membrane: &Membrane<D>, accelerations: &mut [Vector<D>]) {
        let ppr = membrane.layout.particles_per_ring;
        for r in 0..membrane.layout.rings {
            let start = r * ppr;
            let at = |j: usize| start + j % ppr;
            if self.shape_stiffness > 0.0 {
                let shape = RingShape::of(membrane, start, ppr);
                let kappa = self.shape_stiffness;
                for (j, r) in shape.planar.iter().enumerate() {
                    let q = start + j;
                    add_plane(&mut accelerations[q], *r, -kappa / membrane.masses[q]);
                }
                for (j, s) in shape.residuals.iter().enumerate() {
                    let q = start + j;
                    accelerations[q][0] -= kappa * s / membrane.masses[q];
                }
            }
            let area = ring_area(membrane, start, ppr);
            let p = self.lumen_pressure_at(area);
            let rate = if self.lumen_viscosity > 0.0 {
                (0..ppr)
                    .map(|j| {
                        let g = area_gradient(membrane, at(j + ppr - 1), at(j + 1));
                        let v = plane(&membrane.velocities[at(j)]);
                        g[0] * v[0] + g[1] * v[1]
                    })
                    .sum::<f64>()
            } else {
                0.0
            };
            let scale = p * self.depth - self.lumen_viscosity * rate;
            if scale != 0.0 {
                for j in 0..ppr {
                    let g = area_gradient(membrane, at(j + ppr - 1), at(j + 1));
                    let q = at(j);
                    add_plane(&mut accelerations[q], g, scale / membrane.masses[q]);
                }
            }
        }
    }
}
