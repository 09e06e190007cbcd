//! The points of a sweep: one or two axes (`VAR=MIN..MAX:N[:log]`), their
//! grid in a fixed order, and the shards of a job array.
//!
//! Point `i` of an `nx × ny` grid sits at `x[i % nx]`, `y[i / nx]` (rows
//! along x). A shard `I/N` owns one contiguous block of indices.

use std::ops::Range;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::design::{DesignVariable, Scale, VariableSpec};

/// Why an axis or a shard was rejected (one line, naming the argument).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{arg} {text}: {reason}")]
pub struct GridError {
    /// `--x`, `--y` or `--shard`.
    pub arg: String,
    pub text: String,
    pub reason: String,
}

/// One swept quantity and its values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// As written on the command line: a design variable
    /// (`k_alpha_nm_per_rad`) or a dotted problem field (`wing.youngs_modulus_pa`).
    pub name: String,
    /// The dotted problem field it sets.
    pub field: String,
    pub min: f64,
    pub max: f64,
    pub n: usize,
    pub scale: Scale,
}

impl Axis {
    /// Parse `VAR=MIN..MAX:N[:log|:linear]`; `arg` names the flag in errors.
    /// The field is only checked for its form here; whether the problem
    /// has it is checked when the points are built (like `--set`).
    pub fn parse(arg: &str, text: &str) -> Result<Axis, GridError> {
        let bad = |reason: String| GridError {
            arg: arg.to_string(),
            text: text.to_string(),
            reason,
        };
        let form = "expected VAR=MIN..MAX:N or VAR=MIN..MAX:N:log";
        let (name, range) = text.split_once('=').ok_or_else(|| bad(form.into()))?;
        let name = name.trim();
        let mut parts = range.split(':');
        let (lo, hi) = parts
            .next()
            .and_then(|r| r.split_once(".."))
            .ok_or_else(|| bad(form.into()))?;
        let number = |s: &str, what: &str| -> Result<f64, GridError> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("{what} `{}` is not a finite number", s.trim())))
        };
        let (min, max) = (number(lo, "MIN")?, number(hi, "MAX")?);
        let n_text = parts.next().ok_or_else(|| bad(form.into()))?.trim();
        let n: usize = n_text
            .parse()
            .map_err(|_| bad(format!("N `{n_text}` is not a whole number")))?;
        let scale = match parts.next().map(str::trim) {
            None | Some("linear") | Some("lin") => Scale::Linear,
            Some("log") => Scale::Log,
            Some(s) => return Err(bad(format!("unknown scale `{s}` (use log or linear)"))),
        };
        if parts.next().is_some() {
            return Err(bad(form.into()));
        }
        if n < 2 {
            return Err(bad(format!("N = {n}: a range needs at least 2 points")));
        }
        if n > MAX_AXIS_POINTS {
            return Err(bad(format!(
                "N = {n}: at most {MAX_AXIS_POINTS} points per axis"
            )));
        }
        if min >= max {
            return Err(bad(format!("MIN = {min} must be below MAX = {max}")));
        }
        if scale == Scale::Log && min <= 0.0 {
            return Err(bad(format!(
                "a log range needs MIN > 0 (got {min}); use a linear range"
            )));
        }
        let field = match design_variable(name) {
            Some(v) => v.field().to_string(),
            None => {
                let ok = name.split('.').count() >= 2
                    && name.split('.').all(|k| {
                        !k.is_empty()
                            && k.chars()
                                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
                    });
                if !ok {
                    return Err(bad(format!(
                        "unknown variable `{name}`: use one of {} or a problem field as section.key (e.g. wing.youngs_modulus_pa)",
                        design_variable_keys().join(", ")
                    )));
                }
                name.to_string()
            }
        };
        Ok(Axis {
            name: name.to_string(),
            field,
            min,
            max,
            n,
            scale,
        })
    }

    /// Value `i` of `0..n` (the ends exactly MIN and MAX).
    pub fn value(&self, i: usize) -> f64 {
        VariableSpec {
            min: self.min,
            max: self.max,
            scale: self.scale,
            start: None,
        }
        .at_unit(i as f64 / (self.n - 1) as f64)
    }

    /// All values in order.
    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }

    /// The unit of the field, read from its key's suffix (`""` if none).
    pub fn unit(&self) -> &'static str {
        unit_of(&self.field)
    }

    /// A readable label with the unit, for plots and tables.
    pub fn label(&self) -> String {
        let base = match design_variable(&self.name) {
            Some(DesignVariable::KAlpha) => "root pitch stiffness k_α".to_string(),
            Some(DesignVariable::KPhi) => "thorax stiffness k_φ".to_string(),
            Some(DesignVariable::Amplitude) => "stroke amplitude".to_string(),
            Some(DesignVariable::Frequency) => "flapping frequency".to_string(),
            None => self.name.clone(),
        };
        match self.unit() {
            "" => base,
            u => format!("{base} ({u})"),
        }
    }
}

/// The most points one axis may have (each value is checked up front).
pub const MAX_AXIS_POINTS: usize = 100_000;

const DESIGN_VARIABLES: [DesignVariable; 4] = [
    DesignVariable::KAlpha,
    DesignVariable::KPhi,
    DesignVariable::Amplitude,
    DesignVariable::Frequency,
];

fn design_variable(name: &str) -> Option<DesignVariable> {
    DESIGN_VARIABLES.into_iter().find(|v| v.key() == name)
}

fn design_variable_keys() -> Vec<&'static str> {
    DESIGN_VARIABLES.iter().map(|v| v.key()).collect()
}

/// The SI unit a key's suffix names.
pub fn unit_of(key: &str) -> &'static str {
    const UNITS: [(&str, &str); 10] = [
        ("_nm_per_rad", "N·m/rad"),
        ("_kg_m3", "kg/m³"),
        ("_deg", "°"),
        ("_hz", "Hz"),
        ("_pa", "Pa"),
        ("_kg", "kg"),
        ("_m", "m"),
        ("_n", "N"),
        ("_w", "W"),
        ("_s", "s"),
    ];
    UNITS
        .iter()
        .find(|(suffix, _)| key.ends_with(suffix))
        .map_or("", |(_, u)| u)
}

/// `--shard I/N`: shard `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl FromStr for Shard {
    type Err = GridError;

    fn from_str(text: &str) -> Result<Shard, GridError> {
        let bad = |reason: String| GridError {
            arg: "--shard".to_string(),
            text: text.to_string(),
            reason,
        };
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, e.g. 0/4".into()))?;
        let whole = |s: &str| s.trim().parse::<usize>().ok();
        let (Some(index), Some(count)) = (whole(i), whole(n)) else {
            return Err(bad("I and N must be whole numbers".into()));
        };
        if count == 0 {
            return Err(bad("N must be at least 1".into()));
        }
        if index >= count {
            return Err(bad(format!(
                "shard index {index} out of range 0..{} (I runs from 0 to N-1)",
                count - 1
            )));
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// The contiguous block of point indices of `0..points` this shard owns
    /// (blocks differ in size by at most one; empty when count > points).
    pub fn points(&self, points: usize) -> Range<usize> {
        // In u128: k · points cannot overflow.
        let at = |k: usize| (k as u128 * points as u128 / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }
}

/// The axes of a sweep: x, and y for a 2-D sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    pub axes: Vec<Axis>,
}

impl Grid {
    pub fn new(x: Axis, y: Option<Axis>) -> Result<Grid, GridError> {
        if let Some(y) = &y {
            if y.field == x.field {
                return Err(GridError {
                    arg: "--y".to_string(),
                    text: y.name.clone(),
                    reason: format!("sweeps the same field as --x ({})", x.field),
                });
            }
        }
        Ok(Grid {
            axes: std::iter::once(x).chain(y).collect(),
        })
    }

    pub fn nx(&self) -> usize {
        self.axes[0].n
    }

    pub fn ny(&self) -> usize {
        self.axes.get(1).map_or(1, |a| a.n)
    }

    pub fn points(&self) -> usize {
        self.nx() * self.ny()
    }

    /// The axis values of point `index`, in axis order.
    pub fn coordinates(&self, index: usize) -> Vec<f64> {
        let (ix, iy) = (index % self.nx(), index / self.nx());
        self.axes
            .iter()
            .zip([ix, iy])
            .map(|(a, i)| a.value(i))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        let e = Axis::parse("--x", text).unwrap_err().to_string();
        assert!(!e.contains('\n'));
        e
    }

    #[test]
    fn parses_axes() {
        let a = Axis::parse("--x", "k_alpha_nm_per_rad=1e-4..1e-2:3:log").unwrap();
        assert_eq!(a.field, "hinge.k_alpha_nm_per_rad");
        let v = a.values();
        assert_eq!((v.len(), v[0], v[2]), (3, 1e-4, 1e-2));
        assert!((a.value(1) - 1e-3).abs() < 1e-17);
        assert_eq!(a.label(), "root pitch stiffness k_α (N·m/rad)");
        let b = Axis::parse("--y", "wing.youngs_modulus_pa=1e8..1e9:4").unwrap();
        assert_eq!(b.field, "wing.youngs_modulus_pa");
        assert_eq!(b.scale, Scale::Linear);
        assert_eq!(b.values(), vec![1e8, 4e8, 7e8, 1e9]);
        assert_eq!(b.label(), "wing.youngs_modulus_pa (Pa)");
    }

    #[test]
    fn bad_axes_say_what_is_wrong() {
        for (text, needle) in [
            (
                "amplitude_deg=30..60:1",
                "N = 1: a range needs at least 2 points",
            ),
            ("amplitude_deg=60..30:3", "MIN = 60 must be below MAX = 30"),
            ("amplitude_deg=30..30:3", "MIN = 30 must be below MAX = 30"),
            (
                "k_phi_nm_per_rad=0..1:3:log",
                "a log range needs MIN > 0 (got 0)",
            ),
            (
                "k_phi_nm_per_rad=-1..1:3:log",
                "a log range needs MIN > 0 (got -1)",
            ),
            ("k_phi_nm_per_rad=1..2:3:cubic", "unknown scale `cubic`"),
            ("k_phi_nm_per_rad=1..2", "expected VAR=MIN..MAX:N"),
            ("k_phi_nm_per_rad=1-2:3", "expected VAR=MIN..MAX:N"),
            ("k_phi_nm_per_rad=a..2:3", "MIN `a` is not a finite number"),
            (
                "k_phi_nm_per_rad=1..inf:3",
                "MAX `inf` is not a finite number",
            ),
            ("k_phi_nm_per_rad=1..2:x", "N `x` is not a whole number"),
            ("k_phi_nm_per_rad=1..2:3:log:z", "expected VAR=MIN..MAX:N"),
            (
                "k_beta=1..2:3",
                "unknown variable `k_beta`: use one of k_alpha_nm_per_rad",
            ),
        ] {
            let e = err(text);
            assert!(e.starts_with(&format!("--x {text}: ")), "{e}");
            assert!(e.contains(needle), "{text}: {e}");
        }
    }

    #[test]
    fn shards_partition_the_points() {
        for points in [0, 1, 7, 12, 100] {
            for count in 1..=9 {
                let mut seen = Vec::new();
                for index in 0..count {
                    seen.extend(Shard { index, count }.points(points));
                }
                assert_eq!(seen, (0..points).collect::<Vec<_>>(), "{points} / {count}");
            }
        }
        assert_eq!(Shard { index: 1, count: 3 }.points(10), 3..6);
        let last = Shard {
            index: usize::MAX - 1,
            count: usize::MAX,
        };
        assert_eq!(last.points(10_000_000_000), 9_999_999_999..10_000_000_000);
        assert_eq!(
            "2/3".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 3 }
        );
        for (text, needle) in [
            ("3/3", "shard index 3 out of range 0..2"),
            ("0/0", "N must be at least 1"),
            ("1", "expected I/N"),
            ("a/2", "whole numbers"),
        ] {
            let e = text.parse::<Shard>().unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("--shard {text}: ")) && e.contains(needle),
                "{e}"
            );
        }
    }

    #[test]
    fn points_run_along_rows_and_axes_differ() {
        let x = Axis::parse("--x", "amplitude_deg=30..60:5").unwrap();
        let y = Axis::parse("--y", "frequency_hz=20..30:3").unwrap();
        let grid = Grid::new(x, Some(y)).unwrap();
        assert_eq!(grid.points(), 15);
        assert_eq!(grid.coordinates(7), vec![45.0, 25.0]);
        let same = Axis::parse("--y", "amplitude_deg=1..2:2").unwrap();
        let x = grid.axes[0].clone();
        assert!(Grid::new(x, Some(same))
            .unwrap_err()
            .to_string()
            .contains("same field"));
    }
}
