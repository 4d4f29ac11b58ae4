//! The campaign resume reader: `encounters.csv` as `--resume` reads it (its
//! header against the campaign's methods, then every row through
//! `Row::parse`). Any text is rows or an error, never a panic; a parsed row
//! writes back to a line that parses to the same row.
#![no_main]

use evade_campaign::runner::{header, Row};
use evade_campaign::Campaign;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let methods = Campaign::default().method_list();
    let mut lines = text.lines();
    let strict = lines.next().map(|h| h == header(&methods)).unwrap_or(false);
    for line in lines {
        // With the campaign's own number of methods, and with a few others
        // (a header of another campaign).
        for n in [methods.len(), 0, 1, 7] {
            if let Ok(row) = Row::parse(line, n) {
                let again = row.to_csv();
                let back = Row::parse(&again, n);
                assert!(back.is_ok(), "{line:?} -> {again:?} does not parse");
                if strict && n == methods.len() {
                    assert_eq!(back.ok().map(|r| r.to_csv()), Some(again));
                }
            }
        }
    }
});
