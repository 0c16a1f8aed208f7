//! `replica-ssg synth`: the relationships are true of the written geometry (checked on the
//! semantic mesh's vertices, independently of the generator), follow the published
//! annotator's rules, and cover the predicates the issue asks for.

use crate::synth_common;

use std::collections::{BTreeMap, BTreeSet};

use synth_common::{ROOM_FACTS, instance_bounds, published_mapping, read_json, read_ply, synth};

type Bounds = ([f64; 3], [f64; 3]);

fn gap(a: &Bounds, b: &Bounds) -> f64 {
    (0..3)
        .map(|k| (b.0[k] - a.1[k]).max(a.0[k] - b.1[k]).max(0.0))
        .map(|d| d * d)
        .sum::<f64>()
        .sqrt()
}

fn centre(b: &Bounds) -> [f64; 3] {
    [0, 1, 2].map(|k| f64::midpoint(b.0[k], b.1[k]))
}

fn inside_xy(point: [f64; 3], b: &Bounds, margin: f64) -> bool {
    (0..2).all(|k| point[k] >= b.0[k] - margin && point[k] <= b.1[k] + margin)
}

#[test]
fn relationships_are_true_of_the_geometry() {
    for seed in [0, 7, 1234] {
        let dir = tempfile::tempdir().unwrap();
        synth(dir.path(), "rel", seed);
        let scene = dir.path().join("data/rel");
        let semantic = read_ply(&scene.join("habitat/mesh_semantic.ply"), true);
        let bounds = instance_bounds(&semantic);
        // Heights of every vertex per instance, to find support surfaces.
        let mut heights: BTreeMap<u16, Vec<f64>> = BTreeMap::new();
        for (quad, &id) in semantic.quads.iter().zip(&semantic.object_ids) {
            for &v in quad {
                heights
                    .entry(id)
                    .or_default()
                    .push(f64::from(semantic.positions[v as usize][2]));
            }
        }
        let info = read_json(&scene.join("habitat/info_semantic.json"));
        let class_of: BTreeMap<u16, String> = info["objects"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| {
                (
                    o["id"].as_u64().unwrap() as u16,
                    o["class_name"].as_str().unwrap().to_owned(),
                )
            })
            .collect();
        let mapping = published_mapping();
        let predicates = mapping["VisualGenome_rel"].as_array().unwrap();
        let relationships = read_json(&dir.path().join("ReplicaSSG/relationships.json"));
        let list = relationships["scans"][0]["relationships"]
            .as_array()
            .unwrap();
        let mut triplets = BTreeSet::new();
        let mut used = BTreeSet::new();
        for r in list {
            let s = r[0].as_u64().unwrap() as u16;
            let o = r[1].as_u64().unwrap() as u16;
            let index = r[2].as_u64().unwrap() as usize;
            let predicate = r[3].as_str().unwrap();
            assert_eq!(predicates[index], predicate);
            assert!(
                triplets.insert((s, o, predicate.to_owned())),
                "duplicate {r}"
            );
            used.insert(predicate.to_owned());
            // The annotator refused void ids and classes mapped to "unknown".
            for id in [s, o] {
                let class = &class_of[&id];
                let vg = mapping["Replica2VisualGenome"][class].as_str().unwrap();
                assert_ne!(vg, "unknown", "{r}: {class} maps to unknown");
            }
            let (a, b) = (&bounds[&s], &bounds[&o]);
            let (ca, cb) = (centre(a), centre(b));
            let context = format!("seed {seed}: {r} ({} -> {})", class_of[&s], class_of[&o]);
            match predicate {
                "on" => {
                    // Bottom within 1 cm of a horizontal level of the support, centre over it.
                    let bottom = a.0[2];
                    assert!(
                        heights[&o].iter().any(|&z| (z - bottom).abs() <= 0.011),
                        "{context}: no support surface at {bottom}"
                    );
                    assert!(inside_xy(ca, b, 0.0), "{context}: not over the support");
                    assert!(bottom >= b.0[2], "{context}");
                }
                "in" => {
                    let base = [ca[0], ca[1], a.0[2]];
                    assert!(
                        inside_xy(base, b, 0.0) && base[2] > b.0[2] && base[2] < b.1[2],
                        "{context}"
                    );
                }
                "near" => assert!(gap(a, b) < 0.6, "{context}: gap {}", gap(a, b)),
                "above" => assert!(a.0[2] > b.1[2] && inside_xy(ca, b, 0.0), "{context}"),
                "under" => assert!(b.0[2] > a.1[2] && inside_xy(cb, a, 0.0), "{context}"),
                "with" => assert!(gap(a, b) < 0.3, "{context}: gap {}", gap(a, b)),
                other => panic!("{context}: unexpected predicate {other}"),
            }
        }
        // Inverses as the published annotator added them.
        for (s, o, p) in &triplets {
            match p.as_str() {
                "near" => assert!(
                    triplets.contains(&(*o, *s, "near".to_owned())),
                    "near {s} {o} one way"
                ),
                "above" => assert!(
                    triplets.contains(&(*o, *s, "under".to_owned())),
                    "above {s} {o} without under"
                ),
                _ => {}
            }
        }
        for predicate in ["on", "near", "above", "under", "in", "with"] {
            assert!(used.contains(predicate), "seed {seed}: no {predicate}");
        }
        // Two objects of the same class close to each other.
        let same_class_near = triplets
            .iter()
            .filter(|(s, o, p)| p == "near" && class_of[s] == class_of[o])
            .count();
        assert!(same_class_near >= 2, "seed {seed}");
        // Specific facts of the furnished room.
        let has = |sc: &str, p: &str, oc: &str| {
            triplets
                .iter()
                .any(|(s, o, q)| q == p && class_of[s] == sc && class_of[o] == oc)
        };
        for &(s, p, o) in &ROOM_FACTS {
            assert!(has(s, p, o), "seed {seed}: no {s} {p} {o}");
        }
    }
}
