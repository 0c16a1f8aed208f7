//! The counts of one scene, from its annotations and (frame by frame) its rendered boxes. Pure:
//! no file IO. The definitions are in `docs/dataset-stats.md`.

use std::collections::{HashMap, HashSet};

use schema::dataset_stats::{GroupStats, SequenceStats};
use schema::mapping::{ClassLookup, ClassMapping, UNKNOWN_CLASS};
use schema::objects::ScanObjects;
use schema::relationships::Relationship;
use schema::sequence::InstanceBox;

use crate::commands::export_2dsg::{DEFAULT_MIN_BOX_AREA, box_area};

/// The annotation counts of one scene (everything but [`GroupStats::sequences`]).
#[must_use]
pub fn annotation_stats(
    objects: Option<&ScanObjects>,
    relationships: &[Relationship],
    mapping: &ClassMapping,
) -> GroupStats {
    let mut stats = GroupStats {
        scenes: 1,
        ..GroupStats::default()
    };
    for object in objects.map_or(&[][..], |o| o.objects.as_slice()) {
        if object.label == UNKNOWN_CLASS {
            continue;
        }
        stats.objects += 1;
        match mapping.lookup(&object.label) {
            ClassLookup::Class(_, name) => {
                *stats.objects_per_class.entry(name.to_owned()).or_default() += 1;
            }
            ClassLookup::Missing | ClassLookup::Unknown | ClassLookup::NotInVisualGenome(_) => {
                *stats
                    .unmapped_objects_per_replica_class
                    .entry(object.label.clone())
                    .or_default() += 1;
            }
        }
    }
    stats.relationships = relationships.len() as u64;
    let mut degree: HashMap<u32, u64> = HashMap::new();
    let mut ordered_pairs: HashSet<(u32, u32)> = HashSet::new();
    for r in relationships {
        *stats
            .relationships_per_predicate
            .entry(r.predicate.clone())
            .or_default() += 1;
        *degree.entry(r.subject.0).or_default() += 1;
        if r.object != r.subject {
            *degree.entry(r.object.0).or_default() += 1;
            ordered_pairs.insert((r.subject.0, r.object.0));
        }
    }
    stats.objects_in_relationships = degree.len() as u64;
    for count in degree.values() {
        *stats.relationships_per_object.entry(*count).or_default() += 1;
    }
    stats.pairs_both_ways = ordered_pairs
        .iter()
        .filter(|(a, b)| a < b && ordered_pairs.contains(&(*b, *a)))
        .count() as u64;
    stats
}

/// Counts a scene's frames one at a time.
#[derive(Debug)]
pub struct SequenceCounter {
    /// Instance ids whose Replica class maps to a Visual Genome class: the boxes that count.
    kept: HashSet<u32>,
    /// Frames boxing each annotated object (objects in a relationship).
    frames_per_object: HashMap<u32, u64>,
    /// `(subject, object)` of each relationship, with the frames boxing both.
    relationships: Vec<(u32, u32, u64)>,
    /// The ids boxed in the current frame (reused).
    boxed: HashSet<u32>,
    stats: SequenceStats,
}

impl SequenceCounter {
    /// A counter for a scene with these objects and relationships.
    #[must_use]
    pub fn new(
        objects: Option<&ScanObjects>,
        relationships: &[Relationship],
        mapping: &ClassMapping,
    ) -> Self {
        let kept = objects
            .map_or(&[][..], |o| o.objects.as_slice())
            .iter()
            .filter(|o| mapping.vg_class_of(&o.label).is_some())
            .map(|o| o.id.0)
            .collect();
        let mut frames_per_object = HashMap::new();
        for r in relationships {
            frames_per_object.insert(r.subject.0, 0);
            frames_per_object.insert(r.object.0, 0);
        }
        Self {
            kept,
            frames_per_object,
            relationships: relationships
                .iter()
                .map(|r| (r.subject.0, r.object.0, 0))
                .collect(),
            boxed: HashSet::new(),
            stats: SequenceStats {
                scenes: 1,
                ..SequenceStats::default()
            },
        }
    }

    /// Adds one frame's `bb.txt` boxes. A box counts when its object maps to a Visual Genome
    /// class and its area is at least the published minimum (the 2D scene graph rule).
    pub fn add_frame(&mut self, boxes: &[InstanceBox]) {
        self.boxed.clear();
        for bb in boxes {
            if !self.kept.contains(&bb.id.0) {
                continue;
            }
            let area = box_area(bb);
            if (area as f64) < DEFAULT_MIN_BOX_AREA {
                continue;
            }
            if self.boxed.insert(bb.id.0) {
                self.stats.boxes += 1;
                *self
                    .stats
                    .box_area_log2
                    .entry(u64::from(area.ilog2()))
                    .or_default() += 1;
            }
        }
        self.stats.frames += 1;
        *self
            .stats
            .boxes_per_frame
            .entry(self.boxed.len() as u64)
            .or_default() += 1;
        for (id, frames) in &mut self.frames_per_object {
            if self.boxed.contains(id) {
                *frames += 1;
            }
        }
        for (subject, object, frames) in &mut self.relationships {
            if self.boxed.contains(subject) && self.boxed.contains(object) {
                *frames += 1;
            }
        }
    }

    /// The scene's sequence counts.
    #[must_use]
    pub fn finish(mut self) -> SequenceStats {
        for frames in self.frames_per_object.values() {
            *self.stats.frames_per_object.entry(*frames).or_default() += 1;
        }
        for (_, _, frames) in &self.relationships {
            *self
                .stats
                .frames_per_relationship
                .entry(*frames)
                .or_default() += 1;
        }
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use schema::mapping::PredicateIndex;
    use schema::objects::{InstanceId, ObjectEntry};

    use super::*;

    fn mapping() -> ClassMapping {
        ClassMapping::new(
            vec![
                ("chair".into(), "chair".into()),
                ("table".into(), "table".into()),
                ("wall".into(), "unknown".into()),
            ],
            vec!["chair".into(), "table".into()],
            vec!["near".into(), "on".into()],
            Path::new("m.json"),
        )
        .expect("mapping")
    }

    fn objects() -> ScanObjects {
        let labels = ["unknown", "chair", "chair", "table", "wall", "vent"];
        ScanObjects {
            scan: "s".into(),
            objects: labels
                .iter()
                .zip(0..)
                .map(|(label, id)| ObjectEntry {
                    id: InstanceId(id),
                    label: (*label).into(),
                })
                .collect(),
        }
    }

    fn rel(s: u32, o: u32, p: &str) -> Relationship {
        Relationship {
            subject: InstanceId(s),
            object: InstanceId(o),
            predicate_index: PredicateIndex(usize::from(p == "on")),
            predicate: p.into(),
        }
    }

    fn bb(id: u32, x1: u32, y1: u32, x2: u32, y2: u32) -> InstanceBox {
        InstanceBox::new(id, x1, y1, x2, y2)
    }

    #[test]
    fn counts_by_hand() {
        let rels = [
            rel(1, 2, "near"),
            rel(2, 1, "near"),
            rel(1, 3, "on"),
            rel(3, 4, "near"),
        ];
        let stats = annotation_stats(Some(&objects()), &rels, &mapping());
        // Ids 1..=5 are objects (0 is "unknown"); wall maps to "unknown", vent is missing.
        assert_eq!(stats.objects, 5);
        assert_eq!(stats.objects_per_class["chair"], 2);
        assert_eq!(stats.objects_per_class["table"], 1);
        assert_eq!(stats.unmapped_objects_per_replica_class["wall"], 1);
        assert_eq!(stats.unmapped_objects_per_replica_class["vent"], 1);
        assert_eq!(stats.relationships_per_predicate["near"], 3);
        // Objects 1 (3 relationships), 2 (2), 3 (2), 4 (1).
        assert_eq!(stats.objects_in_relationships, 4);
        assert_eq!(
            stats.relationships_per_object,
            [(1, 1), (2, 2), (3, 1)].into_iter().collect()
        );
        // Only {1, 2} is annotated both ways.
        assert_eq!(stats.pairs_both_ways, 1);

        let mut counter = SequenceCounter::new(Some(&objects()), &rels, &mapping());
        // Frame 0: 1 and 2 boxed (areas 100 and 1); the wall (4) never counts; 3 has area 0.
        counter.add_frame(&[
            bb(1, 0, 0, 10, 10),
            bb(2, 5, 5, 6, 6),
            bb(4, 0, 0, 50, 50),
            bb(3, 3, 3, 3, 9),
        ]);
        // Frame 1: 1 and 3.
        counter.add_frame(&[bb(0, 0, 0, 99, 99), bb(1, 0, 0, 4, 4), bb(3, 0, 0, 8, 2)]);
        let s = counter.finish();
        assert_eq!((s.frames, s.boxes), (2, 4));
        assert_eq!(s.boxes_per_frame, [(2, 2)].into_iter().collect());
        // Areas 100 (bin 6), 1 (bin 0), 16 (bin 4), 16 (bin 4).
        assert_eq!(
            s.box_area_log2,
            [(0, 1), (4, 2), (6, 1)].into_iter().collect()
        );
        // Object 1: 2 frames, 2: 1, 3: 1, 4: 0.
        assert_eq!(
            s.frames_per_object,
            [(0, 1), (1, 2), (2, 1)].into_iter().collect()
        );
        // 1-2 and 2-1 in frame 0, 1-3 in frame 1, 3-4 never.
        assert_eq!(
            s.frames_per_relationship,
            [(0, 1), (1, 3)].into_iter().collect()
        );
    }
}
