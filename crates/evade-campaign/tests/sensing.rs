//! Sensing: every method flies on the onboard sensor's estimates; wild
//! estimates never turn into NaN; ideal sensing is the former behaviour.

mod common;
use evade_campaign::{generate, Campaign, Flyer, Method, SensorModel, SensorSettings};

#[test]
fn wild_noise_never_gives_non_finite_outcomes() {
    let mut c = common::small(40);
    c.sensor.range_std = 1e4;
    c.sensor.bearing_std_deg = 90.0;
    c.sensor.elevation_std_deg = 90.0;
    c.sensor.dropout = 0.5;
    c.sensor.process_noise = 1e6;
    c.validate().unwrap();
    let flyer = Flyer::new(&c);
    for i in 0..c.encounters {
        let e = generate(&c, i);
        for m in Method::ALL {
            let o = flyer.fly(&e, m);
            for x in [
                o.min_separation,
                o.t_min_separation,
                o.deflection_deg,
                o.max_deflection_deg,
                o.ke_change,
            ] {
                assert!(x.is_finite(), "encounter {i} {}: {o:?}", m.name());
            }
        }
    }
}

#[test]
fn sensing_changes_the_methods_not_the_reference() {
    let sensed = common::small(60);
    let mut ideal = sensed.clone();
    ideal.sensor = SensorSettings::ideal(sensed.sensor.range);
    assert_eq!(ideal.sensor.model, SensorModel::Ideal);
    let (fs, fi) = (Flyer::new(&sensed), Flyer::new(&ideal));
    let mut differ = 0;
    for i in 0..60 {
        let e = generate(&sensed, i);
        assert_eq!(e, generate(&ideal, i));
        assert_eq!(fs.fly(&e, Method::None), fi.fly(&e, Method::None));
        if fs.fly(&e, Method::Cts) != fi.fly(&e, Method::Cts) {
            differ += 1;
        }
    }
    assert!(differ > 10, "{differ}");
}

#[test]
fn sensor_table_parses_and_is_checked() {
    let c = Campaign::from_toml("[sensor]\nmodel = \"ideal\"\nrange = 200.0\n").unwrap();
    assert_eq!(c.sensor.model, SensorModel::Ideal);
    assert_eq!(c.sensor.range, 200.0);
    let back = Campaign::from_toml(&c.to_toml()).unwrap();
    assert_eq!(back, c);
    let e = Campaign::from_toml("[sensor]\ndropout = 1.5\n").unwrap_err();
    assert!(e.to_string().contains("sensor.dropout"), "{e}");
    assert!(e.to_string().contains("line 2"), "{e}");
    let e = Campaign::from_toml("[sensor]\nperiod = 0.001\n").unwrap_err();
    assert!(e.to_string().contains("sensor.period"), "{e}");
    let e = Campaign::from_toml("[sensor]\nmodel = \"perfect\"\n").unwrap_err();
    assert!(e.to_string().contains("onboard or ideal"), "{e}");
}
