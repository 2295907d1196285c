//! Output writers: atomic writes, CSV time series, charts, particle snapshots.

use std::fs;
use std::path::Path;

use peristalsis_coupling::{Snapshot, SnapshotKind};
use peristalsis_scenarios::output::{
    self, lammps::write_lammps_dump, plot, read_csv, vtk, write_atomic, Chart, OutputError, Series, TimeSeriesWriter,
};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// Names of the files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn snapshot(n: usize) -> Snapshot {
    Snapshot {
        time: 0.25,
        positions: (0..n).map(|i| [i as f64 * 1e-3, 2e-3 * (i % 3) as f64, 0.0]).collect(),
        velocities: (0..n).map(|i| [1e-4 * i as f64, -2.5e-5, 0.0]).collect(),
        kinds: (0..n).map(|i| [SnapshotKind::Liquid, SnapshotKind::Boundary, SnapshotKind::Membrane][i % 3]).collect(),
        densities: (0..n).map(|i| if i % 3 == 2 { 0.0 } else { 1000.0 + i as f64 }).collect(),
        strains: (0..n).map(|i| if i % 3 == 2 { 0.01 * i as f64 } else { 0.0 }).collect(),
    }
}

#[test]
fn atomic_write_replaces_content_and_leaves_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.txt");
    write_atomic(&path, b"first version, longer").unwrap();
    write_atomic(&path, b"second").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"second");
    assert_eq!(listing(dir.path()), ["a.txt"]);
}

#[test]
fn atomic_write_into_missing_directory_is_an_error_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing").join("a.txt");
    let err = write_atomic(&path, b"x").unwrap_err();
    assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("missing"), "{err}");
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn time_series_round_trips_through_read_csv() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.csv");
    let columns = ["t", "v_wave", "flux"];
    let rows = vec![
        vec![0.0, 1.5e-3, -2.0],
        vec![0.1, 1.0 / 3.0, 1e-300],
        vec![0.2, f64::MAX, f64::MIN_POSITIVE],
        vec![0.30000000000000004, 123456789.125, -0.0],
    ];
    let mut w = TimeSeriesWriter::create(&path, &columns).unwrap();
    for r in &rows {
        w.push_row(r).unwrap();
    }
    assert_eq!(w.rows(), rows.len());
    assert_eq!(w.finish().unwrap(), path);
    let (header, back) = read_csv(&path).unwrap();
    assert_eq!(header, columns);
    // Exact equality: the writer promises shortest round-trip formatting.
    assert_eq!(back, rows);
    assert_eq!(listing(dir.path()), ["series.csv"]);
}

#[test]
fn time_series_writes_non_finite_values_as_nan_and_inf() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nf.csv");
    let mut w = TimeSeriesWriter::create(&path, &["a", "b", "c"]).unwrap();
    w.push_row(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]).unwrap();
    w.finish().unwrap();
    let text = fs::read_to_string(&path).unwrap();
    assert_eq!(text, "a,b,c\nnan,inf,-inf\n");
    let (_, rows) = read_csv(&path).unwrap();
    assert!(rows[0][0].is_nan());
    assert_eq!(rows[0][1], f64::INFINITY);
    assert_eq!(rows[0][2], f64::NEG_INFINITY);
}

#[test]
fn time_series_dropped_without_finish_leaves_nothing_under_the_final_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    {
        let mut w = TimeSeriesWriter::create(&path, &["t"]).unwrap();
        w.push_row(&[1.0]).unwrap();
    }
    assert!(!path.exists());
    // The rows so far survive in the `.partial` file for inspection.
    let partial = dir.path().join("run.csv.partial");
    assert_eq!(fs::read_to_string(partial).unwrap(), "t\n1\n");
}

#[test]
fn time_series_rejects_a_row_of_the_wrong_length() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.csv");
    let mut w = TimeSeriesWriter::create(&path, &["t", "x"]).unwrap();
    w.push_row(&[0.0, 1.0]).unwrap();
    let err = w.push_row(&[1.0]).unwrap_err();
    assert!(matches!(err, OutputError::RowLength { row: 1, got: 1, expected: 2, .. }), "{err:?}");
    assert!(err.to_string().contains("bad.csv"), "{err}");
    // The bad row wrote nothing.
    w.push_row(&[2.0, 3.0]).unwrap();
    w.finish().unwrap();
    assert_eq!(read_csv(&path).unwrap().1, [vec![0.0, 1.0], vec![2.0, 3.0]]);
}

#[test]
fn time_series_rejects_bad_column_names() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("h.csv");
    let empty: [&str; 0] = [];
    assert!(matches!(TimeSeriesWriter::create(&path, &empty), Err(OutputError::Invalid { .. })));
    assert!(matches!(TimeSeriesWriter::create(&path, &["t", "a,b"]), Err(OutputError::Invalid { .. })));
    assert!(matches!(TimeSeriesWriter::create(&path, &["t", ""]), Err(OutputError::Invalid { .. })));
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn read_csv_reports_the_line_of_a_bad_value() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.csv");
    fs::write(&path, "t,x\n0,1\n1,oops\n").unwrap();
    let err = read_csv(&path).unwrap_err();
    assert!(matches!(err, OutputError::Parse { line: 3, .. }), "{err:?}");
    fs::write(&path, "t,x\n0,1,2\n").unwrap();
    assert!(matches!(read_csv(&path), Err(OutputError::Parse { line: 2, .. })));
    fs::write(&path, "").unwrap();
    assert!(matches!(read_csv(&path), Err(OutputError::Parse { .. })));
}

fn assert_png_and_svg(files: &[std::path::PathBuf], stem: &Path) {
    assert_eq!(files.len(), 2);
    assert_eq!(files[0], stem.with_extension("png"));
    assert_eq!(files[1], stem.with_extension("svg"));
    let png = fs::read(&files[0]).unwrap();
    assert!(png.len() > 1000, "PNG of {} bytes", png.len());
    assert_eq!(png[..8], PNG_SIGNATURE);
    let svg = fs::read_to_string(&files[1]).unwrap();
    assert!(svg.contains("<svg"), "{}", &svg[..svg.len().min(200)]);
    assert!(svg.trim_end().ends_with("</svg>"));
}

#[test]
fn line_chart_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("wave");
    let chart = Chart::new("Wave speed", "t (s)", "v (mm/s)")
        .with_series(Series::line("model", (0..50).map(|i| (i as f64 * 0.1, (i as f64 * 0.2).sin())).collect()))
        .with_series(Series::points("measured", vec![(0.5, 0.3), (1.5, -0.2), (f64::NAN, 1.0), (2.0, f64::INFINITY)]))
        .with_reference_line("paper", 0.5);
    let files = plot::line_chart(&stem, &chart).unwrap();
    assert_png_and_svg(&files, &stem);
    assert!(fs::read_to_string(&files[1]).unwrap().contains("Wave speed"));
    assert_eq!(listing(dir.path()), ["wave.png", "wave.svg"]);
}

#[test]
fn line_chart_handles_empty_single_point_constant_and_nan_series() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("none", Chart::new("no series", "x", "y")),
        ("empty", Chart::new("empty", "x", "y").with_series(Series::line("empty", vec![]))),
        ("single", Chart::new("single", "x", "y").with_series(Series::line("one", vec![(1.0, 2.0)]))),
        ("single_points", Chart::new("", "x", "y").with_series(Series::points("", vec![(0.0, 0.0)]))),
        ("constant", Chart::new("c", "x", "y").with_series(Series::line("c", vec![(0.0, 3.0), (1.0, 3.0), (2.0, 3.0)]))),
        ("all_nan", Chart::new("nan", "x", "y").with_series(Series::line("nan", vec![(f64::NAN, f64::NAN), (1.0, f64::NAN)]))),
        (
            "gaps",
            Chart::new("gaps", "x", "y").with_series(Series::line(
                "g",
                vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 1.0), (f64::INFINITY, 0.0), (4.0, 0.0)],
            )),
        ),
        ("tiny", Chart::new("SI units", "x (m)", "v (m/s)").with_series(Series::line("v", vec![(0.0, 1e-7), (1e-6, 3e-7)]))),
        (
            "clipped",
            Chart::new("clipped", "x", "y")
                .with_series(Series::line("l", vec![(-1.0, 0.5), (0.5, 0.9), (0.8, 2.0), (0.9, 0.2), (2.0, -1.0)]))
                .with_series(Series::points("p", vec![(0.5, 0.5), (9.0, 9.0)]))
                .with_reference_line("off-chart", 100.0)
                .with_x_range(0.0, 1.0)
                .with_y_range(0.0, 1.0),
        ),
        ("degenerate_range", Chart::new("r", "x", "y").with_x_range(2.0, 2.0)),
    ];
    for (name, chart) in cases {
        let stem = dir.path().join(name);
        let files = plot::line_chart(&stem, &chart).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_png_and_svg(&files, &stem);
    }
    // Only finished images, no temporary files.
    assert!(listing(dir.path()).iter().all(|f| !f.starts_with('.')), "{:?}", listing(dir.path()));
}

#[test]
fn line_chart_rejects_a_bad_axis_range() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("bad");
    let reversed = Chart::new("", "x", "y").with_y_range(1.0, 0.0);
    assert!(matches!(plot::line_chart(&stem, &reversed), Err(OutputError::Invalid { .. })));
    let nan = Chart::new("", "x", "y").with_x_range(f64::NAN, 1.0);
    assert!(matches!(plot::line_chart(&stem, &nan), Err(OutputError::Invalid { .. })));
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn multi_panel_draws_three_panels_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("fig2");
    let panel =
        |t: &str, k: f64| Chart::new(t, "t (s)", "y").with_series(Series::line("s", (0..20).map(|i| (i as f64, k * i as f64)).collect()));
    let charts = [panel("(b)", 1.0), panel("(c)", -2.0), Chart::new("(d) empty", "x", "y")];
    let files = output::multi_panel(&stem, &charts, 3).unwrap();
    assert_png_and_svg(&files, &stem);
    let png = fs::read(&files[0]).unwrap();
    // IHDR width and height (big-endian, bytes 16..24): three panels in one row.
    let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((w, h), (3 * plot::PANEL_SIZE.0, plot::PANEL_SIZE.1));
    assert!(matches!(output::multi_panel(&stem, &[], 3), Err(OutputError::Invalid { .. })));
    assert!(matches!(output::multi_panel(&stem, &charts, 0), Err(OutputError::Invalid { .. })));
}

/// The `<DataArray ... Name="name" ...>` body of a VTK XML file, split into values.
fn data_array<'a>(xml: &'a str, name: &str) -> (&'a str, Vec<&'a str>) {
    let key = format!("Name=\"{name}\"");
    let start = xml.find(&key).unwrap_or_else(|| panic!("no array {name}"));
    let tag_start = xml[..start].rfind("<DataArray").unwrap();
    let tag_end = start + xml[start..].find('>').unwrap();
    let body_end = tag_end + xml[tag_end..].find("</DataArray>").unwrap();
    (&xml[tag_start..=tag_end], xml[tag_end + 1..body_end].split_whitespace().collect())
}

#[test]
fn vtp_has_points_verts_and_four_point_arrays() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snap.vtp");
    let n = 37;
    let s = snapshot(n);
    vtk::write_vtp(&path, &s).unwrap();
    let xml = fs::read_to_string(&path).unwrap();
    assert!(xml.starts_with("<?xml"));
    assert!(xml.contains("<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">"));
    assert!(xml.contains(&format!("NumberOfPoints=\"{n}\"")));
    assert!(xml.contains(&format!("NumberOfVerts=\"{n}\"")));
    // Every opened element is closed (a rough well-formedness check without an XML parser).
    for tag in ["VTKFile", "PolyData", "Piece", "Points", "Verts", "PointData", "FieldData"] {
        assert_eq!(xml.matches(&format!("<{tag}")).count(), xml.matches(&format!("</{tag}>")).count(), "{tag}");
    }
    assert_eq!(xml.matches("<DataArray").count(), xml.matches("</DataArray>").count());

    let (tag, points) = data_array(&xml, "Points");
    assert!(tag.contains("NumberOfComponents=\"3\""));
    assert_eq!(points.len(), 3 * n);
    assert_eq!(points[3].parse::<f64>().unwrap(), s.positions[1][0]);

    let (_, conn) = data_array(&xml, "connectivity");
    let (_, offsets) = data_array(&xml, "offsets");
    assert_eq!(conn, (0..n).map(|i| i.to_string()).collect::<Vec<_>>());
    assert_eq!(offsets, (1..=n).map(|i| i.to_string()).collect::<Vec<_>>());

    let (tag, kind) = data_array(&xml, "kind");
    assert!(tag.contains("UInt8"));
    assert_eq!(kind, s.kinds.iter().map(|k| k.code().to_string()).collect::<Vec<_>>());
    let (tag, velocity) = data_array(&xml, "velocity");
    assert!(tag.contains("NumberOfComponents=\"3\""));
    assert_eq!(velocity.len(), 3 * n);
    let (_, density) = data_array(&xml, "density");
    assert_eq!(density.iter().map(|d| d.parse::<f64>().unwrap()).collect::<Vec<_>>(), s.densities);
    let (_, strain) = data_array(&xml, "strain");
    assert_eq!(strain.iter().map(|d| d.parse::<f64>().unwrap()).collect::<Vec<_>>(), s.strains);
    let (_, time) = data_array(&xml, "TimeValue");
    assert_eq!(time, ["0.25"]);
    assert_eq!(listing(dir.path()), ["snap.vtp"]);
}

#[test]
fn vtp_of_an_empty_snapshot_is_valid() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.vtp");
    vtk::write_vtp(&path, &snapshot(0)).unwrap();
    let xml = fs::read_to_string(&path).unwrap();
    assert!(xml.contains("NumberOfPoints=\"0\""));
    assert!(data_array(&xml, "density").1.is_empty());
}

#[test]
fn inconsistent_snapshot_is_an_error_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = snapshot(5);
    s.strains.pop();
    let path = dir.path().join("bad.vtp");
    let err = vtk::write_vtp(&path, &s).unwrap_err();
    assert!(err.to_string().contains("strains") && err.to_string().contains("bad.vtp"), "{err}");
    let err = write_lammps_dump(dir.path().join("bad.dump"), &s, 0).unwrap_err();
    assert!(matches!(err, OutputError::Invalid { .. }), "{err:?}");
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn lammps_dump_has_the_atom_count_and_one_line_per_atom() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snap.dump");
    let n = 12;
    let s = snapshot(n);
    write_lammps_dump(&path, &s, 400).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "ITEM: TIMESTEP");
    assert_eq!(lines[1], "400");
    assert_eq!(lines[2], "ITEM: NUMBER OF ATOMS");
    assert_eq!(lines[3].parse::<usize>().unwrap(), n);
    assert!(lines[4].starts_with("ITEM: BOX BOUNDS"));
    for bounds in &lines[5..8] {
        let b: Vec<f64> = bounds.split_whitespace().map(|v| v.parse().unwrap()).collect();
        // Flat z (2D) still gets a box of positive thickness.
        assert!(b.len() == 2 && b[0] < b[1], "{bounds}");
    }
    assert_eq!(lines[8], "ITEM: ATOMS id type x y z vx vy vz density strain");
    let atoms = &lines[9..];
    assert_eq!(atoms.len(), n);
    for (i, a) in atoms.iter().enumerate() {
        let f: Vec<&str> = a.split_whitespace().collect();
        assert_eq!(f.len(), 10);
        assert_eq!(f[0], (i + 1).to_string());
        assert_eq!(f[1], (s.kinds[i].code() + 1).to_string());
        assert_eq!(f[8].parse::<f64>().unwrap(), s.densities[i]);
    }
}

#[test]
fn pvd_lists_every_snapshot_with_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.pvd");
    let entries: Vec<(f64, String)> = (0..3).map(|i| (0.5 * i as f64, format!("snap_{i:04}.vtp"))).collect();
    vtk::write_pvd(&path, &entries).unwrap();
    let xml = fs::read_to_string(&path).unwrap();
    assert!(xml.contains("<VTKFile type=\"Collection\""));
    assert_eq!(xml.matches("<DataSet ").count(), 3);
    assert!(xml.contains("timestep=\"1\" group=\"\" part=\"0\" file=\"snap_0002.vtp\""), "{xml}");
    let bad = [(f64::NAN, "a.vtp")];
    assert!(matches!(vtk::write_pvd(&path, &bad), Err(OutputError::Invalid { .. })));
}
