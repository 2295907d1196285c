//! Integration tests of `peristalsis-enteric-nn` (one test binary).

mod files;
mod fitting;
mod gradients;
mod perception;
