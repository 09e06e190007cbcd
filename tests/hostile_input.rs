//! Hostile and random input never panics: random bytes and random
//! TOML documents given as a problem file, random `--set` overrides, and
//! random valid designs inside the documented ranges either load/converge or
//! return a typed error, and every error is one line.

use flapopt::{parse_overrides, simulate, ProblemFile, StabilityVerdict};
use proptest::prelude::*;

/// The benchmark file, a realistic starting point for mutations.
const BENCHMARK: &str = include_str!("../problems/hawkmoth_benchmark.toml");

/// Keys of the schema (and a few that are not), to hit both paths.
const KEYS: [&str; 16] = [
    "span_m",
    "chord_m",
    "thickness_m",
    "youngs_modulus_pa",
    "poisson_ratio",
    "k_alpha_nm_per_rad",
    "model",
    "k_phi_nm_per_rad",
    "frequency_hz",
    "amplitude_deg",
    "waveform",
    "strips",
    "steps_per_cycle",
    "min_lift_n",
    "bogus",
    "variables",
];
const SECTIONS: [&str; 9] = [
    "wing", "hinge", "thorax", "drive", "air", "numerics", "optimize", "vehicle", "nope",
];

/// A TOML value of a random type.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        any::<bool>().prop_map(|v| v.to_string()),
        "[a-z\\-]{0,12}".prop_map(|s| format!("\"{s}\"")),
        Just("[1, 2]".to_string()),
        Just("{ min = 1, max = 0 }".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-0.0".to_string()),
        Just("1e400".to_string()),
    ]
}

/// A random document of known and unknown sections, keys and values.
fn document() -> impl Strategy<Value = String> {
    prop::collection::vec(
        (
            prop::sample::select(SECTIONS.to_vec()),
            prop::collection::vec((prop::sample::select(KEYS.to_vec()), value()), 0..6),
        ),
        0..8,
    )
    .prop_map(|sections| {
        sections
            .into_iter()
            .map(|(name, kv)| {
                let body: String = kv.iter().map(|(k, v)| format!("{k} = {v}\n")).collect();
                format!("[{name}]\n{body}")
            })
            .collect()
    })
}

/// Loading must not panic; an error must be one line.
fn check_load(text: &str, sets: &[String]) {
    let loaded = parse_overrides(sets).and_then(|o| ProblemFile::from_toml(text, "p", &o));
    if let Err(e) = loaded {
        let msg = e.to_string();
        assert!(
            !msg.is_empty() && !msg.contains('\n'),
            "not one line: {msg:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_load(&String::from_utf8_lossy(&bytes), &[]);
    }

    #[test]
    fn random_documents_never_panic(doc in document()) {
        check_load(&doc, &[]);
    }

    #[test]
    fn random_overrides_never_panic(
        sets in prop::collection::vec(
            (prop::sample::select(SECTIONS.to_vec()), prop::sample::select(KEYS.to_vec()), value())
                .prop_map(|(s, k, v)| format!("{s}.{k}={v}")),
            0..4,
        ),
        junk in "[ -~]{0,30}",
    ) {
        let mut all = sets;
        all.push(junk);
        check_load(BENCHMARK, &all);
    }
}

proptest! {
    // Each case is one (coarse) simulation.
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn random_valid_designs_converge_or_fail_typed(
        k_alpha in 1e-5f64..1e-2,
        log_k_phi in -3.0f64..0.0,
        amplitude in 5.0f64..85.0,
        frequency in 5.0f64..60.0,
    ) {
        let sets: Vec<String> = vec![
            format!("hinge.k_alpha_nm_per_rad={k_alpha}"),
            format!("thorax.k_phi_nm_per_rad={}", 10f64.powf(log_k_phi)),
            format!("drive.amplitude_deg={amplitude}"),
            format!("drive.frequency_hz={frequency}"),
            "numerics.strips=8".to_string(),
            "numerics.steps_per_cycle=80".to_string(),
            "numerics.max_cycles=60".to_string(),
        ];
        let problem = ProblemFile::from_toml(BENCHMARK, "p", &parse_overrides(&sets).unwrap())
            .expect("inside the documented ranges");
        match simulate(&problem.params) {
            Ok(r) => {
                prop_assert!(r.mean_lift_n.is_finite() && r.mean_power_w.is_finite());
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!msg.is_empty() && !msg.contains('\n'), "{msg:?}");
            }
        }
    }
}

/// Absurd but accepted stiffnesses finish (nalgebra's SVD used to iterate
/// for ever on the Newton matrix of k_α = 1e300 N·m/rad: minutes, then
/// killed) and answer with a typed error or a result whose stability
/// verdict is what its multipliers say: "UNKNOWN" exactly when none could
/// be computed, "stable" only when every one but the in-plane pair is
/// inside the unit circle.
#[test]
fn absurd_stiffnesses_finish_with_an_honest_verdict() {
    for set in [
        "hinge.k_alpha_nm_per_rad=1e300",
        "thorax.k_phi_nm_per_rad=1e300",
        "hinge.k_alpha_nm_per_rad=1e-300",
    ] {
        let sets = [set, "numerics.strips=8", "numerics.steps_per_cycle=80"];
        let problem = ProblemFile::from_toml(BENCHMARK, "p", &parse_overrides(&sets).unwrap())
            .expect("accepted");
        match simulate(&problem.params) {
            Ok(r) => {
                let st = &r.stability;
                let verdict = st.verdict();
                assert_eq!(
                    verdict == StabilityVerdict::Unknown,
                    st.multipliers.is_empty(),
                    "{set}: {st:?}"
                );
                assert_eq!(
                    verdict == StabilityVerdict::Stable,
                    st.max_floquet_modulus < 1.0,
                    "{set}: {st:?}"
                );
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(!msg.is_empty() && !msg.contains('\n'), "{set}: {msg:?}");
            }
        }
    }
}
