//! `replica-ssg export-2dsg`: the per-frame ground-truth 2D scene graphs of a dataset,
//! `2DSG/{train,val,test}.json` (COCO detection files) and `2DSG/rel.json`, from every rendered
//! sequence's `frame-XXXXXX.bb.txt`.
//!
//! The semantics are the published `boxes2coco.py` (docs/replicassg-formats.md, "2D scene graphs"):
//! scenes are the folders of `data/` in sorted order, each in the first split list that names it
//! (train, validation, test; folders in none are skipped); image ids and annotation ids run from 0
//! over all scenes; a box goes in when its object's label maps to a Visual Genome class and its
//! area `w * h` (`w = x2 - x1`, `h = y2 - y1`) is at least the minimum area (published: 1); a scene
//! relationship goes into a frame when both its ends are annotated there and its predicate is a
//! Visual Genome predicate. The output is byte-identical to the published files.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use schema::coco::{CocoAnnotation, CocoFile, CocoImage, FrameRelationship, RelFile};
use schema::error::SchemaError;
use schema::layout::DatasetLayout;
use schema::mapping::ClassMapping;
use schema::objects::ObjectsFile;
use schema::relationships::RelationshipsFile;
use schema::sequence::SequenceInfo;
use schema::splits::{SceneList, Split};

use crate::config::ConfigError;

/// Arguments of `replica-ssg export-2dsg`.
#[derive(Debug, clap::Args)]
pub struct Export2dsgArgs {
    /// Dataset root (with `ReplicaSSG/` and `data/<scene>/sequence/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Boxes whose area `w * h` in pixels (`w = x2 - x1`, `h = y2 - y1`) is below this are left
    /// out. The published export drops `w * h < 1`.
    #[arg(long, default_value_t = DEFAULT_MIN_BOX_AREA)]
    pub min_box_area: f64,
    /// `replicassg`: `2DSG/` of a ReplicaSSG root; `scannet20`: `2DSG20/` of a 3RScan root
    /// with the 20 ScanNet classes (FROSS's `boxes2coco.py --label_categories scannet`).
    #[arg(long, value_enum, default_value_t = LabelSet::Replicassg)]
    pub label_set: LabelSet,
}

/// The label set (and dataset kind) of an export.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LabelSet {
    /// ReplicaSSG: Visual Genome classes and predicates, `2DSG/`.
    #[value(name = "replicassg")]
    Replicassg,
    /// 3RScan + 3DSSG: the 20 ScanNet classes and 7 predicates, `2DSG20/`.
    #[value(name = "scannet20")]
    Scannet20,
}

/// Default of `--min-box-area`, pixels: the published export drops `w * h < 1`.
pub const DEFAULT_MIN_BOX_AREA: f64 = 1.0;

/// The area `w * h` of a `bb.txt` box as the 2D scene graphs count it: `w = x2 - x1`,
/// `h = y2 - y1` (the published export's width, one less than the pixel count).
#[must_use]
pub fn box_area(bb: &schema::sequence::InstanceBox) -> u64 {
    // `read_boxes` guarantees x1 <= x2 and y1 <= y2.
    u64::from(bb.x2 - bb.x1) * u64::from(bb.y2 - bb.y1)
}

/// Options of [`export_2dsg`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Export2dsgOptions {
    /// Boxes with `w * h` below this (pixels) are left out (published: 1).
    pub min_box_area: f64,
}

impl Default for Export2dsgOptions {
    fn default() -> Self {
        Self {
            min_box_area: DEFAULT_MIN_BOX_AREA,
        }
    }
}

/// What `replica-ssg export-2dsg` exports.
#[derive(Clone, Debug, PartialEq)]
pub struct Export2dsgConfig {
    /// Dataset root (with `ReplicaSSG/` and `data/<scene>/sequence/`).
    pub dataset: PathBuf,
    /// How boxes are selected.
    pub options: Export2dsgOptions,
    /// ReplicaSSG (`2DSG/`) or 3DSSG with the 20 ScanNet classes (`2DSG20/`).
    pub label_set: LabelSet,
}

impl TryFrom<Export2dsgArgs> for Export2dsgConfig {
    type Error = ConfigError;

    fn try_from(args: Export2dsgArgs) -> Result<Self, ConfigError> {
        if !args.min_box_area.is_finite() {
            return Err(ConfigError::new(
                format!("--min-box-area {}", args.min_box_area),
                "a finite number of pixels",
            ));
        }
        Ok(Self {
            dataset: args.dataset,
            options: Export2dsgOptions {
                min_box_area: args.min_box_area,
            },
            label_set: args.label_set,
        })
    }
}

/// What went wrong in [`export_2dsg`]. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum Export2dsgError {
    /// A dataset file is missing or malformed (the message names the file and the line or JSON
    /// path), or an output file cannot be written.
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// A folder could not be listed.
    #[error("cannot list {}", path.display())]
    List {
        /// The folder.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// A scene of a split has no entry in `objects.json`, so its boxes cannot be labelled.
    #[error("no scan {scene:?} (a scene of the {split} split) in {}", path.display())]
    SceneWithoutObjects {
        /// `objects.json`.
        path: PathBuf,
        /// The scene.
        scene: String,
        /// Its split.
        split: Split,
    },
    /// The minimum box area is not a finite number.
    #[error("the minimum box area must be a finite number, found {0}")]
    BadMinimumArea(f64),
    /// A scene is named by two split lists: its frames would go into the first one only.
    #[error(
        "scene {scene:?} is listed in {} and in {} (a scene belongs to one split)",
        first.display(),
        second.display()
    )]
    SceneInSeveralSplits {
        /// The scene.
        scene: String,
        /// The first split list naming it.
        first: PathBuf,
        /// The second.
        second: PathBuf,
    },
    /// A relationship names an instance id that is not an object of its scene in
    /// `objects.json`: it could never be exported.
    #[error(
        "{}: $.scans[{scan_index}].relationships[{index}]: instance id {id} is not an object of scan {scene:?} in {}",
        relationships.display(),
        objects.display()
    )]
    RelationshipToUnknownId {
        /// `relationships.json`.
        relationships: PathBuf,
        /// `objects.json`.
        objects: PathBuf,
        /// The scene.
        scene: String,
        /// Index of the scan in `relationships.json`.
        scan_index: usize,
        /// Index of the relationship in its scan.
        index: usize,
        /// The unknown id.
        id: u32,
    },
}

fn split_index(split: Split) -> usize {
    match split {
        Split::Train => 0,
        Split::Validation => 1,
        Split::Test => 2,
    }
}

/// Counts of one split of an export.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SplitSummary {
    /// Scenes, in export order.
    pub scenes: Vec<String>,
    /// Images (frames).
    pub images: usize,
    /// Annotations (boxes).
    pub annotations: usize,
    /// Per-image relationships.
    pub relationships: usize,
}

/// What [`export_2dsg`] wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Export2dsgSummary {
    /// Per split, in [`Split::ALL`] order.
    pub splits: [SplitSummary; 3],
    /// Scenes named by a split list without a `data/<scene>` folder (left out, like the
    /// published export).
    pub missing_scenes: Vec<String>,
    /// Folders of `data/` named by no split list (left out).
    pub unlisted_folders: Vec<String>,
    /// Boxes whose instance id has no entry in the scene's `objects.json` list (left out).
    pub boxes_of_unlisted_ids: usize,
    /// Relationships whose predicate is not in the mapping's `VisualGenome_rel` (left out, as
    /// the published export does, with a warning).
    pub relationships_of_unknown_predicates: usize,
    /// Per exported scene with frames of `_info.txt` (`0..m_frames.size`) that have no
    /// `bb.txt`: the scene, how many, and the first of them (left out: not rendered, or a
    /// `--poses-only` render).
    pub frames_without_boxes: Vec<FramesWithoutBoxes>,
    /// The files written: the three COCO files and `rel.json`.
    pub written: Vec<PathBuf>,
}

/// The frames of a scene's `_info.txt` without a `bb.txt` (see
/// [`Export2dsgSummary::frames_without_boxes`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FramesWithoutBoxes {
    /// The scene.
    pub scene: String,
    /// How many frames of `0..m_frames.size` have no `bb.txt`.
    pub count: u64,
    /// The first of them.
    pub first: u64,
}

impl Export2dsgSummary {
    /// The counts of one split.
    pub fn split(&self, split: Split) -> &SplitSummary {
        &self.splits[split_index(split)]
    }
}

/// Writes `2DSG/{train,val,test}.json` and `2DSG/rel.json` of the dataset at `dataset_root`.
///
/// # Errors
/// A missing or malformed annotation file, `_info.txt` or `bb.txt` (naming the file and the line
/// or JSON path), a scene of a split without an `objects.json` entry, or a write failure. Nothing
/// is written when reading fails.
pub fn export_2dsg(
    dataset_root: &Path,
    options: &Export2dsgOptions,
) -> Result<Export2dsgSummary, Export2dsgError> {
    if !options.min_box_area.is_finite() {
        return Err(Export2dsgError::BadMinimumArea(options.min_box_area));
    }
    let layout = DatasetLayout::new(dataset_root);
    let mapping = ClassMapping::read(&layout.mapping_json())?;
    let objects_path = layout.objects_json();
    let objects = ObjectsFile::read(&objects_path)?;
    let relationships_path = layout.relationships_json();
    let relationships = RelationshipsFile::read(&relationships_path)?;
    let mut split_lists: [SceneList; 3] = Default::default();
    for split in Split::ALL {
        // A missing list is an empty split (ReplicaSSG's train split is empty).
        let path = layout.split_file(split);
        if path.exists() {
            split_lists[split_index(split)] = SceneList::read(&path)?;
        }
    }
    check_one_split_per_scene(&layout, &split_lists)?;
    check_relationship_ids(&objects, &relationships, &objects_path, &relationships_path)?;

    let categories = CocoFile::categories_of(mapping.vg_classes());
    // Per scene: instance id to COCO category id (`None`: no Visual Genome class).
    let categories_of_scene: HashMap<&str, HashMap<u32, Option<u32>>> = objects
        .scans
        .iter()
        .map(|scan| {
            let table = scan
                .objects
                .iter()
                .map(|object| {
                    let category = mapping
                        .vg_class_of(&object.label)
                        .and_then(|(class, _)| u32::try_from(class.0 + 1).ok());
                    (object.id.0, category)
                })
                .collect();
            (scan.scan.as_str(), table)
        })
        .collect();
    // Per scene: (subject, object, predicate index by name); unknown predicates are left out,
    // as the published export does, and counted.
    let mut unknown_predicates = 0;
    let relationships_of_scene: HashMap<&str, Vec<(u32, u32, usize)>> = relationships
        .scans
        .iter()
        .map(|scan| {
            let mut list = Vec::with_capacity(scan.relationships.len());
            for r in &scan.relationships {
                match mapping.predicate_index(&r.predicate) {
                    Some(predicate) => list.push((r.subject.0, r.object.0, predicate.0)),
                    None => unknown_predicates += 1,
                }
            }
            (scan.scan.as_str(), list)
        })
        .collect();
    if unknown_predicates > 0 {
        tracing::warn!(
            "{}: {unknown_predicates} relationships have a predicate outside VisualGenome_rel of \
             {}; they are left out",
            relationships_path.display(),
            layout.mapping_json().display()
        );
    }

    let folders = layout.scenes_on_disk()?;
    let mut summary = Export2dsgSummary {
        relationships_of_unknown_predicates: unknown_predicates,
        ..Export2dsgSummary::default()
    };
    for split in Split::ALL {
        for scene in &split_lists[split_index(split)].scenes {
            if !folders.contains(scene) && !summary.missing_scenes.contains(scene) {
                summary.missing_scenes.push(scene.clone());
            }
        }
    }

    let empty_relationships = Vec::new();
    let mut coco_images: [Vec<CocoImage>; 3] = Default::default();
    let mut coco_annotations: [Vec<CocoAnnotation>; 3] = Default::default();
    let mut rel = RelFile {
        rel_categories: mapping.vg_predicates().to_vec(),
        ..RelFile::default()
    };
    let mut next_image_id: u64 = 0;
    let mut next_annotation_id: u64 = 0;
    // Instance ids annotated in the current frame, and their index among the frame's
    // annotations (a repeated id: the last line wins, as in the published export).
    let mut frame_ids: HashMap<u32, usize> = HashMap::new();

    for folder in &folders {
        let Some(split) = Split::ALL
            .into_iter()
            .find(|split| split_lists[split_index(*split)].contains(folder))
        else {
            summary.unlisted_folders.push(folder.clone());
            continue;
        };
        let categories_of_id = categories_of_scene.get(folder.as_str()).ok_or_else(|| {
            Export2dsgError::SceneWithoutObjects {
                path: objects_path.clone(),
                scene: folder.clone(),
                split,
            }
        })?;
        let scene_relationships = relationships_of_scene
            .get(folder.as_str())
            .unwrap_or(&empty_relationships);
        let info = SequenceInfo::read(&layout.info_txt(folder))?;
        let (width, height) = (info.color.width, info.color.height);
        let frames = list_box_files(&layout.sequence_dir(folder))?;
        if let Some(missing) = frames_without_boxes(folder, info.num_frames, &frames) {
            tracing::warn!(
                "{}: {} of its {} frames have no bb.txt (the first: frame {}); they are left out",
                layout.sequence_dir(folder).display(),
                missing.count,
                info.num_frames,
                missing.first
            );
            summary.frames_without_boxes.push(missing);
        }
        let index = split_index(split);
        summary.splits[index].scenes.push(folder.clone());
        for (_, digits, path) in &frames {
            let image_id = next_image_id;
            next_image_id += 1;
            coco_images[index].push(CocoImage {
                id: image_id,
                file_name: format!("{folder}-{digits}.jpg"),
                width,
                height,
            });
            let boxes = schema::sequence::read_boxes(path)?;
            frame_ids.clear();
            for bb in &boxes {
                let category = match categories_of_id.get(&bb.id.0) {
                    Some(Some(category)) => *category,
                    Some(None) => continue,
                    None => {
                        summary.boxes_of_unlisted_ids += 1;
                        continue;
                    }
                };
                // `read_boxes` guarantees x1 <= x2 and y1 <= y2.
                let (w, h) = (bb.x2 - bb.x1, bb.y2 - bb.y1);
                let area = box_area(bb);
                #[expect(clippy::cast_precision_loss, reason = "pixel areas are far below 2^52")]
                if (area as f64) < options.min_box_area {
                    continue;
                }
                frame_ids.insert(bb.id.0, frame_ids.len());
                coco_annotations[index].push(CocoAnnotation {
                    id: next_annotation_id,
                    category_id: category,
                    iscrowd: 0,
                    image_id,
                    area,
                    bbox: [bb.x1, bb.y1, w, h],
                });
                next_annotation_id += 1;
            }
            let triplets: Vec<FrameRelationship> = scene_relationships
                .iter()
                .filter_map(|(subject, object, predicate)| {
                    Some(FrameRelationship {
                        subject: *frame_ids.get(subject)?,
                        object: *frame_ids.get(object)?,
                        predicate_index: *predicate,
                    })
                })
                .collect();
            summary.splits[index].relationships += triplets.len();
            rel.split_mut(split).insert(image_id, triplets);
        }
    }

    let output_dir = layout.two_d_sg_dir();
    std::fs::create_dir_all(&output_dir).map_err(|source| SchemaError::Write {
        path: output_dir.clone(),
        source,
    })?;
    for split in Split::ALL {
        let index = split_index(split);
        summary.splits[index].images = coco_images[index].len();
        summary.splits[index].annotations = coco_annotations[index].len();
        let file = CocoFile {
            images: std::mem::take(&mut coco_images[index]),
            annotations: std::mem::take(&mut coco_annotations[index]),
            categories: categories.clone(),
        };
        let path = layout.coco_json(split);
        file.write(&path)?;
        summary.written.push(path);
    }
    let path = layout.rel_json();
    rel.write(&path)?;
    summary.written.push(path);
    Ok(summary)
}

/// A scene named by two split lists is an error: the published export puts it in the first
/// one, silently leaving it out of the other.
fn check_one_split_per_scene(
    layout: &DatasetLayout,
    lists: &[SceneList; 3],
) -> Result<(), Export2dsgError> {
    for (i, first) in Split::ALL.into_iter().enumerate() {
        for second in Split::ALL.into_iter().skip(i + 1) {
            let other = &lists[split_index(second)];
            if let Some(scene) = lists[split_index(first)]
                .scenes
                .iter()
                .find(|scene| other.contains(scene))
            {
                return Err(Export2dsgError::SceneInSeveralSplits {
                    scene: scene.clone(),
                    first: layout.split_file(first),
                    second: layout.split_file(second),
                });
            }
        }
    }
    Ok(())
}

/// A relationship whose subject or object is no object of its scan in `objects.json` is an
/// error: no box can carry it, so it would be dropped without a word. (Scans without an
/// `objects.json` entry are refused later, when they are exported.)
fn check_relationship_ids(
    objects: &ObjectsFile,
    relationships: &RelationshipsFile,
    objects_path: &Path,
    relationships_path: &Path,
) -> Result<(), Export2dsgError> {
    for (scan_index, scan) in relationships.scans.iter().enumerate() {
        let Some(scan_objects) = objects.scan(&scan.scan) else {
            continue;
        };
        let ids: std::collections::HashSet<u32> =
            scan_objects.objects.iter().map(|o| o.id.0).collect();
        for (index, r) in scan.relationships.iter().enumerate() {
            if let Some(id) = [r.subject.0, r.object.0]
                .into_iter()
                .find(|id| !ids.contains(id))
            {
                return Err(Export2dsgError::RelationshipToUnknownId {
                    relationships: relationships_path.to_path_buf(),
                    objects: objects_path.to_path_buf(),
                    scene: scan.scan.clone(),
                    scan_index,
                    index,
                    id,
                });
            }
        }
    }
    Ok(())
}

/// The frames `0..num_frames` of `_info.txt` that have no `bb.txt` among `frames` (sorted by
/// number, as [`list_box_files`] gives them): how many and the first, or `None`. Linear in the
/// files found, whatever `num_frames` says.
fn frames_without_boxes(
    scene: &str,
    num_frames: usize,
    frames: &[(u64, String, PathBuf)],
) -> Option<FramesWithoutBoxes> {
    let num_frames = num_frames as u64;
    let mut present = 0u64;
    let mut first = None;
    let mut expected = 0u64;
    for &(number, _, _) in frames {
        if number >= num_frames {
            break;
        }
        if number < expected {
            continue; // the same number written with more digits
        }
        if first.is_none() && number > expected {
            first = Some(expected);
        }
        present += 1;
        expected = number + 1;
    }
    if first.is_none() && expected < num_frames {
        first = Some(expected);
    }
    first.map(|first| FramesWithoutBoxes {
        scene: scene.to_owned(),
        count: num_frames - present,
        first,
    })
}

/// The frames of a sequence folder: `(frame number, digits as in the name, path)` of every
/// `frame-XXXXXX.bb.txt`, in frame order.
pub(crate) fn list_box_files(
    sequence: &Path,
) -> Result<Vec<(u64, String, PathBuf)>, Export2dsgError> {
    let list_error = |source| Export2dsgError::List {
        path: sequence.to_path_buf(),
        source,
    };
    let mut frames = Vec::new();
    for entry in std::fs::read_dir(sequence).map_err(list_error)? {
        let entry = entry.map_err(list_error)?;
        let name = entry.file_name();
        let Some(digits) = name
            .to_str()
            .and_then(|name| name.strip_prefix("frame-"))
            .and_then(|rest| rest.strip_suffix(".bb.txt"))
        else {
            continue;
        };
        if digits.is_empty() || !digits.bytes().all(|byte| byte.is_ascii_digit()) {
            continue;
        }
        let Ok(number) = digits.parse::<u64>() else {
            continue;
        };
        frames.push((number, digits.to_owned(), entry.path()));
    }
    frames.sort_unstable_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    Ok(frames)
}

/// Runs the command: exports the dataset and prints one line per split.
///
/// # Errors
/// See [`export_2dsg`]; a failure to write to stdout.
pub fn run(args: &Export2dsgConfig) -> anyhow::Result<()> {
    if args.label_set == LabelSet::Scannet20 {
        return crate::commands::rscan::export::run(&args.dataset);
    }
    let start = Instant::now();
    let summary = export_2dsg(&args.dataset, &args.options)?;
    let mut out = crate::config::stdout();
    write_summary(&mut out, &summary)?;
    writeln!(
        out,
        "export-2dsg: wrote {} in {:.2} s",
        args.dataset.join("2DSG").display(),
        start.elapsed().as_secs_f64()
    )?;
    out.flush()?;
    Ok(())
}

/// Writes the per-split counts of an export, and what was left out.
///
/// # Errors
/// A failure of `out`.
pub fn write_summary(out: &mut dyn Write, summary: &Export2dsgSummary) -> std::io::Result<()> {
    for split in Split::ALL {
        let counts = summary.split(split);
        writeln!(
            out,
            "  {:<5} {} scenes, {} images, {} boxes, {} relationships",
            split.short_name(),
            counts.scenes.len(),
            counts.images,
            counts.annotations,
            counts.relationships
        )?;
    }
    if !summary.missing_scenes.is_empty() {
        writeln!(
            out,
            "  scenes in a split list without a data/ folder (skipped): {}",
            summary.missing_scenes.join(", ")
        )?;
    }
    if !summary.unlisted_folders.is_empty() {
        writeln!(
            out,
            "  data/ folders in no split list (skipped): {}",
            summary.unlisted_folders.join(", ")
        )?;
    }
    if summary.relationships_of_unknown_predicates > 0 {
        writeln!(
            out,
            "  {} relationships with a predicate outside VisualGenome_rel (skipped)",
            summary.relationships_of_unknown_predicates
        )?;
    }
    if summary.boxes_of_unlisted_ids > 0 {
        writeln!(
            out,
            "  {} boxes of ids missing from objects.json (skipped)",
            summary.boxes_of_unlisted_ids
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files(numbers: &[u64]) -> Vec<(u64, String, PathBuf)> {
        numbers
            .iter()
            .map(|&n| (n, format!("{n:06}"), PathBuf::new()))
            .collect()
    }

    #[test]
    fn frames_without_boxes_counts_the_gaps_of_info_txt() {
        let missing = |numbers: &[u64], frames| {
            frames_without_boxes("s", frames, &files(numbers)).map(|m| (m.count, m.first))
        };
        assert_eq!(missing(&[0, 1, 2], 3), None);
        assert_eq!(missing(&[0, 2], 3), Some((1, 1)));
        assert_eq!(missing(&[1, 2], 3), Some((1, 0)));
        assert_eq!(missing(&[0, 1], 3), Some((1, 2)));
        assert_eq!(missing(&[], 2), Some((2, 0)));
        // Files past `m_frames.size` do not fill gaps; the same number twice counts once.
        assert_eq!(missing(&[0, 0, 5], 2), Some((1, 1)));
        // 10^11 frames in `_info.txt`: counted without a loop over them.
        assert_eq!(
            missing(&[0, 1, 2], 100_000_000_000),
            Some((99_999_999_997, 3))
        );
    }
}
