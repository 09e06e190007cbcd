//! Problem files: the one place that turns TOML text into a model's
//! [`Params`] (plus the optional `[optimize]` and `[vehicle]` sections).
//!
//! Pipeline: read → parse as a TOML table → check every key → apply
//! `--set section.key=value` overrides to the table → typed deserialisation
//! → [`Params::validate`]. Every error is one line naming the key, the value
//! and what is allowed.

use std::path::Path;
use std::str::FromStr;

use serde::de::DeserializeOwned;
use serde::Serialize;
use toml::{Table, Value};

use crate::design::{DesignError, OptimizeSpec, Vehicle, WingDesign, INTEGER_RULES};
use crate::io::fields::field_names;
use crate::params::{Air, Drive, Hinge, Numerics, ParamError, Params, Thorax, Wing};

/// The benchmark problem (hawkmoth-like wing); the default problem.
pub const HAWKMOTH_BENCHMARK: &str = include_str!("../../problems/hawkmoth_benchmark.toml");
/// The rhinoceros-beetle hindwing validation case.
pub const BEETLE_VALIDATION: &str = include_str!("../../problems/beetle_validation.toml");
/// How the embedded default is named in messages.
pub const DEFAULT_ORIGIN: &str = "built-in hawkmoth_benchmark.toml";

/// Sections beyond the model's [`Params`].
const EXTRA_SECTIONS: [&str; 2] = ["optimize", "vehicle"];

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

/// Why a problem file (or an override) was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// The file could not be read.
    #[error("cannot read problem file {path}: {reason}")]
    Read {
        /// The path given.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    #[error("{origin}: malformed TOML at line {line}, column {column}: {message}")]
    /// Not valid TOML.
    Syntax {
        /// The file (or the built-in problem) named in messages.
        origin: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The parser's message, on one line.
        message: String,
    },
    #[error("{origin}: unknown key `{key}`{via}; allowed keys {scope}: {allowed}")]
    /// A key the schema does not have.
    UnknownKey {
        /// The file named in messages.
        origin: String,
        /// The unknown key.
        key: String,
        /// Where the key came from when not from the file (`--set ...`).
        via: String,
        /// "at the top level" or "in `[section]`".
        scope: String,
        /// The keys allowed there.
        allowed: String,
    },
    #[error("{origin}: {location}{message}")]
    /// A value of the wrong type or form, or a missing key.
    Schema {
        /// The file named in messages.
        origin: String,
        /// `dotted.key: ` or empty at the top level.
        location: String,
        /// What is wrong.
        message: String,
    },
    /// A `--set` override that is not `section.key=value`.
    #[error("--set {text}: {reason}")]
    BadOverride {
        /// The override as given.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A value outside its allowed range.
    #[error("{origin}: {error}")]
    Invalid {
        /// The file named in messages.
        origin: String,
        /// The field, value and allowed range.
        error: ParamError,
    },
}

/// One `--set section.key=value` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Dotted key, split: `["wing", "span_m"]`.
    pub key: Vec<String>,
    /// The value, parsed as TOML (a bare word is a string).
    pub value: Value,
    /// The argument as given.
    pub text: String,
}

impl FromStr for Override {
    type Err = ProblemError;

    fn from_str(text: &str) -> Result<Self, ProblemError> {
        let bad = |reason: &str| ProblemError::BadOverride {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| bad("expected section.key=value"))?;
        let key: Vec<String> = key.trim().split('.').map(str::to_string).collect();
        let bare = |s: &str| {
            !s.is_empty()
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        };
        if key.len() < 2 || !key.iter().all(|k| bare(k)) {
            return Err(bad("the key must be section.key (e.g. wing.span_m)"));
        }
        let value = value.trim();
        if value.is_empty() {
            return Err(bad("missing value after `=`"));
        }
        Ok(Override {
            key,
            value: parse_value(value).ok_or_else(|| {
                bad("the value must be a TOML number, string or boolean, or a bare word")
            })?,
            text: text.to_string(),
        })
    }
}

/// A TOML value, or a bare word (`rigid`) taken as a string.
fn parse_value(text: &str) -> Option<Value> {
    if !text.contains(['\n', '\r']) {
        if let Ok(mut t) = format!("v = {text}").parse::<Table>() {
            if t.len() == 1 {
                return t.remove("v");
            }
        }
    }
    let word = text.starts_with(|c: char| c.is_ascii_alphabetic())
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    word.then(|| Value::String(text.to_string()))
}

/// Parse every `--set` argument.
pub fn parse_overrides<S: AsRef<str>>(args: &[S]) -> Result<Vec<Override>, ProblemError> {
    args.iter().map(|a| a.as_ref().parse()).collect()
}

/// The keys a section accepts, or `None` for an unknown section.
fn section_keys(section: &str) -> Option<&'static [&'static str]> {
    Some(match section {
        "wing" => field_names::<Wing>(),
        "hinge" => field_names::<Hinge>(),
        "thorax" => field_names::<Thorax>(),
        "drive" => field_names::<Drive>(),
        "air" => field_names::<Air>(),
        "numerics" => field_names::<Numerics>(),
        "optimize" => field_names::<OptimizeSpec>(),
        "vehicle" => field_names::<Vehicle>(),
        _ => return None,
    })
}

fn top_level_keys() -> Vec<&'static str> {
    let mut keys = field_names::<Params>().to_vec();
    keys.extend(EXTRA_SECTIONS);
    keys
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

/// Every top-level key is a known section and every key in a section is known.
fn check_keys(table: &Table, origin: &str) -> Result<(), ProblemError> {
    for (section, value) in table {
        let keys = section_keys(section).ok_or_else(|| unknown(origin, &[section], ""))?;
        if let Value::Table(inner) = value {
            if let Some(key) = inner.keys().find(|k| !keys.contains(&k.as_str())) {
                return Err(unknown(origin, &[section, key], ""));
            }
        }
    }
    Ok(())
}

/// The unknown-key error for `path` (section, or section and key).
fn unknown<S: AsRef<str>>(origin: &str, path: &[S], via: &str) -> ProblemError {
    let path: Vec<&str> = path.iter().map(AsRef::as_ref).collect();
    let (scope, allowed) = match path.as_slice() {
        [_] => ("at the top level".to_string(), top_level_keys()),
        [section, ..] => (
            format!("in [{section}]"),
            section_keys(section).unwrap_or_default().to_vec(),
        ),
        [] => (String::new(), Vec::new()),
    };
    ProblemError::UnknownKey {
        origin: origin.to_string(),
        key: path.join("."),
        via: via.to_string(),
        scope,
        allowed: allowed.join(", "),
    }
}

/// Set one override in the raw table (before typed deserialisation).
fn apply(table: &mut Table, o: &Override, origin: &str) -> Result<(), ProblemError> {
    let via = format!(" (from --set {})", o.text);
    let bad = |reason: String| ProblemError::BadOverride {
        text: o.text.clone(),
        reason,
    };
    let (section, rest) = match o.key.split_first() {
        Some((s, rest)) if !rest.is_empty() => (s, rest),
        _ => return Err(bad("the key must be section.key".to_string())),
    };
    let keys = section_keys(section).ok_or_else(|| unknown(origin, &o.key[..1], &via))?;
    if !keys.contains(&rest[0].as_str()) {
        return Err(unknown(origin, &o.key[..2], &via));
    }
    let mut current = table
        .entry(section.as_str())
        .or_insert_with(|| Value::Table(Table::new()));
    for (depth, name) in rest.iter().enumerate() {
        let Value::Table(t) = current else {
            return Err(bad(format!(
                "`{}` is not a table",
                o.key[..=depth].join(".")
            )));
        };
        if depth + 1 == rest.len() {
            t.insert(name.clone(), o.value.clone());
            return Ok(());
        }
        current = t
            .entry(name.as_str())
            .or_insert_with(|| Value::Table(Table::new()));
    }
    Ok(())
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
        for text in [HAWKMOTH_BENCHMARK, BEETLE_VALIDATION] {
            let p = ProblemFile::from_toml(text, "t", &[]).unwrap();
            assert_eq!(p.params.numerics.strips, 50);
            assert_eq!(p.params.numerics.steps_per_cycle, 400);
        }
        let hawk = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &[]).unwrap();
        assert!(hawk.optimize.is_some());
        assert_eq!(hawk.params.drive.frequency_hz, 25.0);
        let beetle = ProblemFile::from_toml(BEETLE_VALIDATION, "t", &[]).unwrap();
        assert_eq!(beetle.params.drive.amplitude_deg, 91.5);
        assert_eq!(beetle.params.wing.youngs_modulus_pa, 30e6);
    }

    #[test]
    fn written_problem_reads_back() {
        for text in [HAWKMOTH_BENCHMARK, BEETLE_VALIDATION] {
            let p = ProblemFile::from_toml(text, "t", &[]).unwrap();
            let again = ProblemFile::from_toml(&toml::to_string(&p).unwrap(), "t", &[]).unwrap();
            assert_eq!(p, again);
        }
    }

    #[test]
    fn every_section_has_a_key_list() {
        for s in top_level_keys() {
            assert!(section_keys(s).is_some_and(|k| !k.is_empty()), "{s}");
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
        let e = err(&replaced("strips = 50", "strips = \"many\""));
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
