//! The unequipped method reproduces the generator's designed miss distances.

mod common;
use evade_campaign::{generate, Flyer, Method};

#[test]
fn none_reproduces_designed_miss_distance() {
    let c = common::small(400);
    let flyer = Flyer::new(&c);
    let mut checked = 0;
    for i in 0..400 {
        let e = generate(&c, i);
        let o = flyer.fly(&e, Method::None);
        if e.manoeuvre.is_none() {
            assert!(
                (o.min_separation - e.miss_distance).abs() < 1e-6,
                "encounter {i}: designed {} flown {}",
                e.miss_distance,
                o.min_separation
            );
            assert!((o.t_min_separation - e.time_to_cpa).abs() < 1e-6);
            assert!(!o.alert);
            checked += 1;
        }
        // The designed geometry is consistent.
        let m = libm::hypot(e.horizontal_miss, e.vertical_miss);
        assert!((m - e.miss_distance).abs() < 1e-9);
        assert!(e.miss_distance <= c.encounter.miss_max_factor * c.protected_radius());
    }
    assert!(checked > 250, "{checked}");
}

#[test]
fn importance_weights_average_to_one() {
    let c = common::small(20_000);
    let mean: f64 = (0..20_000).map(|i| generate(&c, i).weight).sum::<f64>() / 20_000.0;
    assert!((mean - 1.0).abs() < 0.02, "{mean}");
}
