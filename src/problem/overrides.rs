//! `--set section.key=value` overrides: parsed from the command line and
//! applied to the raw TOML table before typed deserialisation.

use std::str::FromStr;

use toml::{Table, Value};

use super::error::ProblemError;
use super::keys::{section_keys, unknown};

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

/// Set one override in the raw table (before typed deserialisation).
pub(super) fn apply(table: &mut Table, o: &Override, origin: &str) -> Result<(), ProblemError> {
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
