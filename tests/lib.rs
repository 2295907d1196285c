//! Integration tests of the `peristalsis` command-line program (one test binary).

mod cli;
mod reproduce;
mod scenarios;
