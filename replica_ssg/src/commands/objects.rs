//! `replica-ssg objects`: writes `ReplicaSSG/objects.json` from every scene's
//! `data/<scene>/habitat/info_semantic.json`, as the published `extract_objects.py`: one entry per
//! instance id `0 .. len(id_to_label) - 1`, labelled with the `class_name` of the object with that
//! id or `"unknown"`, ids as strings, scans in sorted scene order (the order of the published
//! file), with the published layout (indent 4, no trailing newline).
//!
//! An existing `objects.json` is merged: scans of scenes that are not regenerated are kept.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use schema::info_semantic::InfoSemantic;
use schema::objects::{ObjectsFile, ScanObjects};

use crate::config::ConfigError;

/// Arguments of `replica-ssg objects`.
#[derive(Debug, clap::Args)]
pub struct ObjectsArgs {
    /// Dataset root (with `data/<scene>/habitat/info_semantic.json`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Only these scenes (repeatable); default: every `data/<scene>` with an
    /// `habitat/info_semantic.json`.
    #[arg(long = "scene")]
    pub scenes: Vec<String>,
}

/// Which scenes' `objects.json` entries `replica-ssg objects` writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObjectsConfig {
    /// Dataset root (with `data/<scene>/habitat/info_semantic.json`).
    pub dataset: PathBuf,
    /// Only these scenes; empty: every `data/<scene>` with an `habitat/info_semantic.json`.
    pub scenes: Vec<String>,
}

impl TryFrom<ObjectsArgs> for ObjectsConfig {
    type Error = ConfigError;

    fn try_from(args: ObjectsArgs) -> Result<Self, ConfigError> {
        Ok(Self {
            dataset: args.dataset,
            scenes: args.scenes,
        })
    }
}

/// What [`write_objects`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ObjectsSummary {
    /// The file written.
    pub path: PathBuf,
    /// Scenes (re)generated from their `info_semantic.json`, with their number of ids.
    pub generated: Vec<(String, usize)>,
    /// Scenes of the existing file kept unchanged.
    pub kept: Vec<String>,
}

/// The scenes of `data/` that have a `habitat/info_semantic.json`, sorted (none when `data/`
/// does not exist).
///
/// # Errors
/// `data/` cannot be listed.
pub fn scenes_with_info_semantic(dataset_root: &Path) -> anyhow::Result<Vec<String>> {
    let layout = schema::DatasetLayout::new(dataset_root);
    let mut scenes = layout.scenes_on_disk()?;
    scenes.retain(|scene| layout.info_semantic_json(scene).is_file());
    Ok(scenes)
}

/// Writes `ReplicaSSG/objects.json` for `scenes` (every scene with an `info_semantic.json` when
/// empty), merged into the existing file, scans sorted by scene name.
///
/// # Errors
/// A missing or malformed `info_semantic.json` or existing `objects.json` (naming the file and
/// the JSON path), or a write failure.
pub fn write_objects(dataset_root: &Path, scenes: &[String]) -> anyhow::Result<ObjectsSummary> {
    let scenes = if scenes.is_empty() {
        scenes_with_info_semantic(dataset_root)?
    } else {
        scenes.to_vec()
    };
    if scenes.is_empty() {
        anyhow::bail!(
            "no scene with habitat/{} under {}",
            InfoSemantic::FILE_NAME,
            dataset_root.join("data").display()
        );
    }
    let mut generated = Vec::with_capacity(scenes.len());
    for scene in &scenes {
        let path = dataset_root
            .join("data")
            .join(scene)
            .join("habitat")
            .join(InfoSemantic::FILE_NAME);
        let info =
            InfoSemantic::read(&path).with_context(|| format!("objects of scene {scene}"))?;
        generated.push(ScanObjects::from_info_semantic(scene, &info));
    }

    let annotations_dir = dataset_root.join("ReplicaSSG");
    let path = annotations_dir.join(ObjectsFile::FILE_NAME);
    let existing = if path.exists() {
        ObjectsFile::read(&path).context("merging into the existing objects.json")?
    } else {
        ObjectsFile::default()
    };
    let mut summary = ObjectsSummary {
        path: path.clone(),
        ..ObjectsSummary::default()
    };
    let mut scans: Vec<ScanObjects> = Vec::with_capacity(existing.scans.len() + generated.len());
    for scan in existing.scans {
        if !generated.iter().any(|new| new.scan == scan.scan) {
            summary.kept.push(scan.scan.clone());
            scans.push(scan);
        }
    }
    summary.generated = generated
        .iter()
        .map(|scan| (scan.scan.clone(), scan.objects.len()))
        .collect();
    scans.extend(generated);
    scans.sort_by(|a, b| a.scan.cmp(&b.scan));

    std::fs::create_dir_all(&annotations_dir)
        .with_context(|| format!("cannot create {}", annotations_dir.display()))?;
    ObjectsFile { scans }.write(&path)?;
    Ok(summary)
}

/// Runs the command.
///
/// # Errors
/// See [`write_objects`].
pub fn run(args: &ObjectsConfig) -> anyhow::Result<()> {
    let start = Instant::now();
    let summary = write_objects(&args.dataset, &args.scenes)?;
    let mut out = crate::config::stdout();
    for (scene, ids) in &summary.generated {
        writeln!(out, "  {scene}: {ids} instance ids")?;
    }
    if !summary.kept.is_empty() {
        writeln!(
            out,
            "  kept from the existing file: {}",
            summary.kept.join(", ")
        )?;
    }
    writeln!(
        out,
        "objects: wrote {} in {:.2} s",
        summary.path.display(),
        start.elapsed().as_secs_f64()
    )?;
    out.flush()?;
    Ok(())
}
