//! Parameter validation with POV-Ray's own conditions and messages
//! (docs/povray-media.md §1.3).
mod common;

use common::{config, scene};
use mediabench::sampling::plan::SetupError;
use mediabench::sampling::settings::ParamError;
use mediabench::sampling::{Plan, PlanError, ProfileId};

fn error(profile: ProfileId, sets: &[(&str, &str)]) -> (ParamError, String) {
    match Plan::new(&scene("absemit"), &config(profile, sets)) {
        Err(PlanError::Setup(SetupError::Param { error, .. })) => {
            let msg = error.to_string();
            (error, msg)
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("{sets:?} under {profile} was accepted"),
    }
}

fn accepted(profile: ProfileId, sets: &[(&str, &str)]) -> bool {
    Plan::new(&scene("absemit"), &config(profile, sets)).is_ok()
}

#[test]
fn intervals_below_one() {
    for v in ["0", "-3"] {
        let (e, msg) = error(ProfileId::Pov38, &[("intervals", v)]);
        assert!(matches!(e, ParamError::Intervals { .. }));
        assert_eq!(msg, "At least one interval is needed in media.");
    }
}

#[test]
fn samples_min_below_one() {
    let (e, msg) = error(ProfileId::Pov370, &[("samples", "0,4")]);
    assert!(matches!(e, ParamError::SamplesMin { value: 0 }));
    assert_eq!(msg, "At least one sample per interval is needed in media.");
}

#[test]
fn samples_max_below_min() {
    let (e, msg) = error(ProfileId::Pov361, &[("samples", "5,3")]);
    assert!(matches!(e, ParamError::SamplesMax { min: 5, max: 3 }));
    assert_eq!(
        msg,
        "Maximum number of samples per interval smaller than minimum number."
    );
}

#[test]
fn method_outside_one_to_three() {
    // POV-Ray's message for a method number no estimator has: 4 to 8 are
    // the harness's whole-ray estimators (docs/radiance.md), so 9 is the
    // first number outside the registry.
    for v in ["0", "9"] {
        let (_, msg) = error(ProfileId::Pov38, &[("method", v)]);
        assert_eq!(msg, "Sample method choices are 1, 2, or 3.");
    }
}

#[test]
fn pov_profiles_refuse_the_whole_ray_estimators() {
    // POV-Ray's parser takes methods 1 to 3 only: under its profiles the
    // whole-ray estimators (4 to 8) get its message; the corrected profile
    // runs them.
    for p in [
        ProfileId::Doc36,
        ProfileId::Pov361,
        ProfileId::Pov370,
        ProfileId::Pov38,
    ] {
        for v in ["4", "5", "6", "7", "8"] {
            let (e, msg) = error(p, &[("method", v)]);
            assert!(matches!(e, ParamError::Method { .. }), "{p}/{v}");
            assert_eq!(msg, "Sample method choices are 1, 2, or 3.");
            let why = p.check_method(v.parse().unwrap()).unwrap_err();
            assert!(why.contains("only under the corrected profile"), "{why}");
        }
        assert!(accepted(p, &[("method", "3")]));
    }
    for v in ["4", "5", "6", "7", "8"] {
        assert!(accepted(ProfileId::Corrected, &[("method", v)]), "{v}");
    }
}

#[test]
fn aa_level_below_one() {
    let (_, msg) = error(ProfileId::Pov38, &[("aa_level", "0")]);
    assert_eq!(msg, "aa_level in media must be at least one.");
}

#[test]
fn aa_threshold_not_positive() {
    for v in ["0", "-0.5"] {
        let (_, msg) = error(ProfileId::Pov38, &[("aa_threshold", v)]);
        assert_eq!(msg, "aa_threshold in media must be greater than zero.");
    }
}

#[test]
fn confidence_range_depends_on_the_version() {
    // 3.6: 0 < c < 1. 3.7 and 3.8: 0 <= c < 1 (RC3 "accept 0.0").
    for p in [ProfileId::Pov361, ProfileId::Doc36] {
        let (_, msg) = error(p, &[("confidence", "0")]);
        assert_eq!(msg, "Illegal confidence value in media.");
    }
    for p in [ProfileId::Pov370, ProfileId::Pov38, ProfileId::Corrected] {
        assert!(accepted(p, &[("confidence", "0")]), "{p}");
    }
    for p in ProfileId::ALL {
        for v in ["1", "1.5", "-0.1"] {
            let (_, msg) = error(p, &[("confidence", v)]);
            assert_eq!(msg, "Illegal confidence value in media.", "{p} {v}");
        }
    }
}

#[test]
fn variance_and_ratio_are_not_checked() {
    // POV-Ray does not check them; neither does the harness beyond finiteness.
    assert!(accepted(ProfileId::Pov38, &[("variance", "-1")]));
    assert!(accepted(ProfileId::Pov38, &[("ratio", "1.5")]));
}

#[test]
fn unknown_keywords_and_bad_numbers_are_rejected_before_planning() {
    let mut s = mediabench::sampling::MediaSettings::default();
    let e = s.set("interval", "3").unwrap_err();
    assert!(e.allowed.contains("intervals"), "{e}");
    let e = s.set("intervals", "2.5").unwrap_err();
    assert!(e.message.contains("not an integer"), "{e}");
    let e = s.set("variance", "nan").unwrap_err();
    assert!(e.message.contains("finite"), "{e}");
}
