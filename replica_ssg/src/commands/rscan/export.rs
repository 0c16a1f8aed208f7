//! `replica-ssg export-2dsg --dataset ROOT --label-set scannet20`: `2DSG20/{train,val,test}.json`
//! and `2DSG20/rel.json` as the 3RScan branch of FROSS's `boxes2coco.py` writes them
//! (docs/3rscan.md section 6), through schema's COCO writer ([`schema::coco`]):
//!
//! - scans are the folders of `data/` in sorted order; each must have `sequence/` with as many
//!   `frame-*.color.jpg` (raw, not `rendered`), `bb.txt` and `visibility.txt` files (the script
//!   asserts this before looking at the splits); a scan goes to the first of
//!   `3DSSG_subset/train_scans.txt`, `validation_scans.txt`, `test_scans.txt` naming it;
//! - the three lists are paired by sorted position; image ids and annotation ids run from 0
//!   over all splits; an image is `width = m_colorWidth`, `height = m_colorHeight` (the
//!   landscape size, although the boxes are rotated);
//! - every image gets a `rel.json` key; one with an empty `visibility.txt` gets no boxes and
//!   no relationships (645153b; the earlier 40c115c gave it no key);
//! - the `k`-th line of `bb.txt` is kept when line `k` of `visibility.txt` (by position, not by
//!   id: the files' rows need not match) has `t_ratio * o_ratio >= 0.1`, its label maps to a
//!   `ScanNet_list` class (category id = position + 1) and `w * h >= 1`
//!   (`w = xmax - xmin`, `h = ymax - ymin`); its box is turned 90 degrees clockwise:
//!   `[m_colorHeight - ymin - h, xmin, h, w]`;
//! - a relationship of `3DSSG_subset/relationships.json` goes to an image when both its objects
//!   are kept there and its predicate is one of `ScanNet_rel` (its index there).
//!
//! The images themselves (`ObjectDetection20/images/`, turned copies of the raw frames for
//! detector training) are not written.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use schema::coco::{CocoAnnotation, CocoFile, CocoImage, FrameRelationship, RelFile};
use schema::relationships::RelationshipsFile;
use schema::rscan::visibility::read_visibility;
use schema::rscan::{RscanLayout, ScanNetMapping, SsgObjectsFile};
use schema::sequence::{SequenceInfo, read_boxes};
use schema::splits::{SceneList, Split};

use super::labels::scannet_class;

/// Visibility below which a box is dropped (`t_ratio * o_ratio < 0.1`).
pub const MIN_VISIBILITY: f32 = 0.1;

/// Counts of an export.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Scannet20Summary {
    /// Images, boxes and relationships per split ([`Split::ALL`] order).
    pub splits: [(usize, usize, usize); 3],
    /// Folders of `data/` named by no split file.
    pub unlisted: Vec<String>,
    /// The files written.
    pub written: Vec<PathBuf>,
}

fn split_slot(split: Split) -> usize {
    match split {
        Split::Train => 0,
        Split::Validation => 1,
        Split::Test => 2,
    }
}

/// The sorted names in `dir` ending with `suffix` and not with `unless`.
fn sorted_files(dir: &Path, suffix: &str, unless: Option<&str>) -> anyhow::Result<Vec<String>> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))? {
        let entry = entry.with_context(|| format!("cannot list {}", dir.display()))?;
        let Ok(name) = entry.file_name().into_string() else {
            continue;
        };
        if name.ends_with(suffix) && !unless.is_some_and(|u| name.ends_with(u)) {
            names.push(name);
        }
    }
    names.sort();
    Ok(names)
}

/// Writes `2DSG20/` of the 3RScan root `root`.
///
/// # Errors
/// A missing or malformed input (named, with the scan and frame), or where the script fails
/// (mismatched file counts, a scan without relationships, an unknown object id or label).
pub fn export_scannet20(root: &Path) -> anyhow::Result<Scannet20Summary> {
    let layout = RscanLayout::new(root);
    let objects_path = layout.objects_json();
    let mapping_path = layout.scannet_mapping();
    let relationships_path = layout.relationships_json();
    let mapping = ScanNetMapping::read(&mapping_path)?;
    let objects = SsgObjectsFile::read(&objects_path)?;
    let relationships = RelationshipsFile::read(&relationships_path)?;
    let mut lists = Vec::new();
    for split in Split::ALL {
        lists.push((split, SceneList::read(&layout.split_file(split))?));
    }
    // Category id (1-based) of every object, 0 for the script's -1.
    let mut categories: HashMap<&str, HashMap<u32, u32>> = HashMap::new();
    for scan in &objects.scans {
        let mut ids = HashMap::new();
        for object in &scan.objects {
            let category =
                scannet_class(&mapping, object, &scan.scan, &objects_path, &mapping_path)?
                    .map_or(0, |index| index as u32 + 1);
            ids.insert(object.id.0, category);
        }
        categories.insert(scan.scan.as_str(), ids);
    }

    let coco_categories = CocoFile::categories_of(&mapping.scannet_list);
    let mut cocos: [CocoFile; 3] = std::array::from_fn(|_| CocoFile {
        categories: coco_categories.clone(),
        ..CocoFile::default()
    });
    let mut rel = RelFile {
        rel_categories: mapping.scannet_rel.clone(),
        ..RelFile::default()
    };
    let mut summary = Scannet20Summary::default();
    let data = layout.data_dir();
    let mut scans: Vec<String> = Vec::new();
    for entry in
        std::fs::read_dir(&data).with_context(|| format!("cannot list {}", data.display()))?
    {
        let entry = entry.with_context(|| format!("cannot list {}", data.display()))?;
        if entry.path().is_dir()
            && let Ok(name) = entry.file_name().into_string()
        {
            scans.push(name);
        }
    }
    scans.sort();
    let mut image_id: u64 = 0;
    let mut annotation_id: u64 = 0;
    for scan in &scans {
        let dir = layout.sequence_dir(scan);
        let images = sorted_files(&dir, "color.jpg", Some("rendered.color.jpg"))?;
        let boxes = sorted_files(&dir, "bb.txt", None)?;
        let visibilities = sorted_files(&dir, "visibility.txt", None)?;
        anyhow::ensure!(
            images.len() == boxes.len() && boxes.len() == visibilities.len(),
            "{}: {} raw colour images, {} bb.txt and {} visibility.txt files (they must be as \
             many: run render-3rscan on the scan)",
            dir.display(),
            images.len(),
            boxes.len(),
            visibilities.len()
        );
        let Some(&(split, _)) = lists.iter().find(|(_, list)| list.contains(scan)) else {
            summary.unlisted.push(scan.clone());
            continue;
        };
        let slot = split_slot(split);
        let info = SequenceInfo::read(&dir.join(SequenceInfo::FILE_NAME))?;
        let (width, height) = (info.color.width, info.color.height);
        let scan_relationships = relationships.scan(scan).with_context(|| {
            format!(
                "scan {scan:?} has no entry in {}",
                relationships_path.display()
            )
        })?;
        let scan_categories = categories.get(scan.as_str());
        for ((image, bb), vis) in images.iter().zip(&boxes).zip(&visibilities) {
            let this_image = image_id;
            image_id += 1;
            let index = image
                .get(6..image.len().saturating_sub(10))
                .unwrap_or_default();
            cocos[slot].images.push(CocoImage {
                id: this_image,
                file_name: format!("{scan}-{index}.jpg"),
                width,
                height,
            });
            rel.split_mut(split).insert(this_image, Vec::new());
            let lines = read_boxes(&dir.join(bb))?;
            let vis_path = dir.join(vis);
            let visibility = read_visibility(&vis_path)?;
            if visibility.is_empty() {
                continue;
            }
            let mut kept: Vec<u32> = Vec::new();
            for (k, line) in lines.iter().enumerate() {
                let row = visibility.get(k).with_context(|| {
                    format!(
                        "{}: line {} of {bb} has no line {} in {vis} (the script indexes \
                         visibility by line)",
                        dir.display(),
                        k + 1,
                        k + 1
                    )
                })?;
                if row.truncation_ratio * row.occlusion_ratio < MIN_VISIBILITY {
                    continue;
                }
                let category = scan_categories
                    .and_then(|c| c.get(&line.id.0))
                    .copied()
                    .with_context(|| {
                        format!(
                            "object {} of {} is not an object of scan {scan:?} in {}",
                            line.id,
                            dir.join(bb).display(),
                            objects_path.display()
                        )
                    })?;
                if category == 0 {
                    continue;
                }
                let (w, h) = (line.x2 - line.x1, line.y2 - line.y1);
                if w * h < 1 {
                    continue;
                }
                cocos[slot].annotations.push(CocoAnnotation {
                    id: annotation_id,
                    category_id: category,
                    iscrowd: 0,
                    image_id: this_image,
                    area: u64::from(w * h),
                    bbox: [height - line.y1 - h, line.x1, h, w],
                });
                annotation_id += 1;
                kept.push(line.id.0);
            }
            let mut triplets = Vec::new();
            for r in &scan_relationships.relationships {
                let subject = kept.iter().position(|&id| id == r.subject.0);
                let object = kept.iter().position(|&id| id == r.object.0);
                if let (Some(subject), Some(object), Some(predicate_index)) =
                    (subject, object, mapping.predicate_index(&r.predicate))
                {
                    triplets.push(FrameRelationship {
                        subject,
                        object,
                        predicate_index,
                    });
                }
            }
            summary.splits[slot].2 += triplets.len();
            rel.split_mut(split).insert(this_image, triplets);
        }
    }
    let out = layout.sg2d20_dir();
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    for split in Split::ALL {
        let slot = split_slot(split);
        summary.splits[slot].0 = cocos[slot].images.len();
        summary.splits[slot].1 = cocos[slot].annotations.len();
        let path = out.join(format!("{}.json", split.short_name()));
        cocos[slot].write(&path)?;
        summary.written.push(path);
    }
    let path = out.join(RelFile::FILE_NAME);
    rel.write(&path)?;
    summary.written.push(path);
    Ok(summary)
}

/// Runs the export and prints its counts.
///
/// # Errors
/// Any failure of [`export_scannet20`].
pub fn run(root: &Path) -> anyhow::Result<()> {
    let summary = export_scannet20(root)?;
    for split in Split::ALL {
        let (images, boxes, relationships) = summary.splits[split_slot(split)];
        println!(
            "  {:<5} {images} images, {boxes} boxes, {relationships} relationships",
            split.short_name()
        );
    }
    if !summary.unlisted.is_empty() {
        println!(
            "  data/ folders in no split file (skipped): {}",
            summary.unlisted.join(", ")
        );
    }
    println!(
        "export-2dsg: wrote {}",
        RscanLayout::new(root).sg2d20_dir().display()
    );
    Ok(())
}
