//! docs/architecture.md names only code that exists: every backticked Rust path
//! (`crate::module::Item`) resolves to a module file, an item declared in its crate, or a
//! function of it, and every `dir/file.rs` it names is a file of some crate.

use std::path::{Path, PathBuf};

/// The workspace root (this package's manifest directory).
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// A workspace crate: the name a path starts with (`sph`, as in `peristalsis_sph`), its `src`
/// directory and the text of its source files (read once).
struct Crate {
    name: String,
    src: PathBuf,
    texts: Vec<String>,
}

fn crates() -> Vec<Crate> {
    let mut crates = Vec::new();
    for entry in std::fs::read_dir(root().join("crates")).expect("crates/ is readable").flatten() {
        let src = entry.path().join("src");
        if src.is_dir() {
            let mut files = Vec::new();
            rust_files(&src, &mut files);
            let texts = files.iter().map(|f| std::fs::read_to_string(f).unwrap_or_default()).collect();
            crates.push(Crate { name: entry.file_name().to_string_lossy().replace('-', "_"), src, texts });
        }
    }
    crates
}

/// The module file of `segments` below `dir` (`a/b.rs` or `a/b/mod.rs`), if there is one.
fn module_file(dir: &Path, segments: &[&str]) -> Option<PathBuf> {
    let (last, parents) = segments.split_last()?;
    let base = parents.iter().fold(dir.to_path_buf(), |p, s| p.join(s));
    [base.join(format!("{last}.rs")), base.join(last).join("mod.rs")].into_iter().find(|p| p.is_file())
}

/// Whether some source text declares `name` (a type, trait, function, module or constant).
fn declares(texts: &[String], name: &str) -> bool {
    let patterns = ["struct ", "enum ", "trait ", "type ", "fn ", "mod ", "const ", "static "].map(|k| format!("{k}{name}"));
    texts.iter().any(|text| {
        patterns.iter().any(|p| {
            text.match_indices(p.as_str()).any(|(at, _)| {
                // The whole name: the next character does not continue an identifier.
                text[at + p.len()..].chars().next().is_none_or(|c| !(c.is_alphanumeric() || c == '_'))
            })
        })
    })
}

/// Whether a path such as `sph::finite::first_non_finite`, `coupling::terms::AxialAnchor`
/// or `finite::first_non_finite` (a module of some crate) names existing code: its leading
/// lowercase segments are module files of a crate and its remaining segments are declared in
/// that crate.
fn resolves(path: &str, crates: &[Crate]) -> bool {
    let segments: Vec<&str> = path.split("::").collect();
    let first = segments[0].strip_prefix("peristalsis_").unwrap_or(segments[0]);
    let starts: Vec<(&Crate, &[&str])> = match crates.iter().find(|c| c.name == first) {
        Some(c) => vec![(c, &segments[1..])],
        None => crates.iter().map(|c| (c, &segments[..])).collect(),
    };
    starts.into_iter().any(|(c, rest)| {
        // The longest prefix of module segments with a file, then the rest declared in the crate.
        let modules = rest.iter().take_while(|s| s.chars().next().is_some_and(char::is_lowercase)).count();
        (0..=modules).rev().any(|k| {
            let module_ok = k == 0 || module_file(&c.src, &rest[..k]).is_some();
            module_ok && (k > 0 || !rest.is_empty()) && rest[k..].iter().all(|name| declares(&c.texts, name))
        })
    })
}

#[test]
fn every_code_path_in_the_architecture_exists() {
    let text = std::fs::read_to_string(root().join("docs/architecture.md")).expect("docs/architecture.md is readable");
    let crates = crates();
    let mut files = Vec::new();
    rust_files(&root().join("crates"), &mut files);
    rust_files(&root().join("src"), &mut files);
    let mut missing = Vec::new();
    let mut checked = 0;
    for quoted in text.split('`').skip(1).step_by(2) {
        let is_path = quoted.contains("::") && quoted.chars().all(|c| c.is_alphanumeric() || c == '_' || c == ':');
        if is_path {
            checked += 1;
            if !resolves(quoted, &crates) {
                missing.push(quoted.to_string());
            }
        }
    }
    // Files named as `dir/file.rs` anywhere in the text (backticked or not).
    for word in text.split(|c: char| c.is_whitespace() || "`()[],;\"".contains(c)) {
        if word.ends_with(".rs") && word.contains('/') {
            checked += 1;
            if !files.iter().any(|f| f.to_string_lossy().ends_with(word)) {
                missing.push(word.to_string());
            }
        }
    }
    // The document names code (a parser that finds nothing would pass vacuously).
    assert!(checked >= 10, "only {checked} code paths found in docs/architecture.md");
    assert!(missing.is_empty(), "docs/architecture.md names code that does not exist: {missing:?}");
}
