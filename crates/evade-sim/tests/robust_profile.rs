//! The robust profile in scenario files and the detection envelope.

use evade_sim::envelope::{min_detection_range, EnvelopeConfig, Geometry};
use evade_sim::{paper, simulate, Preset, Profile, Scenario};

#[test]
fn scenario_files_choose_the_profile_and_the_paper_is_the_default() {
    let case = paper::case(7).unwrap();
    assert_eq!(case.law.profile, Profile::Paper);
    assert!(!case.to_toml().contains("profile"));
    let mut robust = case.clone();
    robust.law.profile = Profile::Robust;
    let text = robust.to_toml();
    assert!(text.contains("profile = \"robust\""), "{text}");
    let back = Scenario::from_toml(&text).unwrap();
    assert_eq!(back, robust);
    // The robust profile flies case 7 without entering R, with a margin.
    let run = simulate(&back).unwrap();
    let pair = &run.pairs[0];
    assert!(!pair.hit && !pair.clearance_violation, "{pair:?}");
    let bad = text.replace("profile = \"robust\"", "profile = \"sturdy\"");
    let e = Scenario::from_toml(&bad).unwrap_err().to_string();
    assert!(e.contains("profile"), "{e}");
}

/// The envelope's worst row before the robust profile: the multirotor's 90°
/// crossing at 80 m/s needed 462 m of detection range with the paper's law,
/// which asks for an acceleration along a velocity already at the maximum
/// speed; the limit-aware plane turns instead.
#[test]
fn robust_profile_shrinks_the_crossing_envelope() {
    let mut config = EnvelopeConfig::for_preset(Preset::Multirotor);
    config.profile = Profile::Paper;
    let paper = min_detection_range(&config, Geometry::Crossing90, 80.0).unwrap();
    config.profile = Profile::Robust;
    let robust = min_detection_range(&config, Geometry::Crossing90, 80.0).unwrap();
    assert!(paper > 400.0, "paper {paper}");
    assert!(robust < 0.25 * paper, "robust {robust}, paper {paper}");
}
