//! The published labeller's rules for a new relationship, and its inverse rules (`near` both
//! ways, `above` adds `under`: [`schema::relationships::INVERSE_RULES`]) as a configurable table.

use std::collections::BTreeMap;

use schema::mapping::ClassLookup;
use schema::{ClassMapping, InstanceId, Relationship};
use serde::{Deserialize, Serialize};

/// The Visual Genome class the mapping gives `replica_class`: `None` when the class is not in
/// the mapping or maps to `"unknown"`. A name outside `VisualGenome_list` counts (the published
/// labeller only refused `"unknown"`; the annotator itself only writes the 150 classes).
#[must_use]
pub fn vg_class_of<'a>(mapping: &'a ClassMapping, replica_class: &str) -> Option<&'a str> {
    match mapping.lookup(replica_class) {
        ClassLookup::Class(_, name) | ClassLookup::NotInVisualGenome(name) => Some(name),
        ClassLookup::Missing | ClassLookup::Unknown => None,
    }
}

/// Why a relationship was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RuleError {
    /// The predicate is not one of the 50 Visual Genome predicates.
    #[error("unknown predicate {0:?} (not one of VisualGenome_rel)")]
    UnknownPredicate(String),
    /// The id is not an instance of the scene.
    #[error("id {id} is outside the scene (ids 0..{num_ids})")]
    IdOutsideScene {
        /// The id.
        id: i64,
        /// Number of instance ids of the scene.
        num_ids: usize,
    },
    /// The id's Replica class has no Visual Genome class.
    #[error("id {id} ({class}) has no Visual Genome class")]
    NoVgClass {
        /// The id.
        id: u32,
        /// Its Replica class.
        class: String,
    },
    /// Subject and object are the same instance.
    #[error("subject and object are both {0}")]
    SelfRelation(u32),
    /// The triplet exists already.
    #[error("{0} exists already")]
    Duplicate(String),
    /// The text is not `subject predicate object`.
    #[error("expected `subject_id predicate object_id`, got {0:?}")]
    Syntax(String),
    /// Nothing to apply: a part of the triplet or the scene is missing.
    #[error("{0}")]
    Incomplete(String),
}

/// One inverse rule: adding `subject predicate object` also adds `object inverse subject`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InverseRule {
    /// The predicate that triggers the rule.
    pub predicate: String,
    /// The predicate of the swapped pair.
    pub inverse: String,
    /// Whether the rule is applied.
    pub enabled: bool,
}

/// The inverse rules.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RuleSet {
    /// Rules in display order.
    pub inverses: Vec<InverseRule>,
}

impl Default for RuleSet {
    /// The published labeller's rules ([`schema::relationships::INVERSE_RULES`]), on, and the
    /// converse of each asymmetric one (`under` adds `above`), off.
    fn default() -> Self {
        let rule = |p: &str, i: &str, enabled| InverseRule {
            predicate: p.to_owned(),
            inverse: i.to_owned(),
            enabled,
        };
        let published = schema::relationships::INVERSE_RULES;
        let mut inverses: Vec<InverseRule> =
            published.iter().map(|(p, i)| rule(p, i, true)).collect();
        inverses.extend(
            published
                .iter()
                .filter(|(p, i)| p != i)
                .map(|(p, i)| rule(i, p, false)),
        );
        Self { inverses }
    }
}

impl RuleSet {
    /// The inverse predicate of `predicate`, when an enabled rule has one.
    #[must_use]
    pub fn inverse_of(&self, predicate: &str) -> Option<&str> {
        self.inverses
            .iter()
            .find(|r| r.enabled && r.predicate == predicate)
            .map(|r| r.inverse.as_str())
    }
}

/// What the rules need to know about a scene.
pub struct SceneFacts<'a> {
    /// Replica class per instance id (`0..num_ids`).
    pub labels: &'a BTreeMap<u32, String>,
    /// Number of instance ids of the scene.
    pub num_ids: usize,
    /// The class mapping (and the predicate list).
    pub mapping: &'a ClassMapping,
}

impl SceneFacts<'_> {
    /// Checks that `id` is in the scene and its class has a Visual Genome class.
    ///
    /// # Errors
    /// [`RuleError::IdOutsideScene`] or [`RuleError::NoVgClass`].
    pub fn check_id(&self, id: i64) -> Result<u32, RuleError> {
        let outside = RuleError::IdOutsideScene {
            id,
            num_ids: self.num_ids,
        };
        let Ok(id) = u32::try_from(id) else {
            return Err(outside);
        };
        if id as usize >= self.num_ids {
            return Err(outside);
        }
        let class = self.labels.get(&id).map_or("unknown", String::as_str);
        if vg_class_of(self.mapping, class).is_none() {
            return Err(RuleError::NoVgClass {
                id,
                class: class.to_owned(),
            });
        }
        Ok(id)
    }
}

/// Builds the triplets one new relationship adds: the primary one, then its inverse when an
/// enabled rule has one and it does not exist yet.
///
/// # Errors
/// The published refusals (unknown predicate, id outside the scene, id without a Visual Genome
/// class, duplicate) and a self relation.
pub fn new_relationship(
    facts: &SceneFacts<'_>,
    rules: &RuleSet,
    existing: &[Relationship],
    subject: i64,
    predicate: &str,
    object: i64,
) -> Result<Vec<Relationship>, RuleError> {
    let Some(predicate_index) = facts.mapping.predicate_index(predicate) else {
        return Err(RuleError::UnknownPredicate(predicate.to_owned()));
    };
    let subject = facts.check_id(subject)?;
    let object = facts.check_id(object)?;
    if subject == object {
        return Err(RuleError::SelfRelation(subject));
    }
    let primary = Relationship {
        subject: InstanceId(subject),
        object: InstanceId(object),
        predicate_index,
        predicate: predicate.to_owned(),
    };
    if existing.iter().any(|t| t.same(&primary)) {
        return Err(RuleError::Duplicate(primary.text()));
    }
    let mut out = vec![primary];
    if let Some(inverse) = rules.inverse_of(predicate)
        && let Some(inverse_index) = facts.mapping.predicate_index(inverse)
    {
        let derived = Relationship {
            subject: InstanceId(object),
            object: InstanceId(subject),
            predicate_index: inverse_index,
            predicate: inverse.to_owned(),
        };
        if !existing.iter().any(|t| t.same(&derived)) && !derived.same(&out[0]) {
            out.push(derived);
        }
    }
    Ok(out)
}

/// The triplets deleting `target` removes: itself and, when an enabled rule derives one from
/// it, its inverse (if present), so that a deletion never leaves a one-way `near`.
#[must_use]
pub fn deletion(
    rules: &RuleSet,
    existing: &[Relationship],
    target: &Relationship,
) -> Vec<Relationship> {
    let mut out = vec![target.clone()];
    let partner = rules.inverse_of(&target.predicate).and_then(|inverse| {
        existing.iter().find(|t| {
            t.subject == target.object && t.object == target.subject && t.predicate == inverse
        })
    });
    if let Some(p) = partner
        && !p.same(target)
    {
        out.push(p.clone());
    }
    out
}

/// Parses `subject_id predicate object_id` (the predicate may contain spaces: `12 attached to 7`).
///
/// # Errors
/// [`RuleError::Syntax`] when the ends are not integers.
pub fn parse_triplet_text(text: &str) -> Result<(i64, String, i64), RuleError> {
    let words: Vec<&str> = text.split_whitespace().collect();
    let syntax = || RuleError::Syntax(text.to_owned());
    if words.len() < 3 {
        return Err(syntax());
    }
    let subject = words[0].parse::<i64>().map_err(|_| syntax())?;
    let object = words[words.len() - 1]
        .parse::<i64>()
        .map_err(|_| syntax())?;
    Ok((subject, words[1..words.len() - 1].join(" "), object))
}

/// The predicates ordered most used first (over every scan of `relationships`), ties in the
/// `VisualGenome_rel` order.
#[must_use]
pub fn predicates_by_use<'a>(
    mapping: &'a ClassMapping,
    all: impl Iterator<Item = &'a Relationship>,
) -> Vec<(&'a str, usize)> {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for t in all {
        *counts.entry(t.predicate.as_str()).or_default() += 1;
    }
    let mut out: Vec<(usize, &str, usize)> = mapping
        .vg_predicates()
        .iter()
        .enumerate()
        .map(|(i, p)| (i, p.as_str(), counts.get(p.as_str()).copied().unwrap_or(0)))
        .collect();
    out.sort_by(|a, b| b.2.cmp(&a.2).then(a.0.cmp(&b.0)));
    out.into_iter().map(|(_, p, n)| (p, n)).collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn mapping() -> ClassMapping {
        ClassMapping::read(std::path::Path::new(crate::testing::PUBLISHED_MAPPING_PATH)).unwrap()
    }

    /// A relationship from its four file fields.
    pub(crate) fn rel(subject: u32, object: u32, index: usize, predicate: &str) -> Relationship {
        Relationship {
            subject: InstanceId(subject),
            object: InstanceId(object),
            predicate_index: schema::PredicateIndex(index),
            predicate: predicate.to_owned(),
        }
    }

    fn labels() -> BTreeMap<u32, String> {
        // 0 unknown, 1 table, 2 cup (book), 3 wall ("unknown" VG class in the published map: bathtub)
        [(0, "unknown"), (1, "table"), (2, "book"), (3, "bathtub")]
            .into_iter()
            .map(|(i, s)| (i, s.to_owned()))
            .collect()
    }

    #[test]
    fn published_refusals() {
        let m = mapping();
        let l = labels();
        let facts = SceneFacts {
            labels: &l,
            num_ids: 4,
            mapping: &m,
        };
        let r = RuleSet::default();
        assert_eq!(
            new_relationship(&facts, &r, &[], 2, "sits on", 1),
            Err(RuleError::UnknownPredicate("sits on".into()))
        );
        assert!(matches!(
            new_relationship(&facts, &r, &[], 4, "on", 1),
            Err(RuleError::IdOutsideScene { id: 4, num_ids: 4 })
        ));
        // The published labeller let -1 through (Python negative indexing); we do not.
        assert!(matches!(
            new_relationship(&facts, &r, &[], -1, "on", 1),
            Err(RuleError::IdOutsideScene { id: -1, .. })
        ));
        assert!(matches!(
            new_relationship(&facts, &r, &[], 3, "on", 1),
            Err(RuleError::NoVgClass { id: 3, .. })
        ));
        assert!(matches!(
            new_relationship(&facts, &r, &[], 0, "on", 1),
            Err(RuleError::NoVgClass { id: 0, .. })
        ));
        let added = new_relationship(&facts, &r, &[], 2, "on", 1).unwrap();
        // "on" is index 30 of VisualGenome_rel; no inverse rule.
        assert_eq!(added, vec![rel(2, 1, 30, "on")]);
        assert_eq!(
            new_relationship(&facts, &r, &added, 2, "on", 1),
            Err(RuleError::Duplicate("2 on 1".into()))
        );
    }

    #[test]
    fn inverse_rules_and_their_switch() {
        let m = mapping();
        let l = labels();
        let facts = SceneFacts {
            labels: &l,
            num_ids: 4,
            mapping: &m,
        };
        let mut r = RuleSet::default();
        // near = 28, above = 0, under = 42 in VisualGenome_rel.
        assert_eq!(
            new_relationship(&facts, &r, &[], 2, "near", 1).unwrap(),
            vec![rel(2, 1, 28, "near"), rel(1, 2, 28, "near")]
        );
        assert_eq!(
            new_relationship(&facts, &r, &[], 2, "above", 1).unwrap(),
            vec![rel(2, 1, 0, "above"), rel(1, 2, 42, "under")]
        );
        // The derived inverse is not duplicated when it exists already.
        let existing = vec![rel(1, 2, 42, "under")];
        assert_eq!(
            new_relationship(&facts, &r, &existing, 2, "above", 1)
                .unwrap()
                .len(),
            1
        );
        // "under" adds nothing by default (published behaviour).
        assert_eq!(
            new_relationship(&facts, &r, &[], 1, "under", 2)
                .unwrap()
                .len(),
            1
        );
        r.inverses[0].enabled = false;
        assert_eq!(
            new_relationship(&facts, &r, &[], 2, "near", 1)
                .unwrap()
                .len(),
            1
        );
    }

    #[test]
    fn deletion_takes_the_inverse_along() {
        let r = RuleSet::default();
        let a = rel(2, 1, 28, "near");
        let b = rel(1, 2, 28, "near");
        let c = rel(2, 1, 30, "on");
        let all = vec![a.clone(), c.clone(), b.clone()];
        assert_eq!(deletion(&r, &all, &a), vec![a.clone(), b]);
        assert_eq!(deletion(&r, &all, &c), vec![c]);
    }

    #[test]
    fn parse_text() {
        assert_eq!(
            parse_triplet_text("12 attached to 7").unwrap(),
            (12, "attached to".into(), 7)
        );
        assert_eq!(parse_triplet_text(" 3 on 4 ").unwrap(), (3, "on".into(), 4));
        assert!(parse_triplet_text("a on 4").is_err());
        assert!(parse_triplet_text("3 4").is_err());
    }

    #[test]
    fn most_used_first() {
        let m = mapping();
        let t = [
            rel(1, 2, 30, "on"),
            rel(1, 3, 30, "on"),
            rel(1, 2, 28, "near"),
        ];
        let order = predicates_by_use(&m, t.iter());
        assert_eq!(order[0], ("on", 2));
        assert_eq!(order[1], ("near", 1));
        assert_eq!(order[2], ("above", 0));
        assert_eq!(order.len(), 50);
    }
}
