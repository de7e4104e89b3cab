//! Settings: serde keys (deny_unknown_fields, defaults), validation messages, and the
//! PD feedback law. A tiny self-describing deserializer stands in for the TOML parser
//! (the crate's dev-dependencies are approx and proptest only).

use iterdig_control::*;
use iterdig_model::Joint3;
use proptest::prelude::*;
use serde::de::{self, value::MapDeserializer, value::SeqDeserializer, IntoDeserializer, Visitor};
use serde::forward_to_deserialize_any;

#[derive(Clone, Debug)]
enum V {
    F(f64),
    I(u64),
    A(Vec<f64>),
    T(Vec<(&'static str, V)>),
}

struct VDe(V);

impl<'de> IntoDeserializer<'de, de::value::Error> for V {
    type Deserializer = VDe;
    fn into_deserializer(self) -> VDe {
        VDe(self)
    }
}

impl<'de> de::Deserializer<'de> for VDe {
    type Error = de::value::Error;
    fn deserialize_any<W: Visitor<'de>>(self, v: W) -> Result<W::Value, Self::Error> {
        match self.0 {
            V::F(x) => v.visit_f64(x),
            V::I(x) => v.visit_u64(x),
            V::A(a) => v.visit_seq(SeqDeserializer::new(a.into_iter())),
            V::T(t) => v.visit_map(MapDeserializer::new(t.into_iter())),
        }
    }
    fn deserialize_option<W: Visitor<'de>>(self, v: W) -> Result<W::Value, Self::Error> {
        v.visit_some(self)
    }
    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct newtype_struct seq tuple
        tuple_struct map struct enum identifier ignored_any
    }
}

fn parse<T: serde::de::DeserializeOwned>(t: Vec<(&'static str, V)>) -> Result<T, String> {
    T::deserialize(VDe(V::T(t))).map_err(|e| e.to_string())
}

#[test]
fn feedback_table_keys_and_defaults() {
    let fb: FeedbackSettings = parse(vec![
        ("kp", V::A(vec![1.0, 2.0, 3.0])),
        ("kd", V::A(vec![0.1, 0.2, 0.3])),
    ])
    .unwrap();
    assert_eq!(fb.velocity_filter_hz, 5.0);
    assert_eq!(fb.kp, [1.0, 2.0, 3.0]);
    let err = parse::<FeedbackSettings>(vec![
        ("kp", V::A(vec![1.0, 2.0, 3.0])),
        ("kd", V::A(vec![0.1, 0.2, 0.3])),
        ("ki", V::A(vec![0.1, 0.2, 0.3])),
    ])
    .unwrap_err();
    assert!(err.contains("ki"), "{err}");
    assert!(parse::<FeedbackSettings>(vec![("kp", V::A(vec![1.0, 2.0, 3.0]))]).is_err());
}

#[test]
fn controller_tables_keys_and_defaults() {
    let ilc: IlcSettings = parse(vec![
        ("p", V::A(vec![1.0, 1.0, 1.0])),
        ("q_filter_hz", V::F(2.0)),
    ])
    .unwrap();
    assert_eq!(ilc.q_filter_hz, Some(2.0));
    assert_eq!(ilc.d, IlcSettings::default().d);
    assert_eq!(ilc.lead, 0);
    let ilc: IlcSettings =
        parse(vec![("lead", V::I(2)), ("velocity_half_width", V::I(4))]).unwrap();
    assert_eq!(
        (ilc.lead, ilc.velocity_half_width, ilc.q_filter_hz),
        (2, 4, None)
    );
    assert!(parse::<IlcSettings>(vec![("gain", V::F(1.0))]).is_err());

    let dlc: DlcSettings = parse(vec![]).unwrap();
    assert_eq!(dlc, DlcSettings::default());
    assert_eq!(
        (dlc.diff_half_width, dlc.diff_order, dlc.smooth_half_width),
        (10, 3, 0)
    );
    assert!(parse::<DlcSettings>(vec![("order", V::I(3))]).is_err());

    let joint = vec![
        ("m", V::F(0.05)),
        ("d", V::F(1.0)),
        ("l1", V::F(20.0)),
        ("l2", V::F(-300.0)),
        ("w", V::F(0.1)),
        ("gamma_e", V::F(0.02)),
    ];
    let vso: VsoSettings = parse(vec![("boom", V::T(joint.clone()))]).unwrap();
    assert_eq!(vso.boom.l2, -300.0);
    assert_eq!(vso.stick, VsoJointSettings::default());
    let mut extra = joint.clone();
    extra.push(("gamma", V::F(1.0)));
    assert!(parse::<VsoSettings>(vec![("boom", V::T(extra))]).is_err());
    assert!(parse::<VsoSettings>(vec![("arm", V::T(joint))]).is_err());
}

#[test]
fn validation_names_key_value_and_range() {
    let fb = FeedbackSettings {
        kp: [1.0, -2.0, 1.0],
        ..FeedbackSettings::default()
    };
    let err = fb.validate(0.01).unwrap_err();
    assert_eq!(
        err,
        ControlError::InvalidSetting {
            key: "feedback.kp[1]".into(),
            value: "-2".into(),
            expected: "a finite number in [0, 1000] cmd/rad".into()
        }
    );
    assert!(err.to_string().contains("feedback.kp[1]") && err.to_string().contains("-2"));
    // Each bad value is refused naming its key.
    for (refused, key) in [
        (
            FeedbackSettings {
                kd: [0.0, 0.0, f64::NAN],
                ..FeedbackSettings::default()
            }
            .validate(0.01),
            "feedback.kd[2]",
        ),
        (
            FeedbackSettings {
                velocity_filter_hz: 0.0,
                ..FeedbackSettings::default()
            }
            .validate(0.01),
            "velocity_filter_hz",
        ),
        (
            IlcSettings {
                q_filter_hz: Some(60.0),
                ..IlcSettings::default()
            }
            .validate(0.01),
            "ilc.q_filter_hz",
        ),
        (
            IlcSettings {
                p: [0.0, f64::INFINITY, 0.0],
                ..IlcSettings::default()
            }
            .validate(0.01),
            "ilc.p[1]",
        ),
        (
            DlcSettings {
                diff_half_width: 1,
                diff_order: 3,
                smooth_half_width: 0,
                q_filter_hz: None,
            }
            .validate(0.01),
            "dlc.diff_order",
        ),
    ] {
        let m = refused.unwrap_err().to_string();
        assert!(m.contains(key), "`{m}` lacks `{key}`");
    }
    FeedbackSettings::default().validate(0.01).unwrap();
    // The Nyquist bound follows the sample rate: 30 Hz is fine at 100 Hz, not at 50 Hz.
    let fb = FeedbackSettings {
        velocity_filter_hz: 30.0,
        ..FeedbackSettings::default()
    };
    fb.validate(0.01).unwrap();
    assert_eq!(
        fb.validate(0.02).unwrap_err().to_string(),
        "invalid setting `feedback.velocity_filter_hz` = 30: expected a cutoff in (0, 25) Hz, below the Nyquist frequency of the 50 Hz sample rate (path.sample_rate_hz)"
    );

    // The DLC's Q-filter against the rate: 60 Hz is below 100 Hz's Nyquist frequency
    // at 200 Hz only.
    let dlc = DlcSettings {
        q_filter_hz: Some(60.0),
        ..DlcSettings::default()
    };
    dlc.validate(0.005).unwrap();
    let m = dlc.validate(0.01).unwrap_err().to_string();
    assert!(
        m.contains("dlc.q_filter_hz") && m.contains("(0, 50) Hz"),
        "{m}"
    );
}

#[test]
fn pd_feedback_law_and_velocity_filter() {
    let s = FeedbackSettings {
        kp: [2.0, 1.0, 0.5],
        kd: [0.1, 0.2, 0.0],
        velocity_filter_hz: 5.0,
    };
    let dt = 0.01;
    let mut fb = PdFeedback::new(&s, dt).unwrap();
    // first tick: q̇̂ = q̇_r, so only the P term acts
    let u = fb.update(
        &Joint3::new(1.0, 1.0, 1.0),
        &Joint3::new(0.3, 0.0, 0.0),
        &Joint3::new(0.9, 1.2, 1.0),
    );
    assert!((u - Joint3::new(0.2, -0.2, 0.0)).amax() < 1e-15);
    // a ramp at 0.5 rad/s: the filtered estimate converges to 0.5 (first-order lag)
    let a = (-2.0 * std::f64::consts::PI * 5.0 * dt).exp();
    fb.reset();
    for i in 0..200 {
        let q = Joint3::repeat(0.5 * i as f64 * dt);
        let u = fb.update(&q, &Joint3::repeat(0.5), &q);
        if i == 1 {
            // v̂ = a·0.5 + (1 − a)·0.5 = 0.5 exactly (started at q̇_r = 0.5)
            assert!((fb.velocity_estimate()[0] - 0.5).abs() < 1e-12);
            assert!(u.amax() < 1e-12);
        }
    }
    // a step in the velocity: lag with the exact ZOH pole
    fb.reset();
    let z = Joint3::zeros();
    fb.update(&z, &z, &z);
    fb.update(&z, &z, &Joint3::repeat(0.01)); // raw velocity 1 rad/s
    assert!((fb.velocity_estimate()[0] - (1.0 - a)).abs() < 1e-12);
    assert!(PdFeedback::new(&s, 0.0).is_err());
}

/// A non-finite command (a diverged law) closes the valve rather than opening it fully.
#[test]
fn non_finite_commands_close_the_valve() {
    let u = clamp_command(&Joint3::new(f64::NAN, f64::INFINITY, f64::NEG_INFINITY));
    assert_eq!(u, Joint3::zeros());
}

/// Half the draws inside the valve range, half far outside: with a uniform draw over
/// ±1e6 only one in 10⁶ lands inside, so a clamp to 0 (or to any constant) passed.
fn command() -> impl Strategy<Value = f64> {
    prop_oneof![-1.0f64..=1.0, 1.0f64..1e6, -1e6f64..-1.0]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(14), ..ProptestConfig::default() })]

    /// Inside [-1, 1] the command passes unchanged; outside it saturates at the stop on
    /// its own side (the valve's normalised range), never at 0 or the other stop.
    #[test]
    fn commands_are_always_clamped(v in prop::array::uniform3(command())) {
        let u = clamp_command(&Joint3::from(v));
        for j in 0..3 {
            let want = if v[j].abs() <= 1.0 { v[j] } else { v[j].signum() };
            prop_assert_eq!(u[j], want, "joint {} command {}", j, v[j]);
        }
    }

    #[test]
    fn pd_learning_increment_is_linear(
        e1 in prop::collection::vec(-1.0f64..1.0, 30),
        e2 in prop::collection::vec(-1.0f64..1.0, 30),
        a in -3.0f64..3.0,
        hw in 0usize..4,
        lead in 0usize..3,
    ) {
        let mix: Vec<f64> = e1.iter().zip(&e2).map(|(x, y)| a * x + y).collect();
        let l = |e: &[f64]| pd_learning_increment(e, 0.01, 0.7, 0.02, hw, lead);
        let (d1, d2, dm) = (l(&e1), l(&e2), l(&mix));
        for i in 0..30 {
            prop_assert!((dm[i] - (a * d1[i] + d2[i])).abs() < 1e-9);
        }
    }
}
