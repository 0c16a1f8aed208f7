//! Helpers for the workspace integration tests: where the fixtures are, copying a fixture
//! dataset into a temporary root (tests never write into `tests/fixtures/`), and running
//! `replica-ssg` command lines in-process or as the real binary.
#![warn(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser as _;

/// The `tests/` crate folder.
#[must_use]
pub fn tests_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `tests/fixtures/fross`: the golden fixture dataset (read-only).
#[must_use]
pub fn fross_fixture() -> PathBuf {
    tests_dir().join("fixtures").join("fross")
}

/// `replica_ssg/data`: the published annotation files.
#[must_use]
pub fn published_data() -> PathBuf {
    tests_dir().join("..").join("replica_ssg").join("data")
}

/// Copies the folder `from` into `to` (created), recursively, keeping the files for which
/// `keep(path relative to from)` is true. Returns the number of files copied.
///
/// # Errors
/// Any IO error, with the path involved.
pub fn copy_tree(from: &Path, to: &Path, keep: &dyn Fn(&Path) -> bool) -> anyhow::Result<usize> {
    fn walk(
        root: &Path,
        dir: &Path,
        to: &Path,
        keep: &dyn Fn(&Path) -> bool,
    ) -> anyhow::Result<usize> {
        use anyhow::Context as _;
        let mut copied = 0;
        let entries =
            std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?;
        for entry in entries {
            let entry = entry.with_context(|| format!("cannot list {}", dir.display()))?;
            let path = entry.path();
            let relative = path.strip_prefix(root).context("path under the root")?;
            if path.is_dir() {
                copied += walk(root, &path, to, keep)?;
            } else if keep(relative) {
                let target = to.join(relative);
                if let Some(parent) = target.parent() {
                    std::fs::create_dir_all(parent)
                        .with_context(|| format!("cannot create {}", parent.display()))?;
                }
                std::fs::copy(&path, &target).with_context(|| {
                    format!("cannot copy {} to {}", path.display(), target.display())
                })?;
                copied += 1;
            }
        }
        Ok(copied)
    }
    std::fs::create_dir_all(to)?;
    walk(from, from, to, keep)
}

/// A fresh temporary dataset root holding a copy of the fixture dataset `tests/fixtures/fross`
/// without its `2DSG/` and `reference/` folders (the outputs the tests regenerate and compare).
///
/// # Errors
/// Any IO error.
pub fn fixture_dataset() -> anyhow::Result<tempfile::TempDir> {
    let temp = tempfile::tempdir()?;
    copy_tree(&fross_fixture(), temp.path(), &|relative| {
        !(relative.starts_with("2DSG") || relative.starts_with("reference"))
    })?;
    Ok(temp)
}

/// Parses `args` (without the program name) as a `replica-ssg` command line and runs it
/// in-process through [`replica_ssg::run`].
///
/// # Errors
/// A command line that does not parse (clap's message), or the command's error.
pub fn run_cli<I, S>(args: I) -> anyhow::Result<ExitCode>
where
    I: IntoIterator<Item = S>,
    S: Into<std::ffi::OsString> + Clone,
{
    let argv = std::iter::once(std::ffi::OsString::from("replica-ssg"))
        .chain(args.into_iter().map(Into::into));
    let cli = replica_ssg::cli::Cli::try_parse_from(argv)?;
    replica_ssg::run(cli)
}

/// The error message chain of a failed command (`{:#}`), or a panic-free description when the
/// command unexpectedly succeeded.
#[must_use]
pub fn error_text(result: anyhow::Result<ExitCode>) -> String {
    match result {
        Ok(code) => format!("unexpected success ({code:?})"),
        Err(error) => schema::error::display_chain(error.as_ref()),
    }
}

/// Reads a JSON file.
///
/// # Errors
/// Unreadable file or invalid JSON.
pub fn read_json(path: &Path) -> anyhow::Result<serde_json::Value> {
    use anyhow::Context as _;
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_slice(&bytes).with_context(|| format!("invalid JSON in {}", path.display()))
}
