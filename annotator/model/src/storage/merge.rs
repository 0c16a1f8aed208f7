//! Three-way merges of a published file changed on disk by another program: theirs (on disk)
//! plus what we changed since `base` (what we last read or wrote).

use std::collections::BTreeSet;

use schema::{ClassMapping, Relationship, RelationshipsFile, Trajectories};

/// Relationships, per scan: theirs plus what we added minus what we removed since `base`
/// (triplets compared by subject, object and predicate name). A scan only we had, left empty,
/// is dropped.
#[must_use]
pub fn merge_relationships(
    base: &RelationshipsFile,
    ours: &RelationshipsFile,
    theirs: &RelationshipsFile,
) -> RelationshipsFile {
    let mut out = theirs.clone();
    let mut scans: Vec<&str> = ours.scans.iter().map(|s| s.scan.as_str()).collect();
    scans.extend(base.scans.iter().map(|s| s.scan.as_str()));
    scans.sort_unstable();
    scans.dedup();
    for scan in scans {
        let b = base.relationships_of(scan);
        let o = ours.relationships_of(scan);
        let added: Vec<&Relationship> = o.iter().filter(|t| !b.iter().any(|x| x.same(t))).collect();
        let removed: Vec<&Relationship> =
            b.iter().filter(|t| !o.iter().any(|x| x.same(t))).collect();
        if added.is_empty() && removed.is_empty() {
            continue;
        }
        let list = out.scan_mut(scan);
        list.retain(|t| !removed.iter().any(|r| r.same(t)));
        for t in added {
            if !list.iter().any(|x| x.same(t)) {
                list.push(t.clone());
            }
        }
    }
    out.scans
        .retain(|s| !s.relationships.is_empty() || theirs.scans.iter().any(|t| t.scan == s.scan));
    out
}

/// The class mapping: theirs, with every Replica class whose value we changed since `base`
/// (`None`: the file did not exist) set to ours (or removed), in the order of the class names.
#[must_use]
pub fn merge_mapping(
    base: Option<&ClassMapping>,
    ours: &ClassMapping,
    theirs: &ClassMapping,
) -> ClassMapping {
    let mut out = theirs.clone();
    let base_classes = base.map_or(&[][..], ClassMapping::replica_to_vg);
    let classes: BTreeSet<&str> = base_classes
        .iter()
        .chain(ours.replica_to_vg())
        .map(|(replica, _)| replica.as_str())
        .collect();
    for class in classes {
        let before = base.and_then(|b| b.vg_value(class));
        let after = ours.vg_value(class);
        if before != after {
            match after {
                Some(vg) => out.set_vg_class(class, vg),
                None => {
                    out.remove_replica_class(class);
                }
            }
        }
    }
    out
}

/// Trajectories: theirs, with every scene whose keyframes we changed since `base` set to ours
/// (or removed), in the order of the scene names.
#[must_use]
pub fn merge_trajectories(
    base: &Trajectories,
    ours: &Trajectories,
    theirs: &Trajectories,
) -> Trajectories {
    let mut out = theirs.clone();
    let scenes: BTreeSet<&str> = base
        .scenes
        .iter()
        .chain(&ours.scenes)
        .map(|s| s.scene.as_str())
        .collect();
    for scene in scenes {
        let before = base.scene(scene).map(|s| &s.keyframes);
        let after = ours.scene(scene).map(|s| &s.keyframes);
        if before != after {
            match after {
                Some(keyframes) => out.set_scene(scene, keyframes.clone()),
                None => {
                    out.remove_scene(scene);
                }
            }
        }
    }
    out
}
