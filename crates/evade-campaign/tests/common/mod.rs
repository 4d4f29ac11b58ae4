//! Small campaigns for the tests.

use evade_campaign::Campaign;

/// A campaign of `n` encounters in chunks of 16, every method.
#[allow(dead_code)]
pub fn small(n: u64) -> Campaign {
    Campaign {
        encounters: n,
        seed: 42,
        chunk: 16,
        ..Campaign::default()
    }
}
