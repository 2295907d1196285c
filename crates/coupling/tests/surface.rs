//! The sealed wall's components: the tube's triangulation, the surface contact's
//! momentum balance and its grid against brute force, a particle shot at the wall, and the
//! swept crossing check.

use peristalsis_core::{ForceTerm, Vector};
use peristalsis_coupling::surface::geometry::closest_point;
use peristalsis_coupling::surface::{
    swept_crossings, CrossingGuard, SurfaceContact, SurfaceContactParameters, SurfaceState, WallForceLaw, WallSurface,
};
use peristalsis_lsm::{ChannelParameters, Membrane, RingParameters, TubeParameters};
use std::f64::consts::PI;

const MASS: f64 = 2.48e-4;

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn tube(rings: usize) -> Membrane<3> {
    TubeParameters { rings, ..Default::default() }.build().unwrap()
}

fn contact() -> SurfaceContact {
    SurfaceContact::new(WallForceLaw::from_rule(&SurfaceContactParameters::default(), MASS).unwrap())
}

fn state<'a, const D: usize>(liquid: &'a [Vector<D>], masses: &'a [f64], m: &'a Membrane<D>, s: &'a WallSurface<D>) -> SurfaceState<'a, D> {
    SurfaceState {
        liquid_positions: liquid,
        liquid_masses: masses,
        membrane_positions: &m.positions,
        membrane_masses: &m.masses,
        surface: s,
        domain: &m.domain,
    }
}

/// The paper tube: 2 triangles per cell, 5000 in all; total area n·2R sin(π/n)·L (the polygon
/// factor sin(π/n)/(π/n) = 0.99737 of 2πRL, exact for the flat rectangular cells); every
/// normal points away from the axis. The 2D ring and channel: outward segments, total length.
#[test]
fn triangulation_covers_the_tube_with_outward_normals() {
    let m = tube(100);
    let s = WallSurface::from_membrane(&m).unwrap();
    assert_eq!(s.len(), 5000);
    let (r, n, l) = (0.025, 25.0, 100.0 * 2.0 * PI * 0.025 / 25.0);
    let expected = n * 2.0 * r * (PI / n).sin() * l;
    let area = s.total_measure(&m.positions, &m.domain);
    assert!((area / expected - 1.0).abs() < 1e-12, "area {area} vs {expected} (2πRL = {})", 2.0 * PI * r * l);
    for e in 0..s.len() {
        let c = s.corners(e, &m.positions, &m.domain);
        let centre = (c[0] + c[1] + c[2]) / 3.0;
        let radial = m.axis.radial_vector(&centre);
        assert!(s.scaled_normal(e, &m.positions, &m.domain).normalize().dot(&radial.normalize()) > 0.99, "element {e}");
    }
    let ring = RingParameters::default().build().unwrap();
    let s = WallSurface::from_membrane(&ring).unwrap();
    for e in 0..s.len() {
        let c = s.corners(e, &ring.positions, &ring.domain);
        assert!(s.scaled_normal(e, &ring.positions, &ring.domain).dot(&((c[0] + c[1]) * 0.5)) > 0.0);
    }
    let channel = ChannelParameters::default().build().unwrap();
    let s = WallSurface::from_membrane(&channel).unwrap();
    assert_eq!(s.len(), 200);
    assert!((s.total_measure(&channel.positions, &channel.domain) / (2.0 * 100.0 * 2.0 * PI * 0.025 / 25.0) - 1.0).abs() < 1e-12);
    for e in 0..s.len() {
        let c = s.corners(e, &channel.positions, &channel.domain);
        assert!(s.scaled_normal(e, &channel.positions, &channel.domain)[1] * c[0][1] > 0.0, "channel element {e}");
    }
}

/// Liquid particles scattered around a jiggled tube, each within the range of the wall on
/// either side: the forces on liquid and membrane sum to zero to round-off, and the grid
/// finds for every particle the nearest element a brute-force search over all 1500 finds
/// (across the periodic end too).
#[test]
fn momentum_is_conserved_and_the_grid_matches_brute_force() {
    let mut m = tube(30);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for x in &mut m.positions {
        for a in 0..3 {
            x[a] += 1e-3 * (rng.next() - 0.5);
        }
    }
    m.wrap_positions();
    let s = WallSurface::from_membrane(&m).unwrap();
    let length = m.domain.lengths()[0];
    let liquid: Vec<Vector<3>> = (0..3000)
        .map(|_| {
            let (t, x) = (2.0 * PI * rng.next(), m.domain.lower[0] + length * rng.next());
            let r = 0.025 + 0.008 * (rng.next() - 0.5);
            Vector::<3>::new(x, r * t.cos(), r * t.sin())
        })
        .collect();
    let masses: Vec<f64> = (0..liquid.len()).map(|_| MASS * (0.5 + rng.next())).collect();
    let st = state(&liquid, &masses, &m, &s);
    let term = contact();
    let mut acc = vec![Vector::<3>::zeros(); liquid.len() + m.len()];
    term.add_accelerations(&st, &mut acc);
    let all_masses: Vec<f64> = masses.iter().chain(&m.masses).copied().collect();
    let total: Vector<3> = acc.iter().zip(&all_masses).map(|(a, mass)| a * *mass).sum();
    let scale: f64 = acc.iter().zip(&all_masses).map(|(a, mass)| (a * *mass).norm()).sum();
    let hits = term.hits(&st);
    println!(
        "surface contact: {} hits, |Σ F| = {:.3e} N of Σ|F| = {:.3e} N ({:.2e})",
        hits.len(),
        total.norm(),
        scale,
        total.norm() / scale
    );
    assert!(hits.len() > 500);
    assert!(total.norm() <= 1e-14 * scale, "momentum error {:e} of {:e}", total.norm(), scale);
    for h in &hits {
        let brute = (0..s.len())
            .map(|e| {
                let c = s.corners(e, &m.positions, &m.domain);
                let p = c[0] + m.domain.minimum_image(liquid[h.particle] - c[0]);
                (p - closest_point(&p, &c).point).norm()
            })
            .fold(f64::INFINITY, f64::min);
        assert!((brute - h.distance).abs() < 1e-15, "particle {}: grid {} brute {}", h.particle, h.distance, brute);
    }
    let in_range = (0..liquid.len())
        .filter(|&i| {
            (0..s.len()).any(|e| {
                let c = s.corners(e, &m.positions, &m.domain);
                let p = c[0] + m.domain.minimum_image(liquid[i] - c[0]);
                (p - closest_point(&p, &c).point).norm() < term.law.range
            })
        })
        .count();
    assert_eq!(in_range, hits.len(), "the grid missed particles in range");
}

/// Integrates one particle (velocity Verlet, dt a twentieth of the law's time-step limit at
/// that speed, at most 1e-5 s) shot from the axis at the wall of a
/// rigid tube, aimed at a face, an edge and a vertex, at v_ref, at √10·v_ref (kinetic energy
/// equal to the barrier) and at 10·v_ref (100x the reference energy): it never reaches the
/// surface, the swept check sees no crossing, and it comes back.
#[test]
fn a_particle_shot_at_the_wall_does_not_cross() {
    let m = tube(6);
    let s = WallSurface::from_membrane(&m).unwrap();
    let term = contact();
    let p = SurfaceContactParameters::default();
    let pitch = 2.0 * PI * 0.025 / 25.0;
    for (aim, x_aim, theta) in [("face", 2.3 * pitch, 0.3), ("edge", 2.5 * pitch, 0.5), ("vertex", 3.0 * pitch, 0.0)] {
        let direction = Vector::<3>::new(0.0, (theta * 2.0 * PI / 25.0).cos(), (theta * 2.0 * PI / 25.0).sin());
        for speed in [p.reference_speed, 10f64.sqrt() * p.reference_speed, 10.0 * p.reference_speed] {
            let dt = (term.law.time_step_limit(MASS, speed) / 20.0).min(1e-5);
            let mut x = Vector::<3>::new(x_aim, 0.0, 0.0) + direction * 0.02;
            let mut v = direction * speed;
            let masses = [MASS];
            let accel = |x: &Vector<3>| {
                let liquid = [*x];
                let mut a = vec![Vector::<3>::zeros(); 1 + m.len()];
                term.add_accelerations(&state(&liquid, &masses, &m, &s), &mut a);
                a[0]
            };
            let mut a = accel(&x);
            let mut closest: f64 = f64::INFINITY;
            for _ in 0..((0.02 / speed) * 3.0 / dt) as usize {
                let x0 = x;
                v += a * (0.5 * dt);
                x += v * dt;
                let crossings = swept_crossings(&s, &m.domain, &[x0], &[x], &m.positions, &m.positions);
                assert!(crossings.is_empty(), "{aim} at {speed} m/s crossed: {crossings:?}");
                a = accel(&x);
                v += a * (0.5 * dt);
                closest = closest.min(0.025 - m.axis.distance(&x));
                if v.dot(&direction) < 0.0 && m.axis.distance(&x) < 0.02 {
                    break;
                }
            }
            println!(
                "{aim}, {speed:.3} m/s: closest approach to r = R {closest:.3e} m (range {:.3e}), dt {dt:.2e} s (limit {:.2e} s)",
                p.range,
                term.law.time_step_limit(MASS, speed)
            );
            assert!(closest > 0.0, "{aim} at {speed}: reached the wall");
            assert!(v.dot(&direction) < 0.0, "{aim} at {speed}: not reflected");
        }
    }
}

/// A particle driven through a triangle in one step is reported (with the right element and
/// a crossing time), one sliding past 1 µm above the surface is not, nor one that crosses the
/// plane of a triangle outside it; the sealed guard names the particle, element and step.
#[test]
fn swept_check_reports_a_crossing_and_not_a_graze() {
    let m = tube(6);
    let s = WallSurface::from_membrane(&m).unwrap();
    let pitch = 2.0 * PI * 0.025 / 25.0;
    let theta = 0.3 * 2.0 * PI / 25.0;
    let radial = Vector::<3>::new(0.0, theta.cos(), theta.sin());
    let x0 = Vector::<3>::new(2.3 * pitch, 0.0, 0.0) + radial * 0.0245;
    let x1 = x0 + radial * 0.001;
    let crossings = swept_crossings(&s, &m.domain, &[x0, x0], &[x1, x0], &m.positions, &m.positions);
    assert_eq!(crossings.len(), 1, "{crossings:?}");
    let c = crossings[0];
    assert_eq!(c.particle, 0);
    // The cell of ring 2, slot 0: its first triangle [a, b, c] holds (2.3 pitch, 0.3 slot).
    assert_eq!(s.elements[c.element], [50, 51, 75]);
    assert!(c.time_fraction > 0.0 && c.time_fraction < 1.0);
    // A graze: parallel to the wall, 1 µm inside, along the axis over several cells.
    let inside = Vector::<3>::new(0.5 * pitch, 0.0, 0.0) + radial * (0.025 * (PI / 25.0).cos() - 1e-6);
    let graze = swept_crossings(&s, &m.domain, &[inside], &[inside + Vector::<3>::new(3.0 * pitch, 0.0, 0.0)], &m.positions, &m.positions);
    assert!(graze.is_empty(), "{graze:?}");
    // A moving wall sweeping over a resting particle is a crossing too.
    let moved: Vec<Vector<3>> = m.positions.iter().map(|x| x - m.axis.radial_vector(x) * 0.05).collect();
    let p = Vector::<3>::new(2.3 * pitch, 0.0, 0.0) + radial * 0.0245;
    assert_eq!(swept_crossings(&s, &m.domain, &[p], &[p], &m.positions, &moved).len(), 1);
    let guard = CrossingGuard { sealed: true };
    let err = guard.check(&crossings, &s, 17).unwrap_err();
    assert_eq!((err.step, err.particle, err.element, err.corners.clone()), (17, 0, c.element, vec![50, 51, 75]));
    assert!(err.to_string().contains("liquid particle 0 crossed surface element"));
    assert_eq!(CrossingGuard::default().check(&crossings, &s, 17), Ok(1));
}

/// 2D: the channel's walls as segments hold a particle shot at them (the same law).
#[test]
fn channel_wall_segments_hold() {
    let m = ChannelParameters::default().build().unwrap();
    let s = WallSurface::from_membrane(&m).unwrap();
    let term = contact();
    let (dt, masses) = (1e-6, [MASS]);
    let mut x = Vector::<2>::new(0.1, 0.02);
    let mut v = Vector::<2>::new(0.1, 4.0);
    for _ in 0..4000 {
        let x0 = x;
        let liquid = [x];
        let mut a = vec![Vector::<2>::zeros(); 1 + m.len()];
        term.add_accelerations(&state(&liquid, &masses, &m, &s), &mut a);
        v += a[0] * dt;
        x += v * dt;
        assert!(swept_crossings(&s, &m.domain, &[x0], &[x], &m.positions, &m.positions).is_empty());
    }
    assert!(x[1] < 0.025 && v[1] < 0.0, "reflected below the upper wall: {x:?} {v:?}");
}
