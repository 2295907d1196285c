//! Particle snapshots as a LAMMPS text dump (one frame), readable by OVITO and VMD.
//!
//! Layout (LAMMPS `dump custom` documentation):
//! ```text
//! ITEM: TIMESTEP
//! <step>
//! ITEM: NUMBER OF ATOMS
//! <n>
//! ITEM: BOX BOUNDS ss ss ss
//! <xlo> <xhi>
//! <ylo> <yhi>
//! <zlo> <zhi>
//! ITEM: ATOMS id type x y z vx vy vz density strain
//! <one line per particle>
//! ```
//! `id` counts from 1; `type` is the particle kind plus one (LAMMPS types start at 1):
//! 1 liquid, 2 SPH boundary, 3 membrane. The box is the bounding box of the finite positions
//! ("ss": shrink-wrapped, not periodic); a flat dimension (z = 0 in 2D) is given a small
//! thickness because viewers reject a degenerate cell.

use std::fmt::Write as _;
use std::path::Path;

use peristalsis_coupling::Snapshot;

use super::vtk::check_snapshot;
use super::{fmt_f64, write_atomic, OutputError};

/// Writes `snapshot` as a one-frame LAMMPS dump with timestep `step` (atomically).
///
/// Errors if the snapshot's arrays differ in length, or on I/O failure.
pub fn write_lammps_dump(path: impl AsRef<Path>, snapshot: &Snapshot, step: u64) -> Result<(), OutputError> {
    let path = path.as_ref();
    check_snapshot(path, snapshot)?;
    let s = snapshot;
    let n = s.positions.len();
    let mut x = String::with_capacity(256 + n * 200);
    let _ = write!(x, "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ss ss ss\n");
    for (lo, hi) in bounding_box(&s.positions) {
        fmt_f64(&mut x, lo);
        x.push(' ');
        fmt_f64(&mut x, hi);
        x.push('\n');
    }
    x.push_str("ITEM: ATOMS id type x y z vx vy vz density strain\n");
    for i in 0..n {
        let _ = write!(x, "{} {}", i + 1, u16::from(s.kinds[i]) + 1);
        for v in s.positions[i].iter().chain(&s.velocities[i]).chain([&s.densities[i], &s.strains[i]]) {
            x.push(' ');
            fmt_f64(&mut x, *v);
        }
        x.push('\n');
    }
    write_atomic(path, x.as_bytes())
}

/// Per-dimension (lo, hi) of the finite positions, flat dimensions thickened.
fn bounding_box(positions: &[[f64; 3]]) -> [(f64, f64); 3] {
    let mut b = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for p in positions.iter().filter(|p| p.iter().all(|c| c.is_finite())) {
        for d in 0..3 {
            b[d].0 = b[d].0.min(p[d]);
            b[d].1 = b[d].1.max(p[d]);
        }
    }
    let largest = b.iter().map(|&(lo, hi)| hi - lo).filter(|s| s.is_finite()).fold(0.0, f64::max);
    let half = if largest > 0.0 { 0.005 * largest } else { 0.5 };
    for (lo, hi) in &mut b {
        if !(*hi - *lo).is_finite() {
            (*lo, *hi) = (-half, half);
        } else if *hi - *lo <= 0.0 {
            let c = *lo;
            (*lo, *hi) = (c - half, c + half);
        }
    }
    b
}
