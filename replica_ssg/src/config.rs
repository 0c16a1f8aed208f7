//! What every command's configuration shares: the error of a command-line value that does not
//! validate, and the standard output writer commands print through.
//!
//! Each command module has a raw clap struct `XArgs` (what the user typed, defaults filled in by
//! clap from the module's `pub const DEFAULT_...`) and a plain validated `XConfig` (no clap
//! types) built from it with `TryFrom`; the command runs on the config. Programmatic callers
//! such as `demo` and the tests build configs directly.

use std::io::Write;

use schema::LabelCategories;
use schema::splits::Split;

/// A command-line value that does not validate: which argument, and what was expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{argument}: expected {expected}")]
pub struct ConfigError {
    /// The argument as given, e.g. `--hfov 190`.
    pub argument: String,
    /// What was expected, e.g. `degrees in (0, 180)`.
    pub expected: String,
}

impl ConfigError {
    /// An error for `argument` (as given) and what was `expected`.
    pub fn new(argument: impl Into<String>, expected: impl Into<String>) -> Self {
        Self {
            argument: argument.into(),
            expected: expected.into(),
        }
    }
}

/// Standard output, locked, for a command's report. Writes return their errors (a closed pipe
/// is an `io::Error` of kind `BrokenPipe`, which the binary turns into a quiet exit with 141);
/// call `flush` before returning so that a late error is not lost.
#[must_use]
pub fn stdout() -> impl Write {
    std::io::stdout().lock()
}

/// `--split` of the commands that work on the test or the validation split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SplitArg {
    /// `test_scans.txt` (and `2DSG/test.json`).
    #[value(name = "test")]
    Test,
    /// `validation_scans.txt` (and `2DSG/val.json`).
    #[value(name = "val")]
    Val,
}

impl From<SplitArg> for Split {
    fn from(split: SplitArg) -> Self {
        match split {
            SplitArg::Test => Self::Test,
            SplitArg::Val => Self::Validation,
        }
    }
}

/// `--label-categories` of `fross` and `eval`: the dataset and label set
/// ([`LabelCategories`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum LabelCategoriesArg {
    /// ReplicaSSG: `2DSG/`, `ReplicaSSG/`, Visual Genome classes and predicates.
    #[default]
    #[value(name = "replica")]
    Replica,
    /// 3RScan + 3DSSG: `2DSG20/`, `3DSSG_subset/`, the 20 ScanNet classes and 7 predicates,
    /// rendered depth, images turned a quarter (docs/3rscan.md section 7).
    #[value(name = "scannet")]
    Scannet,
}

impl From<LabelCategoriesArg> for LabelCategories {
    fn from(categories: LabelCategoriesArg) -> Self {
        match categories {
            LabelCategoriesArg::Replica => Self::Replica,
            LabelCategoriesArg::Scannet => Self::Scannet,
        }
    }
}
