//! Comparing our FROSS predictions with the published `Merging/main.py` outputs of the golden
//! fixtures (`tests/fixtures/fross/reference/`, `tests/fixtures/3rscan/expected/`).

use std::collections::HashMap;

use schema::predictions::ScenePredictions;
use serde_json::Value;

/// Asserts that `actual` is the published `expected` to a relative error of 1e-9 (the published
/// outputs are float64 printed with 17 digits; the order of summation may differ in the last
/// bits).
///
/// # Panics
/// When it is not, naming `what`.
pub fn assert_close(actual: f64, expected: f64, what: &str) {
    let error = (actual - expected).abs() / expected.abs().max(f64::MIN_POSITIVE);
    assert!(
        error <= 1e-9 || actual == expected,
        "{what}: {actual} vs published {expected} (relative error {error:e})"
    );
}

fn number(value: &Value, what: &str) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: expected a number, found {value}"))
}

/// Asserts that one scene of our predictions is the published scene `expected`
/// (`{"objects": [{"class", "num_points"?, "mean", "cov", "points"}], "edges": [{"subject",
/// "object", "counts"}]}`): as many nodes; per node in slot order its class, point count,
/// mean, covariance and points ([`assert_close`]); the edges by node index with their raw
/// predicate counts, and at least one edge.
///
/// # Panics
/// At the first difference, naming the scene, the node and the value.
pub fn assert_scene_matches(scene: &ScenePredictions, expected: &Value) {
    let objects = expected["objects"].as_array().expect("objects");
    assert_eq!(
        scene.nodes.len(),
        objects.len(),
        "{}: node count",
        scene.scene
    );
    let mut index_of_id = HashMap::new();
    for (i, (node, object)) in scene.nodes.iter().zip(objects).enumerate() {
        index_of_id.insert(node.id, i);
        let place = format!("{} node {i}", scene.scene);
        assert_eq!(
            Some(u64::from(node.class)),
            object["class"].as_u64(),
            "{place}: class"
        );
        let points = object["points"].as_array().expect("points");
        assert_eq!(node.points.len(), points.len(), "{place}: points");
        if let Some(count) = object.get("num_points") {
            assert_eq!(Some(node.points.len() as u64), count.as_u64(), "{place}");
        }
        for axis in 0..3 {
            let mean = format!("{place} mean");
            assert_close(node.mean[axis], number(&object["mean"][axis], &mean), &mean);
            for col in 0..3 {
                let what = format!("{place} cov[{axis}][{col}]");
                let published = number(&object["cov"][axis][col], &what);
                assert_close(node.covariance[axis][col], published, &what);
            }
        }
        for (p, q) in node.points.iter().zip(points) {
            for axis in 0..3 {
                let what = format!("{place} point");
                assert_close(p[axis], number(&q[axis], &what), &what);
            }
        }
    }
    let mut ours: Vec<(usize, usize, Vec<u64>)> = scene
        .edges
        .iter()
        .map(|e| {
            let counts = e.counts.iter().map(|&c| u64::from(c)).collect();
            (index_of_id[&e.subject], index_of_id[&e.object], counts)
        })
        .collect();
    let mut theirs: Vec<(usize, usize, Vec<u64>)> = expected["edges"]
        .as_array()
        .expect("edges")
        .iter()
        .map(|e| {
            let counts = e["counts"].as_array().expect("counts");
            (
                e["subject"].as_u64().expect("subject") as usize,
                e["object"].as_u64().expect("object") as usize,
                counts.iter().map(|c| c.as_u64().expect("count")).collect(),
            )
        })
        .collect();
    ours.sort();
    theirs.sort();
    assert!(!theirs.is_empty(), "{}: the fixture has edges", scene.scene);
    assert_eq!(ours, theirs, "{}: edges and counts", scene.scene);
}

/// Asserts that the ranks of our `eval --json` report `ours` are those of the published
/// `evaluate.py` output `theirs`: per ground-truth object its scan, id, class and rank, per
/// triplet its scan, ids, predicate and predicate rank, and a relationship hit exactly where
/// the published relationship rank is 0.
///
/// # Panics
/// At the first difference, naming the object or triplet.
pub fn assert_ranks_match(ours: &Value, theirs: &Value) {
    let ranks = |report: &Value, kind: &str| -> Vec<Value> {
        report["ranks"][kind].as_array().expect("ranks").clone()
    };
    let (our_objects, their_objects) = (ranks(ours, "objects"), ranks(theirs, "objects"));
    assert_eq!(our_objects.len(), their_objects.len(), "ranked objects");
    for (o, t) in our_objects.iter().zip(&their_objects) {
        for field in ["scan", "id", "class", "rank"] {
            assert_eq!(o[field], t[field], "object {t}: {field}");
        }
    }
    let (our_triplets, their_triplets) =
        (ranks(ours, "relationships"), ranks(theirs, "relationships"));
    assert_eq!(our_triplets.len(), their_triplets.len(), "ranked triplets");
    for (o, t) in our_triplets.iter().zip(&their_triplets) {
        for field in [
            "scan",
            "subject_id",
            "object_id",
            "predicate",
            "predicate_rank",
        ] {
            assert_eq!(o[field], t[field], "triplet {t}: {field}");
        }
        assert_eq!(
            o["relationship_hit"].as_bool(),
            Some(t["relationship_rank"].as_u64() == Some(0)),
            "triplet {t}: relationship hit"
        );
    }
}
