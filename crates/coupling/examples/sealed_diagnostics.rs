//! Measurements of the sealed wall (docs/sealed-wall.md): one diagnostic per run, named by
//! its first argument; `DIAG_*` environment variables set the case (defaults in brackets).
//!
//! `cargo run --release -p peristalsis-coupling --example sealed_diagnostics -- NAME`
//!
//! - `volume-budget`: the open rings' radii against the volume-conservation estimate, every
//!   250 steps (coarse tube, 48 rings). `DIAG_SPEED` (0.05 m/s), `DIAG_T` (3 s), `DIAG_C0`
//!   (0.5 m/s), `DIAG_OCC` (1: the bounded occlusion, 0: unbounded).
//! - `recovery-worst-ring`: which ring fails the recovery criterion, and when. `DIAG_SPEED`
//!   (0.05), `DIAG_C0` (0.5), `DIAG_OCC` (1; in (0, 1): the occlusion fraction), `DIAG_PAPER`
//!   (set: the paper scene with its bath instead of the coarse tube).
//! - `recovery-table`: the coarse tube's recovery times for every combination of the
//!   comma-separated lists `DIAG_C0` (0.5), `DIAG_OCC` (0), `DIAG_SPEEDS` (0.05).
//! - `paper-recovery`: the paper scene's recovery (bath, 30 pitches, 3 s more); minutes.
//!   `DIAG_C0` (0.5), `DIAG_SPEED` (0.05), `DIAG_OCC` (1), `DIAG_SUBPITCH` (0: whole rings).
//! - `paper-ring-history`: one ring's history behind the wave on the paper scene; minutes.
//!   `DIAG_C0` (0.5), `DIAG_SPEED` (0.01), `DIAG_RING` (10), `DIAG_END` (16 s).
//! - `static-shoulder-occlusion`: the static shoulder against the occlusion depth.
//! - `outside-surface-cost`: the cost of the ray-parity inside test on the sealed paper bath.

#[path = "../tests/sealed_scene.rs"]
mod sealed_scene;

use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters};
use peristalsis_coupling::sealed::{seal, SealOptions};
use peristalsis_coupling::validation_sealed::{luminal_outside_surface, recovery_behind_wave};
use sealed_scene::{coarse, sealed, static_shoulder};

/// The diagnostics by name.
const DIAGNOSTICS: [(&str, fn()); 7] = [
    ("volume-budget", volume_budget),
    ("recovery-worst-ring", recovery_worst_ring),
    ("recovery-table", recovery_table),
    ("paper-recovery", paper_recovery),
    ("paper-ring-history", paper_ring_history),
    ("static-shoulder-occlusion", static_shoulder_occlusion),
    ("outside-surface-cost", outside_surface_cost),
];

fn main() {
    let name = std::env::args().nth(1).unwrap_or_default();
    match DIAGNOSTICS.iter().find(|(n, _)| *n == name) {
        Some((_, run)) => run(),
        None => {
            let names: Vec<&str> = DIAGNOSTICS.iter().map(|(n, _)| *n).collect();
            eprintln!("usage: sealed_diagnostics NAME, one of {} (the DIAG_* variables: the example's header)", names.join(", "));
            std::process::exit(2);
        }
    }
}

/// Diagnostic: the open rings' radii against the volume-conservation estimate.
fn volume_budget() {
    let speed: f64 = std::env::var("DIAG_SPEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0.05);
    let dur: f64 = std::env::var("DIAG_T").ok().and_then(|s| s.parse().ok()).unwrap_or(3.0);
    let mut p = coarse(48);
    p.actuator.wave_speed = speed;
    p.sound_speed = std::env::var("DIAG_C0").ok().and_then(|s| s.parse().ok()).unwrap_or(0.5);
    let occ: f64 = std::env::var("DIAG_OCC").ok().and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let o = SealOptions { bounded_occlusion: occ > 0.0, ..SealOptions::default() };
    let (mut w, _) = seal(tube(&p, Liquid::LumenOnly).unwrap(), &o).unwrap();
    let rings = w.membrane.layout.rings;
    let big_r = w.membrane.reference_radius;
    let sec = w.actuator.section_rings;
    let dt = w.params.time_step;
    let steps = (dur / dt).round() as usize;
    let rho0 = w.fluid.densities.iter().sum::<f64>() / w.fluid.len() as f64;
    println!("R {big_r} rings {rings} section {sec} liquid {} rho0 {rho0}", w.fluid.len());
    for step in 0..steps {
        w.step().unwrap();
        if (step + 1) % 250 == 0 {
            let first = w.actuator.propulsive_ring(&w.membrane);
            let rr: Vec<f64> = (0..rings).map(|r| w.membrane.ring_radius(r) / big_r).collect();
            let in_sec = |r: usize| (r + rings - first) % rings < sec;
            let open: Vec<f64> = (0..rings).filter(|&r| !in_sec(r)).map(|r| rr[r]).collect();
            let mean_open = open.iter().sum::<f64>() / open.len() as f64;
            let deficit: f64 = (0..rings).filter(|&r| in_sec(r)).map(|r| 1.0 - rr[r] * rr[r]).sum();
            let pred = (rings as f64 / (rings as f64 - deficit)).sqrt();
            let area_all: f64 = rr.iter().map(|x| x * x).sum::<f64>() / rings as f64;
            let rho = w.fluid.densities.iter().sum::<f64>() / w.fluid.len() as f64;
            // Profile from the section's rear going backwards (behind) ... to its front (ahead).
            let prof: Vec<String> = (0..rings).map(|k| format!("{:.2}", rr[(first + sec + k) % rings])).collect();
            println!(
                "t {:.2} open mean {mean_open:.3} min {:.3} max {:.3} pred {pred:.3} area/πR² {area_all:.3} rho/rho0 {:.4}",
                (step + 1) as f64 * dt,
                open.iter().cloned().fold(f64::INFINITY, f64::min),
                open.iter().cloned().fold(0.0, f64::max),
                rho / rho0
            );
            println!("   ahead→…→behind: {}", prof.join(" "));
        }
    }
}

/// Diagnostic: which ring fails the recovery criterion, and when.
fn recovery_worst_ring() {
    let speed: f64 = std::env::var("DIAG_SPEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0.05);
    let paper = std::env::var("DIAG_PAPER").is_ok();
    let mut p = if paper { SceneParameters::default() } else { coarse(48) };
    p.actuator.wave_speed = speed;
    p.sound_speed = std::env::var("DIAG_C0").ok().and_then(|s| s.parse().ok()).unwrap_or(0.5);
    let occ: f64 = std::env::var("DIAG_OCC").ok().and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let o =
        SealOptions { bounded_occlusion: occ > 0.0, occlusion_fraction: (occ > 0.0 && occ < 1.0).then_some(occ), ..SealOptions::default() };
    let (mut w, _) = seal(tube(&p, if paper { Liquid::Bath } else { Liquid::LumenOnly }).unwrap(), &o).unwrap();
    let rings = w.membrane.layout.rings;
    let (pitch, big_r, dt) = (w.membrane.layout.axial_pitch, w.membrane.reference_radius, w.params.time_step);
    let sec = w.actuator.section_rings;
    let travel = if paper { 30.0 } else { 20.0 } * pitch / speed;
    let steps = ((travel + 2.0) / dt).round() as usize;
    let mut in_s = vec![false; rings];
    let mut left = vec![None::<f64>; rings];
    let mut bad: Vec<Vec<(f64, f64, usize)>> = vec![Vec::new(); rings];
    for step in 0..steps {
        let t = step as f64 * dt;
        w.actuator.enabled = t < travel;
        w.step().unwrap();
        let first = w.actuator.propulsive_ring(&w.membrane);
        for r in 0..rings {
            let now = w.actuator.enabled && (r + rings - first) % rings < sec;
            if now {
                left[r] = None;
                bad[r].clear();
            } else if in_s[r] && w.actuator.enabled {
                left[r] = Some(t);
            }
            in_s[r] = now;
            let x = w.membrane.ring_radius(r) / big_r;
            if left[r].is_some() && w.actuator.enabled && (x - 1.0).abs() > 0.05 {
                bad[r].push((t - left[r].unwrap(), x, (first + rings - r) % rings));
            }
        }
    }
    println!("travel {travel:.2} s");
    for r in 0..rings {
        if let (Some(t0), Some(last)) = (left[r], bad[r].last()) {
            if t0 <= travel - 1.0 && last.0 > 0.8 {
                // print the bad samples after 0.8 s, thinned
                let late: Vec<String> =
                    bad[r].iter().filter(|b| b.0 > 0.8).step_by(100).map(|b| format!("{:.2}:{:.3}@{}", b.0, b.1, b.2)).collect();
                println!("ring {r} left {t0:.2}: {}", late.join(" "));
            }
        }
    }
}

/// Diagnostic: the recovery times for DIAG_OCC × DIAG_SPEEDS.
fn recovery_table() {
    let list = |k: &str, d: &str| -> Vec<f64> { std::env::var(k).unwrap_or(d.into()).split(',').map(|s| s.parse().unwrap()).collect() };
    for c0 in list("DIAG_C0", "0.5") {
        for occ in list("DIAG_OCC", "0") {
            for v in list("DIAG_SPEEDS", "0.05") {
                let o = SealOptions {
                    bounded_occlusion: occ > 0.0,
                    occlusion_fraction: (occ > 0.0 && occ < 1.0).then_some(occ),
                    ..SealOptions::default()
                };
                let p = SceneParameters { sound_speed: c0, ..coarse(48) };
                let r = recovery_behind_wave(&p, Liquid::LumenOnly, v, 20, 2.0, &o).unwrap();
                println!("c0 {c0} occ {occ} v {v}: {r:?}");
            }
        }
    }
}

/// Diagnostic: the paper scene's recovery (bath, 30 pitches, 3 s more);
/// `DIAG_C0`, `DIAG_SPEED`, `DIAG_OCC` (1 = the rule, 0 = unbounded), `DIAG_SUBPITCH`
/// (0 = whole rings).
fn paper_recovery() {
    let c0: f64 = std::env::var("DIAG_C0").ok().and_then(|s| s.parse().ok()).unwrap_or(0.5);
    let v: f64 = std::env::var("DIAG_SPEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0.05);
    let occ: f64 = std::env::var("DIAG_OCC").ok().and_then(|s| s.parse().ok()).unwrap_or(1.0);
    // DIAG_SUBPITCH=0: whole rings (the sub-pitch section is the sealed default).
    let sub_pitch = std::env::var("DIAG_SUBPITCH").map_or(true, |s| s != "0");
    let o = SealOptions {
        bounded_occlusion: occ > 0.0,
        occlusion_fraction: (occ > 0.0 && occ < 1.0).then_some(occ),
        sub_pitch,
        ..SealOptions::default()
    };
    let p = SceneParameters { sound_speed: c0, ..SceneParameters::default() };
    let clock = std::time::Instant::now();
    let r = recovery_behind_wave(&p, Liquid::Bath, v, 30, 3.0, &o).unwrap();
    println!("paper c0 {c0} v {v} occ {occ} sub-pitch {sub_pitch}: {r:?} ({:.0} s wall)", clock.elapsed().as_secs_f64());
}

/// Diagnostic: one ring's history behind the wave on the paper scene (bath,
/// sealed defaults): every 0.02 s the rings the section's rear is past it, r̄/R and the
/// transmural pressure. DIAG_C0, DIAG_SPEED, DIAG_RING, DIAG_END (s).
fn paper_ring_history() {
    use peristalsis_coupling::validation_sealed::transmural_pressure;
    let env = |k: &str, d: f64| std::env::var(k).ok().and_then(|s| s.parse().ok()).unwrap_or(d);
    let (c0, v, ring, end) = (env("DIAG_C0", 0.5), env("DIAG_SPEED", 0.01), env("DIAG_RING", 10.0) as usize, env("DIAG_END", 16.0));
    let mut p = SceneParameters { sound_speed: c0, ..SceneParameters::default() };
    p.actuator.wave_speed = v;
    let (mut w, _) = sealed(&p, Liquid::Bath);
    let (rings, radius, dt) = (w.membrane.layout.rings, w.membrane.reference_radius, w.params.time_step);
    let every = (0.02 / dt).round() as usize;
    for step in 0..(end / dt).round() as usize {
        w.step().unwrap();
        if step % every == 0 {
            let first = w.actuator.propulsive_ring(&w.membrane);
            let behind = (first + rings - ring) % rings;
            if behind < rings / 2 {
                println!(
                    "t {:.2} behind {behind} r/R {:.4} neighbour r/R {:.4} dp {:?}",
                    w.time(),
                    w.membrane.ring_radius(ring) / radius,
                    w.membrane.ring_radius(ring + 1) / radius,
                    transmural_pressure(&w, ring)
                );
            }
        }
    }
}

/// Diagnostic: the static shoulder against the occlusion depth.
fn static_shoulder_occlusion() {
    for occ in [0.3757, 0.45, 0.5, 0.55, 0.6] {
        let (p, _) = static_shoulder(Some(occ));
        println!("r_occ {occ} R: |r/R - 1| behind the rear {:.4?}", &p[..5]);
    }
}

/// Diagnostic: the cost of the ray-parity inside test on the sealed paper bath.
fn outside_surface_cost() {
    let (w, _) = sealed(&SceneParameters::default(), Liquid::Bath);
    let clock = std::time::Instant::now();
    let n = luminal_outside_surface(&w);
    println!(
        "paper bath: {n} outside, {:.3} s, {} luminal, {} elements",
        clock.elapsed().as_secs_f64(),
        w.luminal_count(),
        w.wall_surface().unwrap().len()
    );
}
