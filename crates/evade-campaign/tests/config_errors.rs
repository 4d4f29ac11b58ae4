//! A malformed campaign file gives an error naming the field and the line.

use evade_campaign::{Campaign, ConfigError};

#[test]
fn wrong_type_names_field_and_line() {
    let text = "name = \"x\"\n\n[simulation]\ndt = \"fast\"\n";
    let e = Campaign::from_toml(text).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("dt"), "{msg}");
    assert!(msg.contains("line 4"), "{msg}");
}

#[test]
fn unknown_field_names_field_and_line() {
    let text = "[encounter]\nclearance = 10.0\nmis_max_factor = 2.0\n";
    let msg = Campaign::from_toml(text).unwrap_err().to_string();
    assert!(msg.contains("mis_max_factor"), "{msg}");
    assert!(msg.contains("line 3"), "{msg}");
}

#[test]
fn unknown_method_is_named() {
    let text = "methods = [\"cts\", \"rrt\"]\n";
    let msg = Campaign::from_toml(text).unwrap_err().to_string();
    assert!(msg.contains("rrt"), "{msg}");
    assert!(msg.contains("line 1"), "{msg}");
}

#[test]
fn out_of_domain_value_names_field_and_line() {
    let text = "seed = 3\n\n[vehicle]\nradius = 0.5\nmax_acceleration = -1.0\n";
    let e = Campaign::from_toml(text).unwrap_err();
    match &e {
        ConfigError::Invalid { field, line, .. } => {
            assert_eq!(field, "vehicle.max_acceleration");
            assert_eq!(*line, Some(5));
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("vehicle.max_acceleration"));
    assert!(e.to_string().contains("line 5"));
}

#[test]
fn default_round_trips_through_toml() {
    let c = Campaign::default();
    let back = Campaign::from_toml(&c.to_toml()).unwrap();
    assert_eq!(back, c);
    // An empty file is the default campaign.
    assert_eq!(Campaign::from_toml("").unwrap(), c);
}

/// `text` is refused as invalid, naming `field` at `line`.
fn refused_at(text: &str, field: &str, line: usize) {
    match Campaign::from_toml(text).unwrap_err() {
        ConfigError::Invalid {
            field: f, line: l, ..
        } => {
            assert_eq!((f.as_str(), l), (field, Some(line)), "{text}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn coasting_while_waiting_without_coasting_is_refused() {
    refused_at(
        "[simulation]\ncoast = false\ncoast_while_waiting = true\n",
        "simulation.coast_while_waiting",
        3,
    );
}

#[test]
fn an_adaptive_step_below_dt_or_a_tolerance_of_zero_is_refused() {
    refused_at(
        "[simulation]\ndt = 0.01\nadaptive_max_step = 0.005\n",
        "simulation.adaptive_max_step",
        3,
    );
    refused_at(
        "[simulation]\nadaptive_tolerance = 0.0\n",
        "simulation.adaptive_tolerance",
        2,
    );
    refused_at(
        "[simulation]\ndt = 0.01\nadaptive_max_straight_step = 0.005\n",
        "simulation.adaptive_max_straight_step",
        3,
    );
    refused_at(
        "[simulation]\nadaptive_max_straight_step = inf\n",
        "simulation.adaptive_max_straight_step",
        2,
    );
}

#[test]
fn a_control_period_below_the_step_is_refused() {
    refused_at(
        "[simulation]\ndt = 0.01\ncontrol_period = 0.004\n",
        "simulation.control_period",
        3,
    );
}
