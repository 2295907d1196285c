//! Integration tests of the `peristalsis` command-line program (one test binary).

mod cli;
mod docs;
#[cfg(feature = "mpi")]
mod distributed;
mod reproduce;
mod scenarios;
