//! Why an evaluation gave no usable values (a failed point is infeasible).

use std::fmt;

use serde::{Deserialize, Serialize};

/// Why one evaluation failed, as [`Record::outcome`](super::Record) keeps
/// it. Written and read as its text (`Display`), e.g. in the history files.
/// Equal when the same failure with the same value (bit for bit; any NaN
/// equals any NaN, so a replayed history equals the original).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(into = "String", from = "String")]
pub enum Failure {
    /// The problem's own error (for the wing: the simulation diverged or
    /// found no periodic state), by its text.
    Problem(String),
    /// The evaluation panicked.
    Panicked,
    /// The objective is NaN or infinite.
    NonFiniteObjective(f64),
    /// A constraint value is NaN or infinite.
    NonFiniteConstraint(f64),
    /// The problem returned `got` constraint values instead of `expected`.
    ConstraintCount {
        /// Values returned.
        got: usize,
        /// The problem's `num_constraints`.
        expected: usize,
    },
}

impl PartialEq for Failure {
    fn eq(&self, other: &Failure) -> bool {
        use Failure::*;
        match (self, other) {
            (Problem(a), Problem(b)) => a == b,
            (Panicked, Panicked) => true,
            (NonFiniteObjective(a), NonFiniteObjective(b))
            | (NonFiniteConstraint(a), NonFiniteConstraint(b)) => {
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
            }
            (
                ConstraintCount { got, expected },
                ConstraintCount {
                    got: g,
                    expected: e,
                },
            ) => got == g && expected == e,
            _ => false,
        }
    }
}

const PANICKED: &str = "evaluation panicked";
const OBJECTIVE: &str = "non-finite objective ";
const CONSTRAINT: &str = "non-finite constraint value ";

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Problem(text) => f.write_str(text),
            Failure::Panicked => f.write_str(PANICKED),
            Failure::NonFiniteObjective(v) => write!(f, "{OBJECTIVE}{v}"),
            Failure::NonFiniteConstraint(v) => write!(f, "{CONSTRAINT}{v}"),
            Failure::ConstraintCount { got, expected } => {
                write!(f, "{got} constraint values returned, expected {expected}")
            }
        }
    }
}

impl From<Failure> for String {
    fn from(f: Failure) -> String {
        f.to_string()
    }
}

impl From<String> for Failure {
    /// The failure a text (a recorded [`Display`](fmt::Display)) names:
    /// the runner's own forms, else the problem's error.
    fn from(text: String) -> Failure {
        let number = |rest: &str| rest.parse::<f64>().ok();
        let count = || {
            let (got, rest) = text.split_once(" constraint values returned, expected ")?;
            Some(Failure::ConstraintCount {
                got: got.parse().ok()?,
                expected: rest.parse().ok()?,
            })
        };
        if text == PANICKED {
            Failure::Panicked
        } else if let Some(v) = text.strip_prefix(OBJECTIVE).and_then(number) {
            Failure::NonFiniteObjective(v)
        } else if let Some(v) = text.strip_prefix(CONSTRAINT).and_then(number) {
            Failure::NonFiniteConstraint(v)
        } else {
            count().unwrap_or(Failure::Problem(text))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Failure;

    /// Every failure reads back from its text as itself (the journal of a
    /// resumed run stores the text).
    #[test]
    fn text_round_trips() {
        for f in [
            Failure::Problem("Newton-Raphson failed, \"badly\"".into()),
            Failure::Panicked,
            Failure::NonFiniteObjective(f64::INFINITY),
            Failure::NonFiniteConstraint(-f64::INFINITY),
            Failure::ConstraintCount { got: 1, expected: 2 },
        ] {
            assert_eq!(Failure::from(f.to_string()), f);
        }
        let nan = Failure::NonFiniteObjective(f64::NAN);
        assert_eq!(Failure::from(nan.to_string()), nan);
    }
}
