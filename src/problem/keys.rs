//! The keys a problem file may hold, read from the section structs, and the
//! unknown-key error that lists them.

use toml::{Table, Value};

use super::error::ProblemError;
use super::fields::field_names;
use crate::design::{OptimizeSpec, Vehicle};
use crate::params::{Air, Drive, Hinge, Numerics, Params, Thorax, Wing};

/// Sections beyond the model's [`Params`].
const EXTRA_SECTIONS: [&str; 2] = ["optimize", "vehicle"];

/// The keys a section accepts, or `None` for an unknown section.
pub(super) fn section_keys(section: &str) -> Option<&'static [&'static str]> {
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

/// Every top-level key is a known section and every key in a section is known.
pub(super) fn check_keys(table: &Table, origin: &str) -> Result<(), ProblemError> {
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
pub(super) fn unknown<S: AsRef<str>>(origin: &str, path: &[S], via: &str) -> ProblemError {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_section_has_a_key_list() {
        for s in top_level_keys() {
            assert!(section_keys(s).is_some_and(|k| !k.is_empty()), "{s}");
        }
    }
}
