//! `replica-ssg labels 3dssg-to-scannet --dataset ROOT`: writes
//! `3DSSG_subset/relationships20.json` as FROSS's `relationship2scannet.py` does
//! (docs/3rscan.md section 5): for every scan of `3DSSG_subset/relationships.json`, in file
//! order, the relationships whose two objects map (through `3DSSG2NYUv2`) to one of the 20
//! `ScanNet_list` classes and whose predicate is one of the 7 `ScanNet_rel`, as
//! `[subject, object, ScanNet_rel index, predicate]`; Python's `json.dump` without indent.
//!
//! Where the script stops with a `KeyError` (a scan missing from `objects.json`, an id not among
//! its objects, a label not in `3DSSG2NYUv2`) this is an error naming the file, the scan and
//! the id or label.

use std::collections::HashMap;
use std::path::PathBuf;

use schema::io::{JsonStyle, write_python_json};
use schema::mapping::PredicateIndex;
use schema::objects::InstanceId;
use schema::relationships::{Relationship, RelationshipsFile, ScanRelationships};
use schema::rscan::scannet::ScanNetClass;
use schema::rscan::{RscanLayout, ScanNetMapping, SsgObject, SsgObjectsFile};

/// Arguments of `replica-ssg labels`.
#[derive(Clone, Debug, clap::Args)]
pub struct LabelsArgs {
    /// Which label set to derive.
    #[command(subcommand)]
    pub target: LabelsTarget,
}

/// The label sets `labels` derives.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum LabelsTarget {
    /// `3DSSG_subset/relationships20.json`: 3DSSG relationships between objects of the 20
    /// ScanNet classes with the 7 ScanNet predicates (FROSS's `relationship2scannet.py`).
    #[command(name = "3dssg-to-scannet")]
    SsgToScanNet {
        /// 3RScan root (with `3DSSG/objects.json` and `3DSSG_subset/`).
        #[arg(long)]
        dataset: PathBuf,
    },
}

/// The validated settings of `labels 3dssg-to-scannet`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelsConfig {
    /// 3RScan root.
    pub dataset: PathBuf,
}

impl From<LabelsArgs> for LabelsConfig {
    fn from(args: LabelsArgs) -> Self {
        match args.target {
            LabelsTarget::SsgToScanNet { dataset } => Self { dataset },
        }
    }
}

/// The ScanNet class (0-based index into `ScanNet_list`) of the 3DSSG object `object` of scan
/// `scan`, `None` when its label maps to an NYUv2 class outside `ScanNet_list` (the scripts'
/// `-1`).
///
/// # Errors
/// A label that is not a key of `3DSSG2NYUv2` (the published scripts stop with a `KeyError`),
/// naming the object, the scan and both files.
pub fn scannet_class(
    mapping: &ScanNetMapping,
    object: &SsgObject,
    scan: &str,
    objects_path: &std::path::Path,
    mapping_path: &std::path::Path,
) -> anyhow::Result<Option<usize>> {
    match mapping.class_of(&object.label) {
        ScanNetClass::Class(index) => Ok(Some(index)),
        ScanNetClass::Outside => Ok(None),
        ScanNetClass::Unmapped => anyhow::bail!(
            "label {:?} of object {} of scan {scan:?} ({}) is not a key of 3DSSG2NYUv2 in {}",
            object.label,
            object.id,
            objects_path.display(),
            mapping_path.display()
        ),
    }
}

/// The filtered relationships (what `relationship2scannet.py` computes).
///
/// # Errors
/// A scan, id or label the script would stop on (a `KeyError`), naming the file.
pub fn relationships20(
    objects: &SsgObjectsFile,
    relationships: &RelationshipsFile,
    mapping: &ScanNetMapping,
    objects_path: &std::path::Path,
    mapping_path: &std::path::Path,
) -> anyhow::Result<RelationshipsFile> {
    // Class of every object: `true` when it maps into ScanNet_list.
    let mut in_scannet: HashMap<&str, HashMap<InstanceId, bool>> = HashMap::new();
    for scan in &objects.scans {
        let mut classes = HashMap::new();
        for object in &scan.objects {
            let inside =
                scannet_class(mapping, object, &scan.scan, objects_path, mapping_path)?.is_some();
            classes.insert(object.id, inside);
        }
        in_scannet.insert(scan.scan.as_str(), classes);
    }
    let mut out = RelationshipsFile::default();
    for scan in &relationships.scans {
        // The script looks the scan up per relationship: a scan without relationships need
        // not be in objects.json.
        let classes = in_scannet.get(scan.scan.as_str());
        let known = |id: InstanceId| {
            let classes = classes.ok_or_else(|| {
                anyhow::anyhow!(
                    "scan {:?} of relationships.json is not in {}",
                    scan.scan,
                    objects_path.display()
                )
            })?;
            classes.get(&id).copied().ok_or_else(|| {
                anyhow::anyhow!(
                    "object {id} of a relationship of scan {:?} is not among its objects in {}",
                    scan.scan,
                    objects_path.display()
                )
            })
        };
        let mut kept = Vec::new();
        for r in &scan.relationships {
            // Python's `and` stops at the first false operand: the object's lookup (and its
            // KeyError) only happens when the subject maps.
            if !known(r.subject)? || !known(r.object)? {
                continue;
            }
            if let Some(index) = mapping.predicate_index(&r.predicate) {
                kept.push(Relationship {
                    subject: r.subject,
                    object: r.object,
                    predicate_index: PredicateIndex(index),
                    predicate: r.predicate.clone(),
                });
            }
        }
        out.scans.push(ScanRelationships {
            scan: scan.scan.clone(),
            relationships: kept,
        });
    }
    Ok(out)
}

/// Reads the inputs, writes `3DSSG_subset/relationships20.json` and returns the relationships
/// kept of all.
///
/// # Errors
/// A missing or malformed input (named), or the output cannot be written.
pub fn write_relationships20(config: &LabelsConfig) -> anyhow::Result<(usize, usize)> {
    let layout = RscanLayout::new(&config.dataset);
    let objects_path = layout.objects_json();
    let relationships_path = layout.relationships_json();
    let mapping_path = layout.scannet_mapping();
    for (path, what) in [
        (
            &objects_path,
            "3DSSG's objects.json (moved from data/ by prepare_datasets.sh)",
        ),
        (&relationships_path, "3DSSG_subset's relationships.json"),
        (
            &mapping_path,
            "FROSS's 3dssg_to_scannet.json (Scripts/files/ of the FROSS repository)",
        ),
    ] {
        anyhow::ensure!(path.is_file(), "{what} {} does not exist", path.display());
    }
    let objects = SsgObjectsFile::read(&objects_path)?;
    let relationships = RelationshipsFile::read(&relationships_path)?;
    let mapping = ScanNetMapping::read(&mapping_path)?;
    let out = relationships20(
        &objects,
        &relationships,
        &mapping,
        &objects_path,
        &mapping_path,
    )?;
    write_python_json(
        &layout.relationships20_json(),
        &out.to_json(),
        JsonStyle::Compact,
        false,
    )?;
    Ok((out.num_relationships(), relationships.num_relationships()))
}

/// Runs the command and prints what it wrote.
///
/// # Errors
/// Any failure of [`write_relationships20`].
pub fn run(config: &LabelsConfig) -> anyhow::Result<()> {
    let (kept, all) = write_relationships20(config)?;
    println!(
        "kept {kept} of {all} relationships -> {}",
        RscanLayout::new(&config.dataset)
            .relationships20_json()
            .display()
    );
    Ok(())
}
