//! The campaign TOML parser (`evade campaign --config FILE`): any text is
//! either a campaign or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(campaign) = evade_campaign::Campaign::from_toml(text) {
            let _ = campaign.method_list();
            let again = campaign.to_toml();
            assert!(
                evade_campaign::Campaign::from_toml(&again).is_ok(),
                "an accepted campaign does not read back:\n{again}"
            );
        }
    }
});
