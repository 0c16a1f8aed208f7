//! The ground truth of `eval --label-categories scannet` on a 3RScan root, as FROSS's
//! `evaluate.py --label_categories scannet` builds it (docs/3rscan.md section 7): the split
//! from `3DSSG_subset/<split>_scans.txt`; per scan the objects of `3DSSG/objects.json` whose
//! label maps through `3DSSG2NYUv2` into `ScanNet_list` (in file order), the relationships of
//! `3DSSG_subset/relationships20.json` (predicate by name in `ScanNet_rel`), and the vertices
//! of `data/<scan>/labels.instances.annotated.v2.ply` whose `objectId` is one of those objects.

use std::collections::HashMap;
use std::path::Path;

use anyhow::{Context as _, Result, bail};
use fross::eval::{GtObject, GtScene, GtTriplet};
use schema::relationships::RelationshipsFile;
use schema::rscan::{LabelMesh, RscanLayout, ScanNetMapping, SsgObjectsFile};
use schema::splits::{SceneList, Split};

use super::labels::scannet_class;
use crate::commands::eval::report::{Evaluation, SplitNames, evaluate_split};

/// The scans of a split, the ground truth of each, the class and predicate names.
#[derive(Clone, Debug)]
pub struct ScannetGroundTruth {
    /// Scans in split order.
    pub scans: Vec<String>,
    /// Ground truth per scan, same order.
    pub scenes: Vec<GtScene>,
    /// `ScanNet_list`.
    pub classes: Vec<String>,
    /// `ScanNet_rel`.
    pub predicates: Vec<String>,
}

/// Reads the ground truth of `split`.
///
/// # Errors
/// A missing or malformed file (named), or what stops the published script: a scan of the
/// split without objects, a label not in `3DSSG2NYUv2`, a relationship whose predicate is not
/// in `ScanNet_rel` or whose object is not an evaluated object.
pub fn ground_truth(layout: &RscanLayout, split: Split) -> Result<ScannetGroundTruth> {
    let scans = SceneList::read(&layout.split_file(split))?.scenes;
    let mapping_path = layout.scannet_mapping();
    let mapping = ScanNetMapping::read(&mapping_path)?;
    let objects_path = layout.objects_json();
    let objects = SsgObjectsFile::read(&objects_path)?;
    let relationships_path = layout.relationships20_json();
    anyhow::ensure!(
        relationships_path.is_file(),
        "{} does not exist: run `replica-ssg labels 3dssg-to-scannet` first",
        relationships_path.display()
    );
    let relationships = RelationshipsFile::read(&relationships_path)?;
    let mut scenes = Vec::with_capacity(scans.len());
    for scan in &scans {
        let Some(scan_objects) = objects.scan(scan) else {
            bail!(
                "scan {scan:?} of the {split} split has no entry in {}",
                objects_path.display()
            );
        };
        let mut gt = GtScene {
            name: scan.clone(),
            ..GtScene::default()
        };
        let mut index_of_id: HashMap<u32, u32> = HashMap::new();
        for object in &scan_objects.objects {
            if let Some(class) =
                scannet_class(&mapping, object, scan, &objects_path, &mapping_path)?
            {
                index_of_id.insert(object.id.0, gt.objects.len() as u32);
                gt.objects.push(GtObject {
                    id: object.id.0,
                    class: class as u32,
                });
            }
        }
        for r in relationships
            .scan(scan)
            .into_iter()
            .flat_map(|s| &s.relationships)
        {
            let Some(predicate) = mapping.predicate_index(&r.predicate) else {
                bail!(
                    "{}: scan {scan:?}: predicate {:?} is not in ScanNet_rel",
                    relationships_path.display(),
                    r.predicate
                );
            };
            for id in [r.subject.0, r.object.0] {
                if !index_of_id.contains_key(&id) {
                    bail!(
                        "{}: scan {scan:?}: object {id} of a relationship is not an object of a \
                         ScanNet class in {}",
                        relationships_path.display(),
                        objects_path.display()
                    );
                }
            }
            gt.triplets.push(GtTriplet {
                subject_id: r.subject.0,
                object_id: r.object.0,
                predicate: predicate as u32,
            });
        }
        let mesh_path = layout.label_ply(scan);
        let mesh = LabelMesh::read(&mesh_path)
            .with_context(|| format!("ground-truth points of scan {scan:?}"))?;
        for vertex in &mesh.vertices {
            if let Some(&object) = index_of_id.get(&u32::from(vertex.object_id)) {
                gt.points.push(vertex.position.map(f64::from));
                gt.point_objects.push(object);
            }
        }
        scenes.push(gt);
    }
    Ok(ScannetGroundTruth {
        scans,
        scenes,
        classes: mapping.scannet_list.clone(),
        predicates: mapping.scannet_rel.clone(),
    })
}

/// `eval --label-categories scannet`: matches the predictions `predictions` of every scan of
/// `split` of the 3RScan root `dataset` to [`ground_truth`] with the evaluation of `eval`
/// (`fross::eval`); with `explain`, why each missed relationship is missed.
///
/// # Errors
/// As [`ground_truth`], or unreadable predictions.
pub fn compute(
    dataset: &Path,
    split: Split,
    predictions_path: &Path,
    explain: bool,
) -> Result<Evaluation> {
    let layout = RscanLayout::new(dataset);
    let gt = ground_truth(&layout, split)?;
    let predictions = schema::predictions::Predictions::read(predictions_path)?;
    if predictions.object_classes != gt.classes {
        tracing::warn!(
            "{}: object classes differ from 3DSSG_subset/3dssg_to_scannet.json's ScanNet_list",
            predictions_path.display()
        );
    }
    let names = SplitNames {
        scenes: gt.scans,
        classes: gt.classes,
        predicates: gt.predicates,
        unit: "scan",
    };
    evaluate_split(
        names,
        gt.scenes.into_iter().map(Ok),
        &predictions,
        predictions_path,
        explain,
    )
}
