//! [`ProblemError`]: why a problem file or an override was rejected.

use crate::params::ParamError;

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
