//! Regression tests for what fuzzing the campaign and scenario parsers found
//! (`fuzz/`, targets `campaign_toml` and `scenario_toml`).

use evade_campaign::Campaign;

/// fuzz/campaign_toml, crash-3fb56926: a campaign named with a control
/// character (a form feed, written `\f` in TOML) was accepted, but
/// `Campaign::to_toml` wrote it the way Rust debug-prints it (`\u{c}`),
/// which is not TOML: the `campaign.toml` a run saves did not read back.
#[test]
fn fuzz_campaign_toml_names_with_control_characters_read_back() {
    for name in [
        "a\u{c}b",
        "tab\there",
        "quote\"back\\slash",
        "bell\u{7}",
        "é ü 😀",
        "nul\u{0}",
    ] {
        let text = format!("name = {}\n", toml::Value::String(name.to_string()));
        let c = Campaign::from_toml(&text).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        assert_eq!(c.name, name);
        let again = Campaign::from_toml(&c.to_toml())
            .unwrap_or_else(|e| panic!("{name:?} does not read back: {e}\n{}", c.to_toml()));
        assert_eq!(again, c);
    }
}

/// The same for a scenario's name and description (`Scenario::to_toml`, the
/// `scenario.toml` a run writes).
#[test]
fn fuzz_scenario_toml_names_with_control_characters_read_back() {
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/example.toml"
    ))
    .expect("scenarios/example.toml");
    let s = evade_sim::Scenario::from_toml(&base).expect("the example reads");
    for name in ["a\u{c}b", "tab\there", "bell\u{7}"] {
        let mut t = s.clone();
        t.name = name.to_string();
        t.description = format!("{name} described");
        let back = evade_sim::Scenario::from_toml(&t.to_toml())
            .unwrap_or_else(|e| panic!("{name:?} does not read back: {e}"));
        assert_eq!(back.name, name);
        assert_eq!(back.description, t.description);
    }
}
