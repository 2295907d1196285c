//! The `peristalsis` command-line program.
fn main() {}
