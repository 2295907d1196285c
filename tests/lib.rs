//! Integration tests of the `peristalsis` command-line program (one test binary).

mod cli;
#[cfg(feature = "mpi")]
mod distributed;
mod docs;
mod reproduce;
mod scenarios;
