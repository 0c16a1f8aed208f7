//! Why a ground-truth relationship is missed: the evaluation's rule (docs/fross-spec.md section
//! 4) read backwards, one triplet at a time.
//!
//! A triplet `s p o` is recalled when `s` and `o` are matched to nodes, the edge from `s`'s node
//! to `o`'s has votes, `p` ranks first among them, and both nodes have the ground-truth classes
//! ([`super::recall::evaluate`]). Otherwise the first failing step is the reason, in this order:
//!
//! 1. one of the two objects is unmatched and most of the points of both went into the same
//!    node, or the unmatched one's points went mostly into the other's matched node
//!    ([`Diagnosis::Merged`]: FROSS fused them);
//! 2. the subject, the object or both are unmatched ([`Diagnosis::SubjectUnmatched`],
//!    [`Diagnosis::ObjectUnmatched`], [`Diagnosis::BothUnmatched`]);
//! 3. no edge with votes from the subject's node to the object's ([`Diagnosis::EdgeMissing`]);
//! 4. another predicate has more votes, or as many and a higher index (the evaluation's tie
//!    rule) ([`Diagnosis::PredicateOutvoted`], with the vote counts);
//! 5. a matched node has another class ([`Diagnosis::WrongClass`]; predicate recall counts it,
//!    relationship recall does not).
//!
//! Node numbers are indices into [`PredictedScene::nodes`].

use std::collections::HashMap;

use schema::predictions::majority_vote;

use super::matching::{MatchOptions, SceneMatch, match_scene};
use super::{GtScene, PredictedScene};

/// Why one ground-truth triplet is, or is not, recalled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Diagnosis {
    /// Recalled: counted by relationship recall.
    Recalled,
    /// Subject and object put most of their points into this one node.
    Merged {
        /// The node.
        node: usize,
    },
    /// The subject has no matched node.
    SubjectUnmatched {
        /// The node holding most of the subject's points (too few of the node's own, or
        /// another object took it), if any.
        dominant: Option<usize>,
    },
    /// The object has no matched node.
    ObjectUnmatched {
        /// The node holding most of the object's points, if any.
        dominant: Option<usize>,
    },
    /// Neither has a matched node.
    BothUnmatched,
    /// Both matched, but no edge with votes runs from the subject's node to the object's.
    EdgeMissing {
        /// The subject's node.
        subject_node: usize,
        /// The object's node.
        object_node: usize,
        /// Whether the edge the other way (object to subject) has votes.
        reverse_exists: bool,
    },
    /// The edge exists but another predicate wins the vote.
    PredicateOutvoted {
        /// The subject's node.
        subject_node: usize,
        /// The object's node.
        object_node: usize,
        /// Votes for the ground-truth predicate.
        votes: u32,
        /// The winning predicate.
        top_predicate: u32,
        /// Its votes.
        top_votes: u32,
    },
    /// The predicate wins, but a node's class is wrong.
    WrongClass {
        /// The subject's node.
        subject_node: usize,
        /// The object's node.
        object_node: usize,
        /// The subject node's class.
        subject_class: u32,
        /// The object node's class.
        object_class: u32,
    },
}

impl Diagnosis {
    /// Whether the triplet is recalled.
    #[must_use]
    pub fn is_recalled(&self) -> bool {
        matches!(self, Self::Recalled)
    }

    /// A short sentence: nodes named by `node_name`, predicates and classes by name.
    #[must_use]
    pub fn describe(
        &self,
        node_name: &dyn Fn(usize) -> String,
        classes: &[String],
        predicates: &[String],
    ) -> String {
        let predicate = |p: u32| predicates.get(p as usize).map_or("?", String::as_str);
        let class = |c: u32| classes.get(c as usize).map_or("?", String::as_str);
        let most = |dominant: &Option<usize>| match dominant {
            Some(n) => format!(" (most of its points are in node {})", node_name(*n)),
            None => " (no node has points on it)".to_owned(),
        };
        match self {
            Self::Recalled => "recalled".to_owned(),
            Self::Merged { node } => format!(
                "subject and object merged into one node ({})",
                node_name(*node)
            ),
            Self::SubjectUnmatched { dominant } => format!("subject unmatched{}", most(dominant)),
            Self::ObjectUnmatched { dominant } => format!("object unmatched{}", most(dominant)),
            Self::BothUnmatched => "subject and object unmatched".to_owned(),
            Self::EdgeMissing {
                subject_node,
                object_node,
                reverse_exists,
            } => format!(
                "edge missing: no votes from node {} to node {}{}",
                node_name(*subject_node),
                node_name(*object_node),
                if *reverse_exists {
                    " (the edge the other way has votes)"
                } else {
                    ""
                }
            ),
            Self::PredicateOutvoted {
                votes,
                top_predicate,
                top_votes,
                ..
            } => format!(
                "predicate outvoted: `{}` has {top_votes} votes, the ground truth {votes}{}",
                predicate(*top_predicate),
                if top_votes == votes {
                    " (a tie goes to the higher predicate index)"
                } else {
                    ""
                }
            ),
            Self::WrongClass {
                subject_class,
                object_class,
                ..
            } => format!(
                "predicate right, but the nodes are classed `{}` and `{}`",
                class(*subject_class),
                class(*object_class)
            ),
        }
    }
}

/// The diagnosis of every ground-truth triplet of `gt` (in annotation order), given the
/// matching of `predicted`'s nodes to `gt`'s objects.
#[must_use]
pub fn diagnose(gt: &GtScene, predicted: &PredictedScene, matching: &SceneMatch) -> Vec<Diagnosis> {
    let index_of_id: HashMap<u32, usize> = gt
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| (o.id, i))
        .collect();
    let mut edge_of: HashMap<(usize, usize), &[u32]> = HashMap::new();
    for edge in &predicted.edges {
        if edge.counts.iter().any(|&c| c > 0) {
            edge_of.insert((edge.subject, edge.object), &edge.counts);
        }
    }
    let matched = |object: Option<usize>| object.and_then(|o| *matching.object_to_node.get(o)?);
    let dominant = |object: Option<usize>| {
        object.and_then(|o| {
            matching
                .dominant_node
                .get(o)
                .copied()
                .flatten()
                .map(|(n, _)| n)
        })
    };
    gt.triplets
        .iter()
        .map(|t| {
            let (s, o) = (
                index_of_id.get(&t.subject_id).copied(),
                index_of_id.get(&t.object_id).copied(),
            );
            let (s_node, o_node) = (matched(s), matched(o));
            let (Some(s_node), Some(o_node)) = (s_node, o_node) else {
                let (s_dom, o_dom) = (dominant(s), dominant(o));
                // Where each one's points went: its matched node, else its dominant node.
                let (s_key, o_key) = (s_node.or(s_dom), o_node.or(o_dom));
                if let (Some(a), Some(b)) = (s_dom, o_dom)
                    && a == b
                {
                    return Diagnosis::Merged { node: a };
                }
                if let (Some(a), Some(b)) = (s_key, o_key)
                    && a == b
                {
                    return Diagnosis::Merged { node: a };
                }
                return match (s_node, o_node) {
                    (None, None) => Diagnosis::BothUnmatched,
                    (None, _) => Diagnosis::SubjectUnmatched { dominant: s_dom },
                    _ => Diagnosis::ObjectUnmatched { dominant: o_dom },
                };
            };
            let Some(counts) = edge_of.get(&(s_node, o_node)) else {
                return Diagnosis::EdgeMissing {
                    subject_node: s_node,
                    object_node: o_node,
                    reverse_exists: edge_of.contains_key(&(o_node, s_node)),
                };
            };
            let votes = counts.get(t.predicate as usize).copied().unwrap_or(0);
            if let Some((top, top_votes)) = majority_vote(counts)
                && top != t.predicate
            {
                return Diagnosis::PredicateOutvoted {
                    subject_node: s_node,
                    object_node: o_node,
                    votes,
                    top_predicate: top,
                    top_votes,
                };
            }
            let class_of = |i: Option<usize>| i.map(|i| gt.objects[i].class);
            let (subject_class, object_class) =
                (predicted.nodes[s_node].class, predicted.nodes[o_node].class);
            if class_of(s) != Some(subject_class) || class_of(o) != Some(object_class) {
                return Diagnosis::WrongClass {
                    subject_node: s_node,
                    object_node: o_node,
                    subject_class,
                    object_class,
                };
            }
            Diagnosis::Recalled
        })
        .collect()
}

/// Matches `predicted` to `gt` and diagnoses every triplet (see [`diagnose`]).
#[must_use]
pub fn explain_scene(
    gt: &GtScene,
    predicted: &PredictedScene,
    options: &MatchOptions,
) -> (SceneMatch, Vec<Diagnosis>) {
    let matching = match_scene(gt, &predicted.nodes, options);
    let diagnoses = diagnose(gt, predicted, &matching);
    (matching, diagnoses)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{GtObject, GtTriplet, PredictedEdge, PredictedNode, evaluate};

    /// Three objects (ids 10, 20, 30; classes 1, 2, 3), each ten points on a line at x = 0, 1,
    /// 2 m: a node whose points are one object's points matches it (share 1, no second object).
    fn gt(triplets: &[(u32, u32, u32)]) -> GtScene {
        let mut gt = GtScene {
            name: "s".into(),
            objects: vec![
                GtObject { id: 10, class: 1 },
                GtObject { id: 20, class: 2 },
                GtObject { id: 30, class: 3 },
            ],
            ..GtScene::default()
        };
        for object in 0..3u32 {
            for k in 0..10 {
                gt.points
                    .push([f64::from(object), f64::from(k) * 0.01, 0.0]);
                gt.point_objects.push(object);
            }
        }
        gt.triplets = triplets
            .iter()
            .map(|&(subject_id, object_id, predicate)| GtTriplet {
                subject_id,
                object_id,
                predicate,
            })
            .collect();
        gt
    }

    /// A node of `class` with the points of the given objects (indices 0..3).
    fn node(class: u32, objects: &[u32]) -> PredictedNode {
        PredictedNode {
            class,
            points: objects
                .iter()
                .flat_map(|&o| (0..10).map(move |k| [f64::from(o), f64::from(k) * 0.01, 0.0]))
                .collect(),
        }
    }

    fn edge(subject: usize, object: usize, counts: &[u32]) -> PredictedEdge {
        PredictedEdge {
            subject,
            object,
            counts: counts.to_vec(),
        }
    }

    fn run(gt: &GtScene, predicted: &PredictedScene) -> Vec<Diagnosis> {
        let (_, d) = explain_scene(gt, predicted, &MatchOptions::default());
        // Consistent with the evaluation: recalled exactly when relationship recall counts it.
        let report = evaluate(
            &[(gt.clone(), predicted.clone())],
            &MatchOptions::default(),
            5,
        );
        for (t, d) in report.triplets.iter().zip(&d) {
            assert_eq!(t.relationship_hit(), d.is_recalled(), "{t:?} {d:?}");
        }
        d
    }

    #[test]
    fn a_voted_edge_between_matched_nodes_is_recalled() {
        // 10 -p0-> 20; nodes 0 and 1 are the objects, the edge votes predicate 0 three times.
        let gt = gt(&[(10, 20, 0)]);
        let predicted = PredictedScene {
            nodes: vec![node(1, &[0]), node(2, &[1])],
            edges: vec![edge(0, 1, &[3, 1])],
        };
        assert_eq!(run(&gt, &predicted), vec![Diagnosis::Recalled]);
    }

    #[test]
    fn an_object_without_a_node_is_unmatched() {
        let gt = gt(&[(10, 20, 0), (20, 10, 0), (10, 30, 0)]);
        // Only object 10 (index 0) has a node.
        let predicted = PredictedScene {
            nodes: vec![node(1, &[0])],
            edges: vec![],
        };
        assert_eq!(
            run(&gt, &predicted),
            vec![
                Diagnosis::ObjectUnmatched { dominant: None },
                Diagnosis::SubjectUnmatched { dominant: None },
                Diagnosis::ObjectUnmatched { dominant: None },
            ]
        );
        // No node at all: both unmatched.
        let empty = PredictedScene::default();
        assert_eq!(run(&gt, &empty)[0], Diagnosis::BothUnmatched);
    }

    #[test]
    fn two_objects_in_one_node_are_merged() {
        // Node 0 holds all points of 10 and 20: shares 0.5 and 0.5, second / first = 1 > 0.75,
        // so it matches neither; both objects' points are mostly in node 0.
        let gt = gt(&[(10, 20, 0)]);
        let predicted = PredictedScene {
            nodes: vec![node(1, &[0, 1])],
            edges: vec![],
        };
        assert_eq!(run(&gt, &predicted), vec![Diagnosis::Merged { node: 0 }]);
        // Node 0 holds 10's points plus 20's first 3 (share 10/13 >= 0.5, ratio 0.3): it matches
        // 10, and most of 20's points (3 of its 10; no other node has any) are in node 0 too.
        let mut merged = node(1, &[0]);
        merged
            .points
            .extend((0..3).map(|k| [1.0, f64::from(k) * 0.01, 0.0]));
        let predicted = PredictedScene {
            nodes: vec![merged],
            edges: vec![],
        };
        assert_eq!(run(&gt, &predicted), vec![Diagnosis::Merged { node: 0 }]);
    }

    #[test]
    fn an_unmatched_object_names_the_node_that_took_its_points() {
        // Node 1 holds 20's points and 30's (shares 0.5 / 0.5): unmatched; 10 is node 0.
        let gt = gt(&[(10, 20, 0)]);
        let predicted = PredictedScene {
            nodes: vec![node(1, &[0]), node(2, &[1, 2])],
            edges: vec![],
        };
        assert_eq!(
            run(&gt, &predicted),
            vec![Diagnosis::ObjectUnmatched { dominant: Some(1) }]
        );
    }

    #[test]
    fn matched_nodes_without_a_voted_edge_miss_the_edge() {
        let gt = gt(&[(10, 20, 0), (10, 30, 1)]);
        // 1 -> 0 has votes (the reverse of the first triplet); 0 -> 2 has an all-zero edge.
        let predicted = PredictedScene {
            nodes: vec![node(1, &[0]), node(2, &[1]), node(3, &[2])],
            edges: vec![edge(1, 0, &[2]), edge(0, 2, &[0, 0])],
        };
        assert_eq!(
            run(&gt, &predicted),
            vec![
                Diagnosis::EdgeMissing {
                    subject_node: 0,
                    object_node: 1,
                    reverse_exists: true
                },
                Diagnosis::EdgeMissing {
                    subject_node: 0,
                    object_node: 2,
                    reverse_exists: false
                },
            ]
        );
    }

    #[test]
    fn a_predicate_with_fewer_votes_or_a_lost_tie_is_outvoted() {
        let gt = gt(&[(10, 20, 0), (10, 30, 0)]);
        // 0 -> 1: predicate 1 has 4 votes, the ground truth 0 has 2. 0 -> 2: a 3 / 3 tie, which
        // the higher index (1) wins.
        let predicted = PredictedScene {
            nodes: vec![node(1, &[0]), node(2, &[1]), node(3, &[2])],
            edges: vec![edge(0, 1, &[2, 4]), edge(0, 2, &[3, 3])],
        };
        assert_eq!(
            run(&gt, &predicted),
            vec![
                Diagnosis::PredicateOutvoted {
                    subject_node: 0,
                    object_node: 1,
                    votes: 2,
                    top_predicate: 1,
                    top_votes: 4
                },
                Diagnosis::PredicateOutvoted {
                    subject_node: 0,
                    object_node: 2,
                    votes: 3,
                    top_predicate: 1,
                    top_votes: 3
                },
            ]
        );
        let d = run(&gt, &predicted)[0];
        let names = ["on".to_owned(), "near".to_owned()];
        assert_eq!(
            d.describe(&|n| n.to_string(), &[], &names),
            "predicate outvoted: `near` has 4 votes, the ground truth 2"
        );
    }

    #[test]
    fn a_node_of_another_class_loses_the_relationship() {
        let gt = gt(&[(10, 20, 0)]);
        // Node 1 matches object 20 (class 2) geometrically but is classed 4.
        let predicted = PredictedScene {
            nodes: vec![node(1, &[0]), node(4, &[1])],
            edges: vec![edge(0, 1, &[1])],
        };
        assert_eq!(
            run(&gt, &predicted),
            vec![Diagnosis::WrongClass {
                subject_node: 0,
                object_node: 1,
                subject_class: 1,
                object_class: 4
            }]
        );
    }
}
