//! The robust profile against the paper's on the same encounters, under the
//! default limits and onboard sensing (the robust-law issue): fewer
//! violations than the paper's law and than ORCA, no induced violation, no
//! hit, and with its pieces off it is the paper's law.

mod common;
use evade_campaign::{generate, Flyer, Method};

#[test]
fn robust_law_beats_the_paper_law_and_orca_on_the_same_encounters() {
    let mut c = common::small(400);
    c.seed = 7;
    c.validate().unwrap();
    let flyer = Flyer::new(&c);
    let (mut robust, mut paper, mut orca, mut induced, mut hits) = (0, 0, 0, 0, 0);
    for i in 0..c.encounters {
        let e = generate(&c, i);
        let none = flyer.fly(&e, Method::None);
        let r = flyer.fly(&e, Method::Cts);
        robust += r.violation as u32;
        hits += r.hit as u32;
        induced += (r.violation && !none.violation) as u32;
        paper += flyer.fly(&e, Method::CtsPaper).violation as u32;
        orca += flyer.fly(&e, Method::Orca).violation as u32;
    }
    assert_eq!(hits, 0);
    assert_eq!(induced, 0);
    assert!(paper > 0 && orca > 0, "paper {paper}, orca {orca}");
    assert!(
        robust < paper && robust < orca,
        "robust {robust}, paper {paper}, orca {orca}"
    );
}

#[test]
fn robust_law_with_every_piece_off_is_cts_paper() {
    let mut c = common::small(60);
    c.cts.margin_sigmas = 0.0;
    c.cts.delay_margin = false;
    c.cts.limit_aware_plane = false;
    c.cts.time_activation = false;
    c.cts.hysteresis = 0.0;
    c.validate().unwrap();
    let flyer = Flyer::new(&c);
    for i in 0..c.encounters {
        let e = generate(&c, i);
        assert_eq!(
            flyer.fly(&e, Method::Cts),
            flyer.fly(&e, Method::CtsPaper),
            "encounter {i}"
        );
    }
}
