//! Helpers for the workspace integration tests: where the fixtures are, copying a fixture
//! dataset into a temporary root (tests never write into `tests/fixtures/`), and running
//! `replica-ssg` command lines in-process or as the real binary.
#![warn(missing_docs)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser as _;

pub mod golden;
pub mod module_graph;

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

/// A fresh copy of the fixture dataset ([`fixture_dataset`]) with its `2DSG/` exported by
/// `export-2dsg`; returns it and its root as a command-line argument.
///
/// # Errors
/// Any IO error, or a failing `export-2dsg`.
pub fn exported_fixture() -> anyhow::Result<(tempfile::TempDir, String)> {
    let dataset = fixture_dataset()?;
    let root = dataset.path().display().to_string();
    run_cli(["export-2dsg", "--dataset", &root])?;
    Ok((dataset, root))
}

/// Runs `fross --dataset ROOT --split test ARGS... --out OUT` in-process (`args` choose the
/// input, `--gt-2dsg` or `--predictions FILE`, and any option).
///
/// # Errors
/// The command's error.
pub fn fross_test_split(root: &str, args: &[&str], out: &Path) -> anyhow::Result<ExitCode> {
    let out = out.display().to_string();
    let mut line = vec!["fross", "--dataset", root, "--split", "test"];
    line.extend_from_slice(args);
    line.extend_from_slice(&["--out", &out]);
    run_cli(line)
}

/// Runs `slam import --dataset ROOT --scene SCENE --trajectory TRAJECTORY ARGS...` in-process.
///
/// # Errors
/// The command's error.
pub fn slam_import(
    root: &str,
    scene: &str,
    trajectory: &Path,
    args: &[&str],
) -> anyhow::Result<ExitCode> {
    let trajectory = trajectory.display().to_string();
    let mut line = vec![
        "slam",
        "import",
        "--dataset",
        root,
        "--scene",
        scene,
        "--trajectory",
        &trajectory,
    ];
    line.extend_from_slice(args);
    run_cli(line)
}

/// On a 3RScan root: `labels 3dssg-to-scannet` (`3DSSG_subset/relationships20.json`), then
/// `export-2dsg --label-set scannet20` (`2DSG20/`), in-process.
///
/// # Errors
/// The first command's error.
pub fn scannet_labels_and_export(root: &str) -> anyhow::Result<()> {
    run_cli(["labels", "3dssg-to-scannet", "--dataset", root])?;
    run_cli(["export-2dsg", "--dataset", root, "--label-set", "scannet20"])?;
    Ok(())
}

/// Runs `eval --dataset ROOT --split test --predictions PREDICTIONS ARGS...` in-process.
///
/// # Errors
/// The command's error.
pub fn eval_test_split(root: &str, predictions: &Path, args: &[&str]) -> anyhow::Result<ExitCode> {
    let predictions = predictions.display().to_string();
    let mut line = vec![
        "eval",
        "--dataset",
        root,
        "--split",
        "test",
        "--predictions",
        &predictions,
    ];
    line.extend_from_slice(args);
    run_cli(line)
}

/// Every file of the folder `dir` (not its subfolders' files) with its bytes, by name.
///
/// # Errors
/// The folder or one of its files cannot be read.
pub fn folder_bytes(dir: &Path) -> anyhow::Result<BTreeMap<String, Vec<u8>>> {
    use anyhow::Context as _;
    let mut files = BTreeMap::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))? {
        let path = entry
            .with_context(|| format!("listing {}", dir.display()))?
            .path();
        let bytes = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
        let name = path
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        files.insert(name, bytes);
    }
    Ok(files)
}

/// Reads the JSON file `path`, changes it with `edit` and writes it back, pretty-printed (one
/// value per line, so that a parse error names a line of its own) or on one line.
///
/// # Errors
/// Unreadable file, invalid JSON, or a failed write.
pub fn edit_json(
    path: &Path,
    pretty: bool,
    edit: impl FnOnce(&mut serde_json::Value),
) -> anyhow::Result<()> {
    use anyhow::Context as _;
    let mut value = read_json(path)?;
    edit(&mut value);
    let text = if pretty {
        serde_json::to_string_pretty(&value)?
    } else {
        serde_json::to_string(&value)?
    };
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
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
