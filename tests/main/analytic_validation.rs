//! Parameter validation of the linear quarter car names the offending field.

use frfsweep::analytic::{AnalyticError, LinearQuarterCar};

fn base() -> LinearQuarterCar {
    LinearQuarterCar {
        sprung_mass: 300.0,
        unsprung_mass: 40.0,
        spring_rate: 25_000.0,
        damping: 1500.0,
        tire_stiffness: 200_000.0,
        tire_damping: 0.0,
    }
}

fn with(field: &str, v: f64) -> LinearQuarterCar {
    let mut p = base();
    match field {
        "sprung_mass" => p.sprung_mass = v,
        "unsprung_mass" => p.unsprung_mass = v,
        "spring_rate" => p.spring_rate = v,
        "damping" => p.damping = v,
        "tire_stiffness" => p.tire_stiffness = v,
        "tire_damping" => p.tire_damping = v,
        _ => unreachable!(),
    }
    p
}

#[test]
fn valid_models_pass() {
    assert_eq!(base().validate(), Ok(()));
    // Zero damping is allowed.
    assert_eq!(with("damping", 0.0).validate(), Ok(()));
    assert_eq!(with("tire_damping", 250.0).validate(), Ok(()));
}

#[test]
fn masses_and_stiffnesses_must_be_positive_and_finite() {
    for field in [
        "sprung_mass",
        "unsprung_mass",
        "spring_rate",
        "tire_stiffness",
    ] {
        for v in [0.0, -0.0, -1.0] {
            let err = with(field, v).validate().unwrap_err();
            assert_eq!(err, AnalyticError::NonPositive { field, value: v });
            assert_eq!(err.field(), field);
            assert!(err.to_string().contains(field), "{err}");
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let err = with(field, v).validate().unwrap_err();
            assert!(matches!(err, AnalyticError::NotFinite { .. }), "{err:?}");
            assert_eq!(err.field(), field);
            assert!(err.to_string().contains(field), "{err}");
        }
    }
}

#[test]
fn dampings_must_be_non_negative_and_finite() {
    for field in ["damping", "tire_damping"] {
        let err = with(field, -10.0).validate().unwrap_err();
        assert_eq!(
            err,
            AnalyticError::NegativeDamping {
                field,
                value: -10.0
            }
        );
        assert!(err.to_string().contains(field), "{err}");
        let err = with(field, f64::NAN).validate().unwrap_err();
        assert!(matches!(err, AnalyticError::NotFinite { .. }));
        assert_eq!(err.field(), field);
    }
}

#[test]
fn first_bad_field_is_reported() {
    let mut p = base();
    p.spring_rate = -1.0;
    p.tire_damping = -1.0;
    assert_eq!(p.validate().unwrap_err().field(), "spring_rate");
}

#[test]
fn serde_round_trip() {
    let p = base();
    let s = serde_json::to_string(&p).unwrap();
    assert!(s.contains("\"tire_damping\""));
    let q: LinearQuarterCar = serde_json::from_str(&s).unwrap();
    assert_eq!(p, q);
}
