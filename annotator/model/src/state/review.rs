//! Review marks of the open scene (pairs considered, objects done: the sidecar
//! `ROOT/annotator/review/<scene>.json`) and the coverage they give.

use std::collections::BTreeSet;

use super::AnnotatorState;
use crate::files::ReviewDoc;
use crate::history::Edit;

/// Review coverage of the open scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Coverage {
    /// Eligible objects (with a Visual Genome class) nobody looked at: no relationship, no
    /// considered pair, not marked done.
    pub unvisited_objects: Vec<u32>,
    /// Nearby eligible pairs without a relationship either way and not marked considered.
    pub unvisited_pairs: Vec<[u32; 2]>,
    /// Number of eligible objects.
    pub num_objects: usize,
    /// Number of nearby pairs.
    pub num_pairs: usize,
}

impl AnnotatorState {
    /// The open scene's review sidecar.
    #[must_use]
    pub fn review(&self) -> Option<&ReviewDoc> {
        self.reviews.get(self.scene_name()?)
    }

    /// Marks a pair "considered: no relationship" (or an object as done when `a == b`), or
    /// removes the mark.
    pub fn mark_considered(&mut self, a: u32, b: u32, considered: bool) {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return;
        };
        let pair = [a.min(b), a.max(b)];
        let present = self.reviews.get(&scan).is_some_and(|r| {
            if a == b {
                r.done_objects.contains(&a)
            } else {
                r.considered_pairs.contains(&pair)
            }
        });
        if present != considered {
            self.apply(Edit::Review {
                scan,
                pair,
                considered,
            });
        }
    }

    /// Whether a pair is marked considered.
    #[must_use]
    pub fn is_considered(&self, a: u32, b: u32) -> bool {
        self.review()
            .is_some_and(|r| r.considered_pairs.contains(&[a.min(b), a.max(b)]))
    }

    /// Review coverage of the open scene.
    #[must_use]
    pub fn coverage(&self) -> Coverage {
        let Some(scene) = &self.scene else {
            return Coverage::default();
        };
        let eligible = self.eligible_ids();
        let rels = self.scene_relationships();
        let review = self.review();
        let mut seen: BTreeSet<u32> = BTreeSet::new();
        let mut related: BTreeSet<[u32; 2]> = BTreeSet::new();
        for t in rels {
            let (a, b) = (t.subject.0, t.object.0);
            seen.insert(a);
            seen.insert(b);
            related.insert([a.min(b), a.max(b)]);
        }
        if let Some(r) = review {
            for p in &r.considered_pairs {
                seen.insert(p[0]);
                seen.insert(p[1]);
            }
            seen.extend(r.done_objects.iter().copied());
        }
        let with_box: BTreeSet<u32> = eligible
            .iter()
            .copied()
            .filter(|i| scene.boxes.contains_key(i) || scene.labels.contains_key(i))
            .collect();
        let pairs = &self.nearby_pairs_cache;
        Coverage {
            unvisited_objects: with_box
                .iter()
                .copied()
                .filter(|i| !seen.contains(i))
                .collect(),
            unvisited_pairs: pairs
                .iter()
                .copied()
                .filter(|p| {
                    !related.contains(p) && !review.is_some_and(|r| r.considered_pairs.contains(p))
                })
                .collect(),
            num_objects: with_box.len(),
            num_pairs: pairs.len(),
        }
    }
}
