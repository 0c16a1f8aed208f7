//! `replica-ssg validate --dataset ROOT [--json]`: checks the annotations of a dataset against
//! the class mapping, the scenes (and their `info_semantic.json` when present) and the published
//! annotator's rules, and prints a report per scene.
//!
//! `ROOT` is a dataset root (`ROOT/ReplicaSSG/...`, `ROOT/data/<scene>/...`) or a folder that
//! directly holds the annotation files, such as the vendored `replica_ssg/data`.
//!
//! Errors (exit code 1): a missing or unreadable `objects.json`, `relationships.json` or mapping
//! (or any unreadable file), a scene listed twice, duplicate object ids, relationship ids that
//! are not objects of their scene or are labelled `unknown` or whose class maps to no Visual
//! Genome class, unknown predicates, predicate indices disagreeing with their names, duplicate
//! triplets, ids missing from `info_semantic.json` or `objects.json` disagreeing with it, split
//! scenes without objects or relationships, mapping targets that are not Visual Genome classes.
//! Warnings: missing inverses (`near` without its swapped pair, `above` without `under`),
//! relationships of an object with itself, Replica classes missing from the mapping, split
//! scenes without trajectory, scenes in several splits or in none, object ids not `0..n` in
//! order, missing trajectory or split files, trajectories under 2 keyframes, non-unit rotations.

mod checks;

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use schema::DatasetLayout;

use crate::config::ConfigError;

pub use checks::{
    DatasetAnnotations, Finding, FindingKind, SceneSummary, Severity, ValidationReport,
    build_report, check_annotations, load_annotations, validate,
};

/// Default of `--max-per-kind`.
pub const DEFAULT_MAX_PER_KIND: usize = 20;

/// Arguments of `replica-ssg validate`.
#[derive(Debug, clap::Args)]
#[command(after_long_help = findings_help())]
pub struct ValidateArgs {
    /// Dataset root (with `ReplicaSSG/`), or a folder holding the annotation files directly
    /// (e.g. `replica_ssg/data`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Print the report as JSON (every finding) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Text report: show at most this many findings of one kind per scene (0: all).
    #[arg(long, default_value_t = DEFAULT_MAX_PER_KIND)]
    pub max_per_kind: usize,
    /// Exit with 1 on warnings too.
    #[arg(long)]
    pub deny_warnings: bool,
}

/// What `replica-ssg validate` checks and how it reports.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ValidateConfig {
    /// Dataset root, or a folder holding the annotation files directly.
    pub dataset: PathBuf,
    /// Print every finding as JSON instead of the text report.
    pub json: bool,
    /// Text report: at most this many findings of one kind per scene (0: all).
    pub max_per_kind: usize,
    /// Exit with 1 on warnings too.
    pub deny_warnings: bool,
}

impl ValidateConfig {
    /// The defaults for the dataset at `dataset`.
    #[must_use]
    pub fn new(dataset: impl Into<PathBuf>) -> Self {
        Self {
            dataset: dataset.into(),
            json: false,
            max_per_kind: DEFAULT_MAX_PER_KIND,
            deny_warnings: false,
        }
    }
}

impl TryFrom<ValidateArgs> for ValidateConfig {
    type Error = ConfigError;

    fn try_from(args: ValidateArgs) -> Result<Self, ConfigError> {
        Ok(Self {
            dataset: args.dataset,
            json: args.json,
            max_per_kind: args.max_per_kind,
            deny_warnings: args.deny_warnings,
        })
    }
}

/// Runs the command: prints the report on stdout; exit code 1 when errors are found (or
/// warnings, with `--deny-warnings`).
///
/// # Errors
/// When the dataset folder does not exist or stdout cannot be written.
pub fn run(args: &ValidateConfig) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.dataset.is_dir(),
        "dataset folder {} does not exist",
        args.dataset.display()
    );
    if !args.dataset.join("ReplicaSSG").exists()
        && schema::rscan::RscanLayout::looks_like(&args.dataset)
    {
        let failed =
            crate::commands::rscan::doctor::run(&args.dataset, args.json, args.deny_warnings)?;
        return Ok(if failed {
            ExitCode::FAILURE
        } else {
            ExitCode::SUCCESS
        });
    }
    let layout = DatasetLayout::detect(&args.dataset);
    let report = validate(&layout);
    let text = if args.json {
        let mut text =
            serde_json::to_string_pretty(&report).context("serialise the validation report")?;
        text.push('\n');
        text
    } else {
        format_report(&report, args.max_per_kind)
    };
    let mut out = crate::config::stdout();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .context("write the report to stdout")?;
    let failed = report.has_errors() || (args.deny_warnings && report.num_warnings > 0);
    Ok(if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// The list of finding kinds shown by `validate --help`: errors first, then warnings.
#[must_use]
pub fn findings_help() -> String {
    let mut out = String::from(
        "Findings (errors make the exit code 1; warnings too with --deny-warnings):\n",
    );
    for severity in [Severity::Error, Severity::Warning] {
        for kind in FindingKind::ALL {
            if kind.severity() == severity {
                let _ = writeln!(
                    out,
                    "  {:<7} {}: {}",
                    severity_name(severity),
                    kind.name(),
                    kind.description()
                );
            }
        }
    }
    out
}

fn severity_name(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

fn option_count(value: Option<usize>) -> String {
    value.map_or_else(|| "-".to_owned(), |count| count.to_string())
}

/// The human-readable report: a header, dataset-wide findings, one block per scene (a summary
/// line and its findings, at most `max_per_kind` of a kind, 0 for all), and the totals.
#[must_use]
pub fn format_report(report: &ValidationReport, max_per_kind: usize) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "dataset {} (annotations in {})",
        report.dataset.display(),
        report.annotations_dir.display()
    );
    let _ = writeln!(
        out,
        "scenes {}, relationships {}",
        report.scenes.len(),
        report.num_relationships
    );
    let write_findings = |out: &mut String, scene: Option<&str>| {
        let mut shown_of_kind: Option<(FindingKind, usize)> = None;
        let mine: Vec<&Finding> = report
            .findings
            .iter()
            .filter(|finding| finding.scene.as_deref() == scene)
            .collect();
        for (index, finding) in mine.iter().enumerate() {
            let shown = match shown_of_kind {
                Some((kind, count)) if kind == finding.kind => count + 1,
                _ => 1,
            };
            shown_of_kind = Some((finding.kind, shown));
            if max_per_kind > 0 && shown > max_per_kind {
                let last_of_kind = mine
                    .get(index + 1)
                    .is_none_or(|next| next.kind != finding.kind);
                if last_of_kind {
                    let _ = writeln!(
                        out,
                        "  ... and {} more {}",
                        shown - max_per_kind,
                        finding.kind.name()
                    );
                }
                continue;
            }
            let place = match (&finding.file, &finding.place) {
                (Some(file), Some(place)) => format!(" ({} {place})", file_name(file)),
                (Some(file), None) => format!(" ({})", file_name(file)),
                _ => String::new(),
            };
            let _ = writeln!(
                out,
                "  {:<7} {}: {}{place}",
                severity_name(finding.severity),
                finding.kind.name(),
                finding.message
            );
        }
    };
    if report
        .findings
        .iter()
        .any(|finding| finding.scene.is_none())
    {
        let _ = writeln!(out, "\ndataset-wide:");
        write_findings(&mut out, None);
    }
    let _ = writeln!(out);
    for scene in &report.scenes {
        let splits = if scene.splits.is_empty() {
            "no split".to_owned()
        } else {
            scene.splits.join("+")
        };
        let status = match (scene.num_errors, scene.num_warnings) {
            (0, 0) => "ok".to_owned(),
            (errors, warnings) => format!("errors {errors}, warnings {warnings}"),
        };
        let _ = writeln!(
            out,
            "{}: {splits}; objects {}, relationships {}, keyframes {}{}: {status}",
            scene.scene,
            option_count(scene.num_objects),
            option_count(scene.num_relationships),
            option_count(scene.num_keyframes),
            if scene.info_semantic_checked {
                ", ids checked against info_semantic.json"
            } else {
                ""
            },
        );
        write_findings(&mut out, Some(&scene.scene));
    }
    let _ = writeln!(
        out,
        "\nerrors {}, warnings {}",
        report.num_errors, report.num_warnings
    );
    for (kind, count) in &report.counts {
        let _ = writeln!(
            out,
            "  {:<7} {}: {count}",
            severity_name(kind.severity()),
            kind.name()
        );
    }
    out
}

fn file_name(path: &std::path::Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |name| name.to_string_lossy().into_owned(),
    )
}

#[cfg(test)]
mod tests;
