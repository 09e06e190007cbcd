//! [`ProblemFile`]: a problem file's text loaded into a model's [`Params`]
//! (plus the optional `[optimize]` and `[vehicle]` sections).
//!
//! Pipeline: read → parse as a TOML table → check every key → apply
//! `--set section.key=value` overrides to the table → typed deserialisation
//! → [`Params::validate`]. Every error is one line naming the key, the value
//! and what is allowed.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;
use toml::{Table, Value};

use super::error::ProblemError;
use super::keys::check_keys;
use super::overrides::{apply, Override};
use crate::design::{DesignError, OptimizeSpec, Vehicle, WingDesign, INTEGER_RULES};
use crate::params::Params;

/// The benchmark problem (hawkmoth-like wing); the default problem.
pub const HAWKMOTH_BENCHMARK: &str = include_str!("../../problems/hawkmoth_benchmark.toml");
/// The rhinoceros-beetle hindwing validation case.
pub const BEETLE_VALIDATION: &str = include_str!("../../problems/beetle_validation.toml");
/// The vehicle skeleton that `flapopt init --vehicle` writes.
pub const VEHICLE_TEMPLATE: &str = include_str!("../../problems/vehicle_template.toml");
/// How the embedded default is named in messages.
pub const DEFAULT_ORIGIN: &str = "built-in hawkmoth_benchmark.toml";

/// A parsed, validated problem file.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ProblemFile {
    /// The physical and numerical sections.
    #[serde(flatten)]
    pub params: Params,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// `[optimize]`, if present.
    pub optimize: Option<OptimizeSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// `[vehicle]`, if present.
    pub vehicle: Option<Vehicle>,
}

impl Params {
    /// The hawkmoth-like benchmark's parameters (see
    /// [`ProblemFile::hawkmoth_benchmark`]).
    pub fn hawkmoth_benchmark() -> Params {
        ProblemFile::hawkmoth_benchmark().params
    }

    /// The beetle validation case's parameters (see
    /// [`ProblemFile::beetle_validation`]).
    pub fn beetle_validation() -> Params {
        ProblemFile::beetle_validation().params
    }
}

/// The default parameters are the hawkmoth-like benchmark's.
impl Default for Params {
    fn default() -> Self {
        Params::hawkmoth_benchmark()
    }
}

impl ProblemFile {
    /// The hawkmoth-like benchmark of docs/model.md §6 as shipped
    /// (`problems/hawkmoth_benchmark.toml`, embedded), `[optimize]` included.
    pub fn hawkmoth_benchmark() -> Self {
        Self::embedded(HAWKMOTH_BENCHMARK, "problems/hawkmoth_benchmark.toml")
    }

    /// The rhinoceros-beetle validation case of docs/model.md §6 as shipped
    /// (`problems/beetle_validation.toml`, embedded).
    pub fn beetle_validation() -> Self {
        Self::embedded(BEETLE_VALIDATION, "problems/beetle_validation.toml")
    }

    fn embedded(text: &str, name: &str) -> Self {
        match Self::from_toml(text, name, &[]) {
            Ok(p) => p,
            // The shipped files are parsed by the tests: this cannot happen
            // in a released build.
            Err(e) => panic!("shipped problem {name} does not load: {e}"),
        }
    }

    /// The design problem of this file's `[optimize]` (and `[vehicle]`)
    /// sections; `min_lift_n` (from `--min-lift`) replaces its lift constraint.
    pub fn design(&self, min_lift_n: Option<f64>) -> Result<WingDesign, DesignError> {
        let spec = self.optimize.as_ref().ok_or_else(|| {
            DesignError::Setup(
                "the problem has no [optimize] section (see problems/hawkmoth_benchmark.toml)"
                    .to_string(),
            )
        })?;
        WingDesign::new(&self.params, spec, self.vehicle.as_ref(), min_lift_n)
    }

    /// Load `path` (or the embedded default when `None`) with `overrides`.
    pub fn load(path: Option<&Path>, overrides: &[Override]) -> Result<Self, ProblemError> {
        match path {
            None => Self::from_toml(HAWKMOTH_BENCHMARK, DEFAULT_ORIGIN, overrides),
            Some(path) => {
                let text = std::fs::read_to_string(path).map_err(|e| ProblemError::Read {
                    path: path.display().to_string(),
                    reason: e.to_string(),
                })?;
                Self::from_toml(&text, &path.display().to_string(), overrides)
            }
        }
    }

    /// Parse `text`; `origin` names it in error messages.
    pub fn from_toml(
        text: &str,
        origin: &str,
        overrides: &[Override],
    ) -> Result<Self, ProblemError> {
        let mut table = text.parse::<Table>().map_err(|e| {
            let (line, column) = line_column(text, e.span().map_or(0, |s| s.start));
            ProblemError::Syntax {
                origin: origin.to_string(),
                line,
                column,
                message: one_line(e.message()),
            }
        })?;
        check_keys(&table, origin)?;
        for o in overrides {
            apply(&mut table, o, origin)?;
        }
        let optimize = table
            .remove("optimize")
            .map(|v| typed::<OptimizeSpec>(v, "optimize", origin))
            .transpose()?;
        let vehicle = table
            .remove("vehicle")
            .map(|v| typed::<Vehicle>(v, "vehicle", origin))
            .transpose()?;
        let params: Params = typed(Value::Table(table), "", origin)?;
        params.validate().map_err(|error| ProblemError::Invalid {
            origin: origin.to_string(),
            error,
        })?;
        Ok(ProblemFile {
            params,
            optimize,
            vehicle,
        })
    }
}

/// Typed deserialisation of `value`, found at dotted `prefix`.
fn typed<T: DeserializeOwned>(value: Value, prefix: &str, origin: &str) -> Result<T, ProblemError> {
    T::deserialize(value).map_err(|e| {
        // toml reports the key path on a trailing "in `a.b`" line.
        let rendered = e.to_string();
        let inner = rendered
            .lines()
            .filter_map(|l| l.strip_prefix("in `")?.strip_suffix('`'))
            .next_back()
            .unwrap_or("");
        let path: Vec<&str> = [prefix, inner]
            .into_iter()
            .filter(|s| !s.is_empty())
            .collect();
        let field = path.join(".");
        let mut message = one_line(e.message());
        if let Some((min, max)) = crate::params::integer_range(&field) {
            message.push_str(&format!("; must be an integer in [{min}, {max}]"));
        } else if let Some((_, rule)) = INTEGER_RULES.iter().find(|(name, _)| *name == field) {
            message.push_str(&format!("; must be {rule}"));
        }
        ProblemError::Schema {
            origin: origin.to_string(),
            location: if path.is_empty() {
                String::new()
            } else {
                format!("{field}: ")
            },
            message,
        }
    })
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::parse_overrides;

    fn default_with(sets: &[&str]) -> Result<ProblemFile, ProblemError> {
        let o = parse_overrides(sets)?;
        ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &o)
    }

    fn err(text: &str) -> String {
        let e = ProblemFile::from_toml(text, "t.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\n'), "multi-line error: {e}");
        e
    }

    fn replaced(from: &str, to: &str) -> String {
        assert!(HAWKMOTH_BENCHMARK.contains(from), "{from}");
        HAWKMOTH_BENCHMARK.replacen(from, to, 1)
    }

    #[test]
    fn shipped_problems_validate() {
        for (text, strips) in [(HAWKMOTH_BENCHMARK, 16), (BEETLE_VALIDATION, 50)] {
            let p = ProblemFile::from_toml(text, "t", &[]).unwrap();
            assert_eq!(p.params.numerics.strips, strips);
            assert_eq!(p.params.numerics.steps_per_cycle, 400);
        }
        let hawk = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &[]).unwrap();
        assert!(hawk.optimize.is_some());
        assert_eq!(hawk.params.drive.frequency_hz, 25.0);
        let beetle = ProblemFile::from_toml(BEETLE_VALIDATION, "t", &[]).unwrap();
        assert_eq!(beetle.params.drive.amplitude_deg, 91.5);
        assert_eq!(beetle.params.wing.youngs_modulus_pa, 30e6);
    }

    /// The vehicle skeleton loads as written and sizes its wing for the
    /// weight share of one wing: m g / wings.
    #[test]
    fn vehicle_template_loads_with_its_lift_requirement() {
        let p = ProblemFile::from_toml(VEHICLE_TEMPLATE, "t", &[]).unwrap();
        let v = p.vehicle.as_ref().unwrap();
        assert_eq!((v.mass_kg, v.wings, v.lift_margin), (0.003, 2, 1.0));
        assert_eq!(v.min_lift_n(), 0.003 * 9.81 / 2.0);
        let design = p.design(None).unwrap();
        assert_eq!(design.variables().len(), 3);
    }

    #[test]
    fn written_problem_reads_back() {
        for text in [HAWKMOTH_BENCHMARK, BEETLE_VALIDATION, VEHICLE_TEMPLATE] {
            let p = ProblemFile::from_toml(text, "t", &[]).unwrap();
            let again = ProblemFile::from_toml(&toml::to_string(&p).unwrap(), "t", &[]).unwrap();
            assert_eq!(p, again);
        }
    }

    #[test]
    fn overrides_set_the_named_field() {
        let p = default_with(&[
            "wing.span_m=0.05",
            "thorax.model=rigid",
            "numerics.strips = 20",
        ])
        .unwrap();
        assert_eq!(p.params.wing.span_m, 0.05);
        assert_eq!(p.params.thorax.model, crate::params::ThoraxModel::Rigid);
        assert_eq!(p.params.numerics.strips, 20);
        // Integers are accepted for real fields; defaulted keys can be set.
        let p = default_with(&["drive.frequency_hz=30", "wing.root_offset_m=0.001"]).unwrap();
        assert_eq!(p.params.drive.frequency_hz, 30.0);
        assert_eq!(p.params.wing.root_offset_m, 0.001);
        let p = default_with(&[
            "optimize.variables.k_alpha_nm_per_rad.max=2e-3",
            "optimize.variables.frequency_hz.min=20",
            "optimize.variables.frequency_hz.max=30",
        ])
        .unwrap();
        let vars = p.optimize.unwrap().variables;
        assert_eq!(vars[&crate::design::DesignVariable::KAlpha].max, 2e-3);
        assert_eq!(vars[&crate::design::DesignVariable::Frequency].max, 30.0);
    }

    #[test]
    fn bad_overrides_name_the_key() {
        for (set, needle) in [
            ("wing.spam=1", "unknown key `wing.spam`"),
            ("wings.span_m=1", "unknown key `wings`"),
            ("wing.span_m", "expected section.key=value"),
            ("span_m=1", "section.key"),
            ("wing.span_m=", "missing value"),
            ("wing.span_m=[1,", "TOML number"),
            ("wing.span_m=abc", "wing.span_m: invalid type"),
            ("wing.span_m=-1", "wing.span_m = -1"),
            (
                "optimize.variables.k_x.min=1",
                "optimize.variables: unknown variant `k_x`",
            ),
            ("optimize.budget.x=1", "`optimize.budget` is not a table"),
            // A whole-number field's type error quotes its range.
            (
                "numerics.strips=1e3",
                "numerics.strips: invalid type: floating point `1000.0`, expected usize; \
                 must be an integer in [4, 100000]",
            ),
            ("numerics.max_cycles=-5", "must be an integer in [1, 1000000]"),
            (
                "optimize.budget=1.5",
                "optimize.budget: invalid type: floating point `1.5`, expected usize; \
                 must be an integer >= 1 (simulations)",
            ),
            ("optimize.seed=-1", "must be an integer in [0, 18446744073709551615]"),
        ] {
            let e = default_with(&[set]).unwrap_err().to_string();
            assert!(e.contains(needle), "{set}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn unknown_keys_are_errors() {
        let e = err(&format!("{HAWKMOTH_BENCHMARK}\n[wingz]\na = 1\n"));
        assert!(
            e.contains("unknown key `wingz`") && e.contains("wing, hinge"),
            "{e}"
        );
        let e = err(&replaced("span_m = ", "spam = 1\nspan_m = "));
        assert!(
            e.contains("unknown key `wing.spam`") && e.contains("chord_m"),
            "{e}"
        );
    }

    #[test]
    fn syntax_errors_give_line_and_column() {
        let e = err("[wing]\nspan_m = = 3\n");
        assert!(
            e.starts_with("t.toml: malformed TOML at line 2, column"),
            "{e}"
        );
    }

    #[test]
    fn type_and_missing_errors_name_the_key() {
        let e = err(&replaced("strips = 16", "strips = \"many\""));
        assert!(
            e.contains("numerics.strips: invalid type: string \"many\""),
            "{e}"
        );
        let e = err(&replaced("model = \"compliant\"", "model = \"floppy\""));
        assert!(e.contains("thorax.model: unknown variant `floppy`"), "{e}");
        let e = err("[hinge]\nk_alpha_nm_per_rad = 1e-3\n");
        assert!(e.contains("missing field `wing`"), "{e}");
    }

    #[test]
    fn out_of_range_values_name_field_and_range() {
        for (set, needle) in [
            ("wing.span_m=0", "wing.span_m = 0: must be finite and > 0"),
            ("wing.chord_m=-0.01", "wing.chord_m = -0.01"),
            ("wing.thickness_m=0", "wing.thickness_m = 0"),
            ("wing.density_kg_m3=0", "wing.density_kg_m3 = 0"),
            ("wing.youngs_modulus_pa=-1", "wing.youngs_modulus_pa = -1"),
            ("wing.poisson_ratio=0.5", "(-1, 0.5)"),
            ("wing.poisson_ratio=-1", "(-1, 0.5)"),
            (
                "hinge.k_alpha_nm_per_rad=-1e-3",
                "hinge.k_alpha_nm_per_rad = -0.001",
            ),
            ("thorax.k_phi_nm_per_rad=-1", "thorax.k_phi_nm_per_rad = -1"),
            ("drive.frequency_hz=0", "drive.frequency_hz = 0"),
            ("drive.amplitude_deg=0", "(0, 180]"),
            ("drive.amplitude_deg=181", "(0, 180]"),
            (
                "numerics.strips=1",
                "numerics.strips = 1: must be an integer in [4,",
            ),
            ("numerics.steps_per_cycle=3", "numerics.steps_per_cycle = 3"),
            ("wing.span_m=nan", "wing.span_m = NaN"),
        ] {
            let e = default_with(&[set]).unwrap_err().to_string();
            assert!(e.contains(needle), "{set}: {e}");
        }
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_column("", 0), (1, 1));
    }
}
