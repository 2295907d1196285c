//! Rings that reopen: the lumen support's forces are its energy's gradient, sum
//! to zero per ring, and a contracted section of the paper's tube reopens once released.

use peristalsis_core::{ForceTerm, Vector};
use peristalsis_lsm::{
    LatticeShape, LsmError, LumenParameters, LumenSupport, Membrane, MembraneIntegrator, RingParameters, SpringNetwork, TubeParameters,
    VelocityVerlet, VerletParameters,
};

use crate::common::jiggle;

/// The actuator of docs/model.md §3 on rings `first..first + count`: `force` (N) toward the axis.
struct Squeeze {
    first: usize,
    count: usize,
    force: f64,
}

impl ForceTerm<3, Membrane<3>> for Squeeze {
    fn name(&self) -> &str {
        "squeeze"
    }

    fn add_accelerations(&self, m: &Membrane<3>, acc: &mut [Vector<3>]) {
        let ppr = m.layout.particles_per_ring;
        for p in self.first * ppr..(self.first + self.count) * ppr {
            let radial = m.axis.radial_vector(&m.positions[p]);
            acc[p] -= radial * (self.force / (radial.norm() * m.masses[p]));
        }
    }
}

fn forces<const D: usize>(term: &LumenSupport, m: &Membrane<D>) -> Vec<Vector<D>> {
    let mut acc = vec![Vector::<D>::zeros(); m.len()];
    term.add_accelerations(m, &mut acc);
    acc.iter().zip(&m.masses).map(|(a, mass)| a * *mass).collect()
}

/// Checks that the forces sum to zero and equal −∇E (central differences, every `stride`-th
/// particle) to 1e-5 of the largest force.
fn assert_energy_gradient<const D: usize>(term: &LumenSupport, m: &Membrane<D>, stride: usize) {
    let f = forces(term, m);
    let total: Vector<D> = f.iter().sum();
    let scale = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(total.norm() < 1e-12 * scale * m.len() as f64, "sum {total:?}");
    let h = 1e-8;
    let mut worst: f64 = 0.0;
    for p in (0..m.len()).step_by(stride) {
        for a in 0..D {
            let (mut plus, mut minus) = (m.clone(), m.clone());
            plus.positions[p][a] += h;
            minus.positions[p][a] -= h;
            let fd = -(term.energy(&plus) - term.energy(&minus)) / (2.0 * h);
            worst = worst.max((fd - f[p][a]).abs() / scale);
        }
    }
    assert!(worst < 1e-5, "worst relative force error {worst}");
}

/// F = −∇E on a jiggled ring shrunk below the minimum lumen (so the shape stiffness and the
/// barrier both act), and the forces sum to zero.
#[test]
fn lumen_forces_are_the_energy_gradient_and_sum_to_zero() {
    let mut ring = RingParameters::default().build().unwrap();
    for x in &mut ring.positions {
        *x *= 0.2;
    }
    jiggle(&mut ring, 2e-4, 7);
    let term = LumenSupport::from_rule(&LumenParameters::default(), &ring, 0.5).unwrap();
    let area = term.ring_areas(&ring)[0];
    assert!(area < term.minimum_area && area > 0.25 * term.minimum_area, "area {area}");
    assert_energy_gradient(&term, &ring, 1);
}

/// The same on a jiggled, squeezed 4-ring tube: the planarity term too.
#[test]
fn tube_lumen_forces_are_the_energy_gradient() {
    let mut tube = TubeParameters { rings: 4, ..Default::default() }.build().unwrap();
    for x in &mut tube.positions {
        x[1] *= 0.2;
        x[2] *= 0.2;
    }
    jiggle(&mut tube, 3e-4, 11);
    let term = LumenSupport::from_rule(&LumenParameters::default(), &tube, 0.5).unwrap();
    assert_energy_gradient(&term, &tube, 7);
}

#[test]
fn lumen_support_rejects_channels_and_bad_fields() {
    let channel = peristalsis_lsm::ChannelParameters::default().build().unwrap();
    let r = LumenSupport::from_rule(&LumenParameters::default(), &channel, 0.5);
    assert!(matches!(r, Err(LsmError::Shape { shape: LatticeShape::Channel, .. })), "{r:?}");
    let ring = RingParameters::default().build().unwrap();
    let bad = LumenParameters { minimum_lumen_fraction: 1.0, ..Default::default() };
    let r = LumenSupport::from_rule(&bad, &ring, 0.5);
    assert!(matches!(r, Err(LsmError::Invalid { field: "minimum_lumen_fraction", .. })), "{r:?}");
}

/// The outcome of a squeeze-and-release run of a 30-ring paper tube (rings 10..20 pushed).
struct Recovery {
    /// Smallest ring mean radius under the squeeze, over R.
    min_radius: f64,
    /// Time after release until every ring's mean radius is within 5% of R, s.
    first_within: Option<f64>,
    /// Time after release from which every ring stays within 5% of R up to 2 s, s.
    settled: Option<f64>,
    /// Time after release by which every ring has reached 0.95 R at least once, s.
    reopened: Option<f64>,
}

fn squeeze_and_release(damping_ratio: f64) -> Recovery {
    let mut tube = TubeParameters { rings: 30, ..Default::default() }.build().unwrap();
    // Break the symmetry: a perfect ring under a uniform load cannot show a buckling.
    jiggle(&mut tube, 1e-5, 3);
    let springs = SpringNetwork::hookean(0.5).unwrap();
    let params = LumenParameters { damping_ratio, ..Default::default() };
    let lumen = LumenSupport::from_rule(&params, &tube, 0.5).unwrap();
    let squeeze = Squeeze { first: 10, count: 10, force: 1e-3 };
    let mut verlet = VelocityVerlet::new(VerletParameters::default(), &tube, &springs).unwrap();
    let radius = tube.reference_radius;
    let mut min_radius = f64::INFINITY;
    for _ in 0..500 {
        verlet.advance(&mut tube, &springs, &[&lumen, &squeeze]).unwrap();
        min_radius = min_radius.min((0..30).map(|r| tube.ring_radius(r)).fold(f64::INFINITY, f64::min) / radius);
    }
    verlet.reset();
    let (mut first_within, mut settled) = (None, None);
    let mut ring_reopened = [None; 30];
    for step in 1..=1000 {
        verlet.advance(&mut tube, &springs, &[&lumen]).unwrap();
        let worst = (0..30).map(|r| (tube.ring_radius(r) / radius - 1.0).abs()).fold(0.0, f64::max);
        let t = step as f64 * 2e-3;
        for (r, first) in ring_reopened.iter_mut().enumerate() {
            if tube.ring_radius(r) >= 0.95 * radius {
                first.get_or_insert(t);
            }
        }
        if worst <= 0.05 {
            first_within.get_or_insert(t);
            settled.get_or_insert(t);
        } else {
            settled = None;
        }
    }
    let reopened = ring_reopened.iter().try_fold(0.0, |worst: f64, t| t.map(|t| worst.max(t)));
    Recovery { min_radius, first_within, settled, reopened }
}

/// Rings that reopen, on the membrane alone: the paper's tube (k = 0.5 N/m,
/// 2.5e-4 kg, 25 per ring, dt = 2e-3 s), a 10-ring section pushed inward with the
/// actuator's 1 mN per particle for 1 s, then released. The minimum lumen stops the
/// collapse above r_min/2 (the rule), the signed bending keeps the compressed rings
/// convex, and with the lumen dashpot at critical damping every ring's mean radius is back
/// within 5% of R within 1 s and stays there (the measured depth and time:
/// docs/sealed-wall.md §2, "Measured on the membrane alone"). Without the dashpot every ring
/// reopens as fast but, undamped, the section keeps breathing, never all within 5% at once.
#[test]
fn contracted_section_reopens_within_one_second() {
    let damped = squeeze_and_release(1.0);
    println!(
        "critical lumen dashpot: min radius {:.3} R, first within 5% after {:?} s, settled from {:?} s",
        damped.min_radius, damped.first_within, damped.settled
    );
    assert!(damped.min_radius > 0.5 * 0.25 && damped.min_radius < 0.25, "min radius {}", damped.min_radius);
    let settled = damped.settled.expect("every ring back within 5% of R and staying there");
    assert!(settled <= 1.0, "settled after {settled} s");
    let free = squeeze_and_release(0.0);
    println!(
        "no dashpot: min radius {:.3} R, every ring ≥ 0.95 R after {:?} s, all within 5% after {:?} s",
        free.min_radius, free.reopened, free.first_within
    );
    assert!(free.reopened.expect("every ring reopens") <= 1.0);
}

/// The recovery time behind a moving contraction on the paper's 100-ring tube alone
/// (membrane only, dt = 2e-3 s): the 10-ring section advances at `speed` for 30 rings and is
/// then released; for each ring that left it at least 3 s before the end, the time from leaving until its mean
/// radius is within 5% of R for good; the worst ring's, s.
fn recovery_behind_wave(speed: f64) -> f64 {
    let mut tube = TubeParameters::default().build().unwrap();
    jiggle(&mut tube, 1e-5, 5);
    let springs = SpringNetwork::hookean(0.5).unwrap();
    let lumen = LumenSupport::from_rule(&LumenParameters::default(), &tube, 0.5).unwrap();
    let mut verlet = VelocityVerlet::new(VerletParameters::default(), &tube, &springs).unwrap();
    let (pitch, radius, dt) = (tube.layout.axial_pitch, tube.reference_radius, 2e-3);
    let travel = 30.0 * pitch / speed;
    let steps = ((travel + 3.0) / dt) as usize;
    let mut left_at = [None::<f64>; 100];
    let mut last_bad = [0.0f64; 100];
    for step in 0..steps {
        let t = step as f64 * dt;
        let first = ((speed * t.min(travel) / pitch).floor() as usize) % 100;
        // After its travel the contraction ends (released), so no ring stays next to it.
        let squeeze = Squeeze { first, count: if t < travel { 10 } else { 0 }, force: 1e-3 };
        verlet.advance(&mut tube, &springs, &[&lumen, &squeeze]).unwrap();
        for r in 0..100 {
            if r >= first && r < first + 10 {
                left_at[r] = None;
            } else if r < first && left_at[r].is_none() && r + 11 >= first {
                left_at[r] = Some(t);
            }
            if left_at[r].is_some() && (tube.ring_radius(r) / radius - 1.0).abs() > 0.05 {
                last_bad[r] = t;
            }
        }
    }
    let end = steps as f64 * dt;
    (0..100).filter_map(|r| left_at[r].filter(|&t0| t0 <= end - 3.0).map(|t0| last_bad[r].max(t0) - t0)).fold(0.0, f64::max)
}

/// Rings behind a moving contraction (membrane alone) reopen within 1 s of the section
/// leaving them at 5 and 10 cm/s (the measured times: docs/sealed-wall.md §2, "Measured on
/// the membrane alone"). The ring next to the closed
/// section is held in by the stretched axial springs (≈ 7 mN from a closed neighbour against
/// the hoop's 0.79 mN), so a ring recovers once the section is a few pitches away.
#[test]
fn rings_behind_a_moving_wave_reopen_within_one_second() {
    for speed in [0.05, 0.1] {
        let recovery = recovery_behind_wave(speed);
        println!("wave {speed} m/s: worst ring back within 5% of R for good {recovery:.3} s after the section left it");
        assert!(recovery <= 1.0, "wave {speed}: {recovery} s");
    }
}

/// The same at 1 cm/s, a measurement, not a criterion: on the membrane alone the release
/// transient of undamped lattice modes reaches a ring that had recovered (the times, with
/// and without a 1 s⁻¹ drag: docs/sealed-wall.md §2, "Measured on the membrane alone").
/// Run with `--ignored`.
#[test]
#[ignore = "a measurement (22 s of simulated time); the slow wave's recovery is an open finding"]
fn slow_wave_recovery_is_measured() {
    println!("wave 0.01 m/s: worst ring back within 5% of R for good {:.3} s after the section left it", recovery_behind_wave(0.01));
}
