//! Particle snapshots as VTK XML PolyData (`.vtp`, ASCII) and ParaView collections (`.pvd`).
//!
//! Each particle is a point with a vertex cell (so ParaView draws it without a glyph filter) and
//! the point arrays `kind` (UInt8: 0 liquid, 1 SPH boundary, 2 membrane), `velocity` (m/s, 3
//! components), `density` (kg/m³) and `strain` (radial strain of membrane particles). The
//! simulated time is stored as the field array `TimeValue`, which ParaView reads as the time of
//! a lone file. Format: "VTK File Formats", VTK User's Guide, section "XML File Formats".

use std::fmt::Write as _;
use std::path::Path;

use peristalsis_coupling::Snapshot;

use super::{fmt_f64, write_atomic, OutputError};

/// Checks that every per-particle array of `snapshot` has one entry per position.
pub(crate) fn check_snapshot(path: &Path, s: &Snapshot) -> Result<(), OutputError> {
    let n = s.positions.len();
    let lens =
        [("velocities", s.velocities.len()), ("kinds", s.kinds.len()), ("densities", s.densities.len()), ("strains", s.strains.len())];
    for (field, len) in lens {
        if len != n {
            return Err(OutputError::invalid(path, format!("snapshot field `{field}` has {len} entries, `positions` has {n}")));
        }
    }
    Ok(())
}

/// Writes `snapshot` as an ASCII VTK XML PolyData file (atomically).
///
/// Errors if the snapshot's arrays differ in length, or on I/O failure.
pub fn write_vtp(path: impl AsRef<Path>, snapshot: &Snapshot) -> Result<(), OutputError> {
    let path = path.as_ref();
    check_snapshot(path, snapshot)?;
    write_atomic(path, vtp_string(snapshot).as_bytes())
}

/// The `.vtp` document of a (consistent) snapshot.
fn vtp_string(s: &Snapshot) -> String {
    let n = s.positions.len();
    // About 25 characters per number, 10 numbers per particle.
    let mut x = String::with_capacity(256 + n * 260);
    x.push_str("<?xml version=\"1.0\"?>\n");
    x.push_str("<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
    x.push_str("<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">\n");
    fmt_f64(&mut x, s.time);
    x.push_str("\n</DataArray>\n</FieldData>\n");
    let _ =
        writeln!(x, "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");

    x.push_str("<Points>\n");
    vec3_array(&mut x, "Points", &s.positions);
    x.push_str("</Points>\n");

    x.push_str("<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    int_lines(&mut x, 0..n);
    x.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    int_lines(&mut x, 1..=n);
    x.push_str("</DataArray>\n</Verts>\n");

    x.push_str("<PointData Scalars=\"density\" Vectors=\"velocity\">\n");
    x.push_str("<DataArray type=\"UInt8\" Name=\"kind\" format=\"ascii\">\n");
    int_lines(&mut x, s.kinds.iter().map(|&k| k as usize));
    x.push_str("</DataArray>\n");
    vec3_array(&mut x, "velocity", &s.velocities);
    scalar_array(&mut x, "density", &s.densities);
    scalar_array(&mut x, "strain", &s.strains);
    x.push_str("</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    x
}

fn vec3_array(x: &mut String, name: &str, v: &[[f64; 3]]) {
    let _ = writeln!(x, "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">");
    for p in v {
        fmt_f64(x, p[0]);
        x.push(' ');
        fmt_f64(x, p[1]);
        x.push(' ');
        fmt_f64(x, p[2]);
        x.push('\n');
    }
    x.push_str("</DataArray>\n");
}

fn scalar_array(x: &mut String, name: &str, v: &[f64]) {
    let _ = writeln!(x, "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">");
    for (i, &a) in v.iter().enumerate() {
        fmt_f64(x, a);
        x.push(if i % 8 == 7 { '\n' } else { ' ' });
    }
    if v.len() % 8 != 0 {
        x.push('\n');
    }
    x.push_str("</DataArray>\n");
}

/// Integers, sixteen to a line (ParaView does not care; a text editor does).
fn int_lines(x: &mut String, values: impl Iterator<Item = usize>) {
    let mut count = 0usize;
    for v in values {
        let _ = write!(x, "{v}");
        count += 1;
        x.push(if count % 16 == 0 { '\n' } else { ' ' });
    }
    if count % 16 != 0 {
        x.push('\n');
    }
}

/// Writes a ParaView collection (`.pvd`) listing `(time, file)` pairs, so a series of snapshots
/// opens as one time-dependent data set. File names are written as given; ParaView resolves
/// relative ones against the `.pvd`'s directory, so pass names relative to it.
///
/// Errors if a time is not finite or a file name is not valid UTF-8, or on I/O failure.
pub fn write_pvd<P: AsRef<Path>>(path: impl AsRef<Path>, entries: &[(f64, P)]) -> Result<(), OutputError> {
    let path = path.as_ref();
    let mut x =
        String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n");
    for (i, (t, file)) in entries.iter().enumerate() {
        if !t.is_finite() {
            return Err(OutputError::invalid(path, format!("entry {i}: time {t} is not finite")));
        }
        let file = file.as_ref();
        let name = file.to_str().ok_or_else(|| OutputError::invalid(path, format!("entry {i}: file name {file:?} is not UTF-8")))?;
        x.push_str("<DataSet timestep=\"");
        fmt_f64(&mut x, *t);
        x.push_str("\" group=\"\" part=\"0\" file=\"");
        xml_escape_into(&mut x, &name.replace('\\', "/"));
        x.push_str("\"/>\n");
    }
    x.push_str("</Collection>\n</VTKFile>\n");
    write_atomic(path, x.as_bytes())
}

fn xml_escape_into(x: &mut String, s: &str) {
    for c in s.chars() {
        match c {
            '&' => x.push_str("&amp;"),
            '<' => x.push_str("&lt;"),
            '>' => x.push_str("&gt;"),
            '"' => x.push_str("&quot;"),
            '\'' => x.push_str("&apos;"),
            c => x.push(c),
        }
    }
}
