//! `replica-ssg validate` on a 3RScan root (docs/3rscan.md section 1): which files of the folder
//! tree FROSS's pipeline needs are missing or malformed, per scan, and which command writes
//! them. The published pipeline's most common failure is a wrong tree: `boxes2coco.py` then
//! writes empty COCO files and training later stops with "sample larger than population".

use std::path::{Path, PathBuf};

use schema::relationships::RelationshipsFile;
use schema::rscan::{RscanLayout, ScanNetMapping, SsgObjectsFile};
use schema::sequence::SequenceInfo;
use schema::splits::{SceneList, Split};

use super::frame::SUFFIXES;
use crate::commands::render::encode::frame_file_name;

/// How bad a problem is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// A step of the pipeline fails or produces nothing.
    Error,
    /// A later step is not done yet, or something looks off.
    Warning,
}

/// One problem.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Problem {
    /// Error or warning.
    pub level: Level,
    /// The file or folder concerned.
    pub path: PathBuf,
    /// What is wrong and what to do.
    pub message: String,
}

struct Report(Vec<Problem>);

impl Report {
    fn error(&mut self, path: &Path, message: impl Into<String>) {
        self.0.push(Problem {
            level: Level::Error,
            path: path.to_path_buf(),
            message: message.into(),
        });
    }
    fn warning(&mut self, path: &Path, message: impl Into<String>) {
        self.0.push(Problem {
            level: Level::Warning,
            path: path.to_path_buf(),
            message: message.into(),
        });
    }
    /// Reads a file, reporting a missing or malformed one.
    fn read<T, E: std::fmt::Display>(
        &mut self,
        path: &Path,
        what: &str,
        read: impl FnOnce(&Path) -> Result<T, E>,
    ) -> Option<T> {
        if !path.is_file() {
            self.error(path, format!("{what} is missing"));
            return None;
        }
        match read(path) {
            Ok(value) => Some(value),
            Err(error) => {
                self.error(path, format!("{what} is malformed: {error}"));
                None
            }
        }
    }
}

/// Files of `dir` ending with `suffix` (not with `unless`).
fn count(dir: &Path, suffix: &str, unless: Option<&str>) -> usize {
    std::fs::read_dir(dir).map_or(0, |entries| {
        entries
            .flatten()
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| n.ends_with(suffix) && !unless.is_some_and(|u| n.ends_with(u)))
            .count()
    })
}

/// The `mtllib` and `map_Kd` files a scan's OBJ names that do not exist.
fn missing_material_files(obj: &Path) -> Vec<PathBuf> {
    let dir = obj.parent().unwrap_or(Path::new(""));
    let named = |text: &str, key: &str| -> Vec<PathBuf> {
        text.lines()
            .filter_map(|l| l.trim().strip_prefix(key))
            .map(|rest| dir.join(rest.trim()))
            .collect()
    };
    let Ok(text) = std::fs::read_to_string(obj) else {
        return Vec::new();
    };
    let mut missing = Vec::new();
    for mtl in named(&text, "mtllib ") {
        match std::fs::read_to_string(&mtl) {
            Ok(mtl_text) => missing.extend(
                named(&mtl_text, "map_Kd ")
                    .into_iter()
                    .filter(|t| !t.is_file()),
            ),
            Err(_) => missing.push(mtl),
        }
    }
    missing
}

/// Every problem of the 3RScan root `root`.
#[must_use]
pub fn diagnose(root: &Path) -> Vec<Problem> {
    let layout = RscanLayout::new(root);
    let mut report = Report(Vec::new());
    let data = layout.data_dir();
    if !data.is_dir() {
        report.error(&data, "data/ (the unzipped 3RScan scans) is missing");
    }
    let objects_path = layout.objects_json();
    let objects = if objects_path.is_file() {
        report.read(&objects_path, "3DSSG's objects.json", SsgObjectsFile::read)
    } else if layout.objects_json_in_data().is_file() {
        report.warning(
            &objects_path,
            "objects.json is still in data/ (render-3rscan reads it there; move it to 3DSSG/ \
             before labels and export-2dsg, as prepare_datasets.sh does)",
        );
        report.read(
            &layout.objects_json_in_data(),
            "objects.json",
            SsgObjectsFile::read,
        )
    } else {
        report.error(
            &objects_path,
            "3DSSG's objects.json is missing (it ships in data/ of the 3RScan download)",
        );
        None
    };
    let relationships = report.read(
        &layout.relationships_json(),
        "3DSSG_subset/relationships.json (3DSSG_subset.zip)",
        RelationshipsFile::read,
    );
    report.read(
        &layout.scannet_mapping(),
        "3DSSG_subset/3dssg_to_scannet.json (Scripts/files/ of the FROSS repository)",
        ScanNetMapping::read,
    );
    let mut listed: Vec<String> = Vec::new();
    for split in Split::ALL {
        let path = layout.split_file(split);
        if let Some(list) = report.read(&path, "the split file", SceneList::read) {
            if list.scenes.is_empty() {
                report.warning(&path, "the split lists no scan: its 2DSG20 file will be empty (training on it then fails with \"sample larger than population\")");
            }
            listed.extend(list.scenes);
        }
    }
    if !layout.relationships20_json().is_file() {
        report.warning(
            &layout.relationships20_json(),
            "not written yet: run `replica-ssg labels 3dssg-to-scannet`",
        );
    }
    for split in Split::ALL {
        let path = layout
            .sg2d20_dir()
            .join(format!("{}.json", split.short_name()));
        if !path.is_file() {
            report.warning(
                &path,
                "not written yet: run `replica-ssg export-2dsg --label-set scannet20`",
            );
        }
    }
    // Every folder of data/ (boxes2coco.py lists each one's sequence/, listed or not).
    let mut folders: Vec<String> = std::fs::read_dir(&data)
        .map(|entries| {
            entries
                .flatten()
                .filter(|e| e.path().is_dir())
                .filter_map(|e| e.file_name().into_string().ok())
                .collect()
        })
        .unwrap_or_default();
    folders.sort();
    for scan in &listed {
        if !folders.contains(scan) {
            report.error(
                &layout.scan_dir(scan),
                "scan named by a split file has no folder in data/ (it gets no images)",
            );
        }
    }
    for scan in &folders {
        let scan_dir = layout.scan_dir(scan);
        let sequence = layout.sequence_dir(scan);
        if !sequence.is_dir() {
            let zip = scan_dir.join("sequence.zip");
            report.error(
                &sequence,
                if zip.is_file() {
                    "sequence/ is missing: unzip sequence.zip into it".to_owned()
                } else {
                    "sequence/ is missing (boxes2coco.py lists it for every folder of data/)"
                        .to_owned()
                },
            );
            continue;
        }
        if !listed.contains(scan) {
            report.warning(&scan_dir, "named by no split file: left out of 2DSG20");
        }
        if let Some(objects) = &objects
            && objects.scan(scan).is_none()
        {
            report.error(
                &scan_dir,
                "scan has no entry in objects.json (render-3rscan cannot label it)",
            );
        }
        if let Some(relationships) = &relationships
            && listed.contains(scan)
            && relationships.scan(scan).is_none()
        {
            report.error(
                &scan_dir,
                "scan has no entry in 3DSSG_subset/relationships.json (boxes2coco.py stops on it)",
            );
        }
        for (path, what) in [
            (layout.mesh_obj(scan), "the textured mesh"),
            (layout.label_ply(scan), "the label mesh"),
        ] {
            if !path.is_file() {
                report.error(&path, format!("{what} is missing"));
            }
        }
        for missing in missing_material_files(&layout.mesh_obj(scan)) {
            report.error(&missing, "named by mesh.refined.v2.obj but missing (rio_renderer renders black colour images)");
        }
        report.read(
            &sequence.join(SequenceInfo::FILE_NAME),
            "_info.txt",
            SequenceInfo::read,
        );
        let mut poses = 0;
        while sequence.join(frame_file_name(poses, "pose.txt")).is_file() {
            poses += 1;
        }
        if poses == 0 {
            report.error(
                &sequence.join(frame_file_name(0, "pose.txt")),
                "missing: the renderer finds no frame",
            );
            continue;
        }
        let raw = count(&sequence, "color.jpg", Some("rendered.color.jpg"));
        if raw != poses {
            report.warning(
                &sequence,
                format!("{raw} raw colour frames for {poses} poses"),
            );
        }
        for suffix in SUFFIXES {
            let found = count(&sequence, suffix, None);
            if found != poses {
                report.error(
                    &sequence,
                    format!("{found} {suffix} files for {poses} frames: run `replica-ssg render-3rscan --scan {scan}`"),
                );
            }
        }
    }
    report.0
}

/// Prints the problems (text or JSON); returns whether there is an error (or, with
/// `deny_warnings`, a warning).
///
/// # Errors
/// When stdout cannot be written.
pub fn run(root: &Path, json: bool, deny_warnings: bool) -> anyhow::Result<bool> {
    let problems = diagnose(root);
    if json {
        println!("{}", serde_json::to_string_pretty(&problems)?);
    } else {
        println!("3RScan root {}", root.display());
        for p in &problems {
            let level = match p.level {
                Level::Error => "error",
                Level::Warning => "warning",
            };
            println!("  {level}: {}: {}", p.path.display(), p.message);
        }
        let errors = problems.iter().filter(|p| p.level == Level::Error).count();
        println!("{errors} errors, {} warnings", problems.len() - errors);
    }
    Ok(problems
        .iter()
        .any(|p| p.level == Level::Error || (deny_warnings && p.level == Level::Warning)))
}
