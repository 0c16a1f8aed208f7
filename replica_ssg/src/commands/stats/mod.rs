//! `replica-ssg stats`: what a dataset holds, per split and per scene: objects per Visual Genome
//! class (and Replica classes that map to none), relationships per predicate, objects in
//! relationships, relationships per object, pairs annotated both ways; and from rendered
//! sequences, when present: frames, boxes per frame, frames seeing each annotated object and
//! relationship, box areas. A readable summary, `--json`, and with `--out DIR`: `stats.json`,
//! `stats.csv` (`schema::dataset_stats`) and PNG + SVG plots. Definitions: `docs/dataset-stats.md`.

pub mod count;
mod plots;
mod summary;

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use schema::dataset_stats::{self, DatasetStats, GroupStats, NamedStats};
use schema::layout::DatasetLayout;
use schema::mapping::ClassMapping;
use schema::objects::ObjectsFile;
use schema::relationships::RelationshipsFile;
use schema::sequence::SequenceInfo;
use schema::splits::{SceneList, Split};

use crate::commands::export_2dsg::list_box_files;

/// Which splits `stats` counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SplitChoice {
    /// `test_scans.txt`.
    #[value(name = "test")]
    Test,
    /// `validation_scans.txt`.
    #[value(name = "val")]
    Val,
    /// Every split list (train, val, test).
    #[value(name = "all")]
    All,
}

/// The default `--split`.
pub const DEFAULT_SPLIT: SplitChoice = SplitChoice::All;

/// Arguments of `replica-ssg stats`.
#[derive(Clone, Debug, clap::Args)]
pub struct StatsArgs {
    /// Dataset root (holding `ReplicaSSG/`, and `data/<scene>/sequence/` when rendered), or a
    /// folder holding the annotation files directly such as `replica_ssg/data`.
    #[arg(long)]
    pub dataset: PathBuf,
    /// Which splits to count.
    #[arg(long, value_enum, default_value_t = DEFAULT_SPLIT)]
    pub split: SplitChoice,
    /// Write `stats.json`, `stats.csv` and the plots (PNG and SVG) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the statistics as JSON instead of the summary.
    #[arg(long)]
    pub json: bool,
}

/// The validated configuration of `stats`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StatsConfig {
    /// Dataset root or annotation folder.
    pub dataset: PathBuf,
    /// The splits counted, in train, val, test order.
    pub splits: Vec<Split>,
    /// The name of the selection (`test`, `val`, `all`).
    pub selection: String,
    /// Output folder of the files and plots.
    pub out: Option<PathBuf>,
    /// JSON on stdout.
    pub json: bool,
}

impl From<StatsArgs> for StatsConfig {
    fn from(args: StatsArgs) -> Self {
        let (splits, selection) = match args.split {
            SplitChoice::Test => (vec![Split::Test], "test"),
            SplitChoice::Val => (vec![Split::Validation], "val"),
            SplitChoice::All => (Split::ALL.to_vec(), "all"),
        };
        Self {
            dataset: args.dataset,
            splits,
            selection: selection.to_owned(),
            out: args.out,
            json: args.json,
        }
    }
}

/// Counts the dataset.
///
/// # Errors
/// A missing or malformed annotation file, `_info.txt` or `bb.txt` (naming the file and the
/// place); a missing split list of a split asked for by name.
pub fn compute(config: &StatsConfig) -> anyhow::Result<DatasetStats> {
    let layout = DatasetLayout::detect(&config.dataset);
    let mapping = ClassMapping::read(&layout.mapping_json())?;
    let objects = ObjectsFile::read(&layout.objects_json())?;
    let relationships = RelationshipsFile::read(&layout.relationships_json())?;
    let mut stats = DatasetStats {
        format: dataset_stats::FORMAT.to_owned(),
        version: dataset_stats::VERSION,
        selection: config.selection.clone(),
        total: GroupStats::default(),
        splits: Vec::new(),
        scenes: Vec::new(),
    };
    for &split in &config.splits {
        let path = layout.split_file(split);
        let list = if path.exists() || config.splits.len() == 1 {
            SceneList::read(&path)?
        } else {
            // `all` with a split list missing (ReplicaSSG ships an empty train list; a generated
            // dataset may have none): an empty split.
            SceneList::default()
        };
        if list.scenes.is_empty() {
            continue;
        }
        let mut split_stats = GroupStats::default();
        for scene in &list.scenes {
            let scene_stats = scene_stats(&layout, scene, &mapping, &objects, &relationships)?;
            split_stats.add(&scene_stats);
            stats.scenes.push(NamedStats {
                name: scene.clone(),
                split: split.short_name().to_owned(),
                stats: scene_stats,
            });
        }
        stats.total.add(&split_stats);
        stats.splits.push(NamedStats {
            name: split.short_name().to_owned(),
            split: split.short_name().to_owned(),
            stats: split_stats,
        });
    }
    Ok(stats)
}

/// The counts of one scene, with its sequence's when `data/<scene>/sequence/_info.txt` exists.
fn scene_stats(
    layout: &DatasetLayout,
    scene: &str,
    mapping: &ClassMapping,
    objects: &ObjectsFile,
    relationships: &RelationshipsFile,
) -> anyhow::Result<GroupStats> {
    let scan_objects = objects.scan(scene);
    let scan_relationships = relationships
        .scan(scene)
        .map_or(&[][..], |r| r.relationships.as_slice());
    let mut stats = count::annotation_stats(scan_objects, scan_relationships, mapping);
    let info_path = layout.info_txt(scene);
    if info_path.is_file() {
        // Read for validation: a malformed `_info.txt` is an error here as everywhere.
        SequenceInfo::read(&info_path)?;
        let mut counter = count::SequenceCounter::new(scan_objects, scan_relationships, mapping);
        for (_, _, path) in list_box_files(&layout.sequence_dir(scene))? {
            counter.add_frame(&schema::sequence::read_boxes(&path)?);
        }
        stats.sequences = Some(counter.finish());
    }
    Ok(stats)
}

/// Writes `stats.json`, `stats.csv` and the plots into `dir`; returns the files written.
///
/// # Errors
/// A file that cannot be written, naming it.
pub fn write_outputs(stats: &DatasetStats, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let json = dir.join("stats.json");
    stats.write_json(&json)?;
    let csv = dir.join("stats.csv");
    stats.write_csv(&csv)?;
    let mut written = vec![json, csv];
    written.extend(plots::write_plots(stats, dir)?);
    Ok(written)
}

/// Runs the command: prints the summary (or the JSON) and writes the files of `--out`.
///
/// # Errors
/// As [`compute`] and [`write_outputs`].
pub fn run(config: &StatsConfig) -> anyhow::Result<()> {
    let stats = compute(config)?;
    if config.json {
        print!("{}", stats.to_json_string());
    } else {
        print!("{}", summary::summary(&stats, &config.dataset));
    }
    if let Some(dir) = &config.out {
        let written = write_outputs(&stats, dir)?;
        if !config.json {
            println!(
                "wrote {} files to {} (stats.json, stats.csv, plots as PNG and SVG)",
                written.len(),
                dir.display()
            );
        }
    }
    Ok(())
}
