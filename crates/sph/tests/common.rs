//! Shared helpers of the integration tests.

use peristalsis_sph::kernel::KernelKind;
use proptest::test_runner::{Config, FileFailurePersistence};

/// Every shipped kernel.
pub const KINDS: &[KernelKind] = KernelKind::ALL;

/// A proptest configuration with `cases` cases (the default 256 is more than the cheap
/// properties need and too many for the ones that run a solver). Failing seeds are kept
/// beside the test module (`tests/<module>.proptest-regressions`), so they stay with the
/// tests.
pub fn cases(cases: u32) -> Config {
    Config { cases, failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))), ..Config::default() }
}
