//! The scenario TOML parser (`evade run FILE.toml`): any text is either a
//! scenario that passes validation or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(scenario) = evade_sim::Scenario::from_toml(text) {
            // What was accepted writes back and reads back.
            let again = scenario.to_toml();
            assert!(
                evade_sim::Scenario::from_toml(&again).is_ok(),
                "an accepted scenario does not read back:\n{again}"
            );
        }
    }
});
