//! How well the geometric suggestions recover a scene's annotated relationships
//! (`annotator --evaluate-suggestions`).

use std::collections::{BTreeMap, BTreeSet};

use schema::Relationship;

use super::propose::Suggestion;
use crate::rules::RuleSet;

/// How well the geometric suggestions recover a scene's relationships.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SuggestionEvaluation {
    /// Ground-truth triplets (the scene's `relationships.json` entries).
    pub num_ground_truth: usize,
    /// Ground-truth triplets whose predicate the suggestions can produce (on, above, under,
    /// near, in).
    pub num_ground_truth_suggestible: usize,
    /// Triplets accepting every suggestion would add (inverses included).
    pub num_suggested: usize,
    /// Suggested triplets in the ground truth.
    pub num_recovered: usize,
    /// Suggested triplets not in the ground truth.
    pub num_false: usize,
    /// Per predicate: (ground truth, recovered, false).
    pub per_predicate: BTreeMap<String, (usize, usize, usize)>,
}

impl std::fmt::Display for SuggestionEvaluation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pct = |a: usize, b: usize| {
            if b == 0 {
                0.0
            } else {
                100.0 * a as f64 / b as f64
            }
        };
        writeln!(
            f,
            "ground truth {}, of which {} with a suggestible predicate (on/above/under/near/in)",
            self.num_ground_truth, self.num_ground_truth_suggestible
        )?;
        writeln!(
            f,
            "suggested {} triplets (inverses included): recovered {} = recall {:.1}% of all, {:.1}% of suggestible; {} false additions",
            self.num_suggested,
            self.num_recovered,
            pct(self.num_recovered, self.num_ground_truth),
            pct(self.num_recovered, self.num_ground_truth_suggestible),
            self.num_false
        )?;
        writeln!(f, "predicate  ground-truth  recovered  false")?;
        for (p, (g, r, x)) in &self.per_predicate {
            writeln!(f, "{p:<10} {g:>12} {r:>10} {x:>6}")?;
        }
        Ok(())
    }
}

/// Compares `suggestions` (with the inverses `rules` add, as accepting each would) against a
/// scene's relationships `ground_truth`.
#[must_use]
pub fn evaluate(
    ground_truth: &[Relationship],
    suggestions: &[Suggestion],
    rules: &RuleSet,
) -> SuggestionEvaluation {
    let gt: BTreeSet<(u32, u32, String)> = ground_truth
        .iter()
        .map(|t| (t.subject.0, t.object.0, t.predicate.clone()))
        .collect();
    let mut predicted: BTreeSet<(u32, u32, String)> = BTreeSet::new();
    for s in suggestions {
        predicted.insert((s.subject, s.object, s.predicate.to_owned()));
        if let Some(inv) = rules.inverse_of(s.predicate) {
            predicted.insert((s.object, s.subject, inv.to_owned()));
        }
    }
    let suggestible = ["on", "above", "under", "near", "in"];
    let mut out = SuggestionEvaluation {
        num_ground_truth: gt.len(),
        num_ground_truth_suggestible: gt
            .iter()
            .filter(|t| suggestible.contains(&t.2.as_str()))
            .count(),
        num_suggested: predicted.len(),
        ..SuggestionEvaluation::default()
    };
    for t in &gt {
        out.per_predicate.entry(t.2.clone()).or_default().0 += 1;
    }
    for t in &predicted {
        let e = out.per_predicate.entry(t.2.clone()).or_default();
        if gt.contains(t) {
            out.num_recovered += 1;
            e.1 += 1;
        } else {
            out.num_false += 1;
            e.2 += 1;
        }
    }
    out
}
