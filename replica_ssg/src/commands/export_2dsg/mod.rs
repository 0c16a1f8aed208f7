//! `replica-ssg export-2dsg`: the per-frame ground-truth 2D scene graphs of a dataset,
//! `2DSG/{train,val,test}.json` (COCO detection files) and `2DSG/rel.json`, from every rendered
//! sequence's `frame-XXXXXX.bb.txt`.
//!
//! The semantics are the published `boxes2coco.py` (replicassg-formats.md, "2D scene graphs"):
//! scenes are the folders of `data/` in sorted order, each in the first split list that names it
//! (train, validation, test; folders in none are skipped); image ids and annotation ids run from 0
//! over all scenes; a box goes in when its object's label maps to a Visual Genome class and its
//! area `w * h` (`w = x2 - x1`, `h = y2 - y1`) is at least the minimum area (published: 1); a scene
//! relationship goes into a frame when both its ends are annotated there and its predicate is a
//! Visual Genome predicate. The output is byte-identical to the published files.

mod pyjson;
mod readers;

use std::collections::HashMap;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;
use serde::ser::SerializeMap as _;

use readers::BoxLine;

/// Arguments of `replica-ssg export-2dsg`.
#[derive(Debug, clap::Args)]
pub struct Export2dsgArgs {
    /// Dataset root (with `ReplicaSSG/` and `data/<scene>/sequence/`).
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
    /// Boxes whose area `w * h` in pixels (`w = x2 - x1`, `h = y2 - y1`) is below this are left
    /// out. The published export drops `w * h < 1`.
    #[arg(long, default_value_t = 1.0)]
    pub min_box_area: f64,
}

/// Options of [`export_2dsg`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Export2dsgOptions {
    /// Boxes with `w * h` below this (pixels) are left out (published: 1).
    pub min_box_area: f64,
}

impl Default for Export2dsgOptions {
    fn default() -> Self {
        Self { min_box_area: 1.0 }
    }
}

/// The three splits, in the order the published export tests membership.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Split {
    /// `train_scans.txt`, written to `train.json`.
    Train,
    /// `validation_scans.txt`, written to `val.json`.
    Val,
    /// `test_scans.txt`, written to `test.json`.
    Test,
}

impl Split {
    /// All splits in membership order.
    pub const ALL: [Split; 3] = [Split::Train, Split::Val, Split::Test];

    /// The COCO file's and `rel.json`'s name of the split (`train`, `val`, `test`).
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Val => "val",
            Split::Test => "test",
        }
    }

    /// The split list file under `ReplicaSSG/`.
    pub fn scans_file(self) -> &'static str {
        match self {
            Split::Train => "train_scans.txt",
            Split::Val => "validation_scans.txt",
            Split::Test => "test_scans.txt",
        }
    }

    fn index(self) -> usize {
        match self {
            Split::Train => 0,
            Split::Val => 1,
            Split::Test => 2,
        }
    }
}

/// What went wrong in [`export_2dsg`]. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum Export2dsgError {
    /// A file or folder could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// A JSON file is not valid JSON.
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    JsonSyntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// serde_json's message.
        message: String,
    },
    /// A JSON file does not have the expected structure.
    #[error("{}: at {json_path}: expected {expected}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// Where in the document (`$.scans[3].objects[7].id`).
        json_path: String,
        /// What was expected there.
        expected: String,
    },
    /// A text file has a malformed line.
    #[error("{}: line {line}: {message}", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was expected and what was found.
        message: String,
    },
    /// A scene of a split has no entry in `objects.json`, so its boxes cannot be labelled.
    #[error("{}: no scan {scene:?} (scene of the {split} split)", path.display())]
    SceneWithoutObjects {
        /// `objects.json`.
        path: PathBuf,
        /// The scene.
        scene: String,
        /// Its split.
        split: &'static str,
    },
    /// The minimum box area is not a finite number.
    #[error("the minimum box area must be a finite number, found {0}")]
    BadMinimumArea(f64),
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
    /// The files written: the three COCO files and `rel.json`.
    pub written: Vec<PathBuf>,
}

impl Export2dsgSummary {
    /// The counts of one split.
    pub fn split(&self, split: Split) -> &SplitSummary {
        &self.splits[split.index()]
    }
}

#[derive(Serialize)]
struct CocoImage {
    id: u64,
    file_name: String,
    width: u32,
    height: u32,
}

#[derive(Serialize)]
struct CocoAnnotation {
    id: u64,
    category_id: u32,
    iscrowd: u8,
    image_id: u64,
    area: i64,
    bbox: [i64; 4],
}

#[derive(Serialize)]
struct CocoCategory<'a> {
    id: usize,
    name: &'a str,
}

#[derive(Serialize)]
struct CocoFile<'a> {
    images: Vec<CocoImage>,
    annotations: Vec<CocoAnnotation>,
    categories: &'a [CocoCategory<'a>],
}

/// One split's `rel.json` entry: image id (as a string key) to `[s, o, predicate]` triplets.
#[derive(Default)]
struct RelSplit(Vec<(u64, Vec<[usize; 3]>)>);

impl Serialize for RelSplit {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (image_id, triplets) in &self.0 {
            map.serialize_entry(&image_id.to_string(), triplets)?;
        }
        map.end()
    }
}

#[derive(Serialize)]
struct RelFile<'a> {
    train: &'a RelSplit,
    val: &'a RelSplit,
    test: &'a RelSplit,
    rel_categories: &'a [String],
}

/// Per-scene lookup tables: instance id to COCO category id (`None`: no Visual Genome class).
struct SceneLabels {
    category_of_id: HashMap<u32, Option<u32>>,
}

/// Writes `2DSG/{train,val,test}.json` and `2DSG/rel.json` of the dataset at `dataset_root`.
///
/// # Errors
/// A missing or malformed annotation file, `_info.txt` or `bb.txt` (naming the file and the line
/// or JSON path), a scene of a split without an `objects.json` entry, or a write failure.
pub fn export_2dsg(
    dataset_root: &Path,
    options: &Export2dsgOptions,
) -> Result<Export2dsgSummary, Export2dsgError> {
    if !options.min_box_area.is_finite() {
        return Err(Export2dsgError::BadMinimumArea(options.min_box_area));
    }
    let annotations_dir = dataset_root.join("ReplicaSSG");
    let mapping = readers::read_mapping(&annotations_dir.join("replica_to_visual_genome.json"))?;
    let objects_path = annotations_dir.join("objects.json");
    let objects = readers::read_objects(&objects_path)?;
    let relationships = readers::read_relationships(&annotations_dir.join("relationships.json"))?;
    let mut split_lists: [Vec<String>; 3] = Default::default();
    for split in Split::ALL {
        split_lists[split.index()] =
            readers::read_split(&annotations_dir.join(split.scans_file()))?;
    }

    let category_of_class: HashMap<&str, u32> = mapping
        .classes
        .iter()
        .enumerate()
        .map(|(index, name)| (name.as_str(), index as u32 + 1))
        .collect();
    let predicate_of_name: HashMap<&str, usize> = mapping
        .predicates
        .iter()
        .enumerate()
        .map(|(index, name)| (name.as_str(), index))
        .collect();
    let categories: Vec<CocoCategory<'_>> = mapping
        .classes
        .iter()
        .enumerate()
        .map(|(index, name)| CocoCategory {
            id: index + 1,
            name,
        })
        .collect();

    let mut labels_of_scene: HashMap<&str, SceneLabels> = HashMap::with_capacity(objects.len());
    for (scene, entries) in &objects {
        let category_of_id = entries
            .iter()
            .map(|(id, label)| {
                let category = mapping
                    .replica_to_visual_genome
                    .get(label)
                    .and_then(|class| category_of_class.get(class.as_str()).copied());
                (*id, category)
            })
            .collect();
        labels_of_scene.insert(scene.as_str(), SceneLabels { category_of_id });
    }
    // Each relationship as (subject, object, predicate index); unknown predicates left out.
    let relationships_of_scene: HashMap<&str, Vec<(u32, u32, usize)>> = relationships
        .iter()
        .map(|(scene, entries)| {
            let list = entries
                .iter()
                .filter_map(|(subject, object, name)| {
                    predicate_of_name
                        .get(name.as_str())
                        .map(|&predicate| (*subject, *object, predicate))
                })
                .collect();
            (scene.as_str(), list)
        })
        .collect();

    let data_dir = dataset_root.join("data");
    let mut folders = Vec::new();
    for entry in std::fs::read_dir(&data_dir).map_err(|source| Export2dsgError::Io {
        path: data_dir.clone(),
        source,
    })? {
        let entry = entry.map_err(|source| Export2dsgError::Io {
            path: data_dir.clone(),
            source,
        })?;
        let is_dir = entry
            .file_type()
            .map_err(|source| Export2dsgError::Io {
                path: entry.path(),
                source,
            })?
            .is_dir()
            || entry.path().is_dir();
        if let (true, Some(name)) = (is_dir, entry.file_name().to_str()) {
            folders.push(name.to_owned());
        }
    }
    folders.sort_unstable();

    let mut summary = Export2dsgSummary::default();
    for split in Split::ALL {
        for scene in &split_lists[split.index()] {
            if !folders.iter().any(|folder| folder == scene)
                && !summary.missing_scenes.contains(scene)
            {
                summary.missing_scenes.push(scene.clone());
            }
        }
    }

    let empty_relationships = Vec::new();
    let mut coco_images: [Vec<CocoImage>; 3] = Default::default();
    let mut coco_annotations: [Vec<CocoAnnotation>; 3] = Default::default();
    let mut rel_splits: [RelSplit; 3] = Default::default();
    let mut next_image_id: u64 = 0;
    let mut next_annotation_id: u64 = 0;
    let mut text = String::new();
    let mut boxes: Vec<BoxLine> = Vec::new();
    // Instance ids annotated in the current frame, and their index among the frame's annotations.
    let mut frame_ids: HashMap<u32, usize> = HashMap::new();

    for folder in &folders {
        let Some(split) = Split::ALL
            .into_iter()
            .find(|split| split_lists[split.index()].contains(folder))
        else {
            summary.unlisted_folders.push(folder.clone());
            continue;
        };
        let labels = labels_of_scene.get(folder.as_str()).ok_or_else(|| {
            Export2dsgError::SceneWithoutObjects {
                path: objects_path.clone(),
                scene: folder.clone(),
                split: split.name(),
            }
        })?;
        let scene_relationships = relationships_of_scene
            .get(folder.as_str())
            .unwrap_or(&empty_relationships);
        let sequence = data_dir.join(folder).join("sequence");
        let (width, height) = readers::read_color_size(&sequence.join("_info.txt"))?;
        let frames = readers::list_box_files(&sequence)?;
        let index = split.index();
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
            readers::read_boxes(path, &mut text, &mut boxes)?;
            frame_ids.clear();
            for bb in &boxes {
                let category = match labels.category_of_id.get(&bb.id) {
                    Some(Some(category)) => *category,
                    Some(None) => continue,
                    None => {
                        summary.boxes_of_unlisted_ids += 1;
                        continue;
                    }
                };
                let (w, h) = (bb.x2 - bb.x1, bb.y2 - bb.y1);
                let area = w * h;
                if (area as f64) < options.min_box_area {
                    continue;
                }
                frame_ids.insert(bb.id, frame_ids.len());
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
            let triplets: Vec<[usize; 3]> = scene_relationships
                .iter()
                .filter_map(|(subject, object, predicate)| {
                    Some([
                        *frame_ids.get(subject)?,
                        *frame_ids.get(object)?,
                        *predicate,
                    ])
                })
                .collect();
            summary.splits[index].relationships += triplets.len();
            rel_splits[index].0.push((image_id, triplets));
        }
    }

    let output_dir = dataset_root.join("2DSG");
    std::fs::create_dir_all(&output_dir).map_err(|source| Export2dsgError::Io {
        path: output_dir.clone(),
        source,
    })?;
    for split in Split::ALL {
        let index = split.index();
        summary.splits[index].images = coco_images[index].len();
        summary.splits[index].annotations = coco_annotations[index].len();
        let file = CocoFile {
            images: std::mem::take(&mut coco_images[index]),
            annotations: std::mem::take(&mut coco_annotations[index]),
            categories: &categories,
        };
        let path = output_dir.join(format!("{}.json", split.name()));
        write_python_json(&path, &file)?;
        summary.written.push(path);
    }
    let [train, val, test] = &rel_splits;
    let rel = RelFile {
        train,
        val,
        test,
        rel_categories: &mapping.predicates,
    };
    let path = output_dir.join("rel.json");
    write_python_json(&path, &rel)?;
    summary.written.push(path);
    Ok(summary)
}

/// Writes `value` as Python's `json.dump` would, through a temporary file in the same folder.
fn write_python_json<T: Serialize>(path: &Path, value: &T) -> Result<(), Export2dsgError> {
    let io_error = |source: std::io::Error| Export2dsgError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let temp = tempfile::NamedTempFile::new_in(dir).map_err(io_error)?;
    let mut writer = BufWriter::new(temp);
    pyjson::to_writer(&mut writer, value)
        .map_err(|error| io_error(std::io::Error::other(error)))?;
    writer.flush().map_err(io_error)?;
    let temp = writer
        .into_inner()
        .map_err(|error| io_error(error.into_error()))?;
    temp.persist(path).map_err(|error| io_error(error.error))?;
    Ok(())
}

/// Runs the command: exports the dataset and prints one line per split.
///
/// # Errors
/// See [`export_2dsg`].
pub fn run(args: &Export2dsgArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let summary = export_2dsg(
        &args.dataset,
        &Export2dsgOptions {
            min_box_area: args.min_box_area,
        },
    )?;
    print_summary(&summary);
    println!(
        "export-2dsg: wrote {} in {:.2} s",
        args.dataset.join("2DSG").display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Prints the per-split counts of an export, and what was left out.
pub fn print_summary(summary: &Export2dsgSummary) {
    for split in Split::ALL {
        let counts = summary.split(split);
        println!(
            "  {:<5} {} scenes, {} images, {} boxes, {} relationships",
            split.name(),
            counts.scenes.len(),
            counts.images,
            counts.annotations,
            counts.relationships
        );
    }
    if !summary.missing_scenes.is_empty() {
        println!(
            "  scenes in a split list without a data/ folder (skipped): {}",
            summary.missing_scenes.join(", ")
        );
    }
    if !summary.unlisted_folders.is_empty() {
        println!(
            "  data/ folders in no split list (skipped): {}",
            summary.unlisted_folders.join(", ")
        );
    }
    if summary.boxes_of_unlisted_ids > 0 {
        println!(
            "  {} boxes of ids missing from objects.json (skipped)",
            summary.boxes_of_unlisted_ids
        );
    }
}
