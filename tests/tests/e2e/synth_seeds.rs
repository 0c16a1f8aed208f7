//! `replica-ssg synth` over many seeds (in memory): every room has the furnished structure the
//! issue asks for, relationships of every kind, and a path that sees every annotated object
//! from at least 3 keyframes spanning 30 degrees of viewing directions (frustum test through
//! the habitat camera convention: looks along -Z, +Y up, 90 x 58.7 degree field of view).

use std::collections::BTreeSet;

use glam::DVec3;
use replica_ssg::commands::synth::{Scale, generate};

use crate::synth_common::ROOM_FACTS;

#[test]
fn every_seed_gives_a_complete_room() {
    let mapping: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            workspace_tests::published_data().join("replica_to_visual_genome.json"),
        )
        .expect("read the published mapping"),
    )
    .expect("parse the published mapping");
    let mut failures = Vec::new();
    for seed in 0..60 {
        let scene = generate("seeds", seed, Scale::Small);
        let class_of = |id: u16| scene.layout.objects[usize::from(id) - 1].class_name;
        let triplets: BTreeSet<(&str, &str, &str)> = scene
            .relationships
            .iter()
            .map(|r| (class_of(r.subject), r.predicate, class_of(r.object)))
            .collect();
        for fact in ROOM_FACTS {
            if !triplets.contains(&fact) {
                failures.push(format!("seed {seed}: no {fact:?}"));
            }
        }
        if !(12..=30).contains(&scene.keyframes.len()) {
            failures.push(format!("seed {seed}: {} keyframes", scene.keyframes.len()));
        }
        for object in &scene.layout.objects {
            if mapping["Replica2VisualGenome"][object.class_name] == "unknown" {
                continue;
            }
            let c = object.oriented_box().center;
            // Habitat frame: (x, z, -y).
            let target = DVec3::new(c.x, c.z, -c.y);
            let mut azimuths = Vec::new();
            for keyframe in &scene.keyframes {
                let (rotation, position) = (keyframe.rotation, keyframe.translation);
                let local = rotation.inverse() * (target - position);
                let depth = -local.z;
                if depth > 0.1 && local.x.abs() <= depth && local.y.abs() <= depth * 270.0 / 480.0 {
                    azimuths.push((position.z - target.z).atan2(position.x - target.x));
                }
            }
            let spread = azimuths
                .iter()
                .flat_map(|a| {
                    azimuths.iter().map(move |b| {
                        let d = (a - b).abs() % std::f64::consts::TAU;
                        d.min(std::f64::consts::TAU - d)
                    })
                })
                .fold(0.0_f64, f64::max);
            if azimuths.len() < 3 || spread.to_degrees() < 30.0 {
                failures.push(format!(
                    "seed {seed}: {} {} seen by {} keyframes over {:.0} degrees",
                    object.class_name,
                    object.id,
                    azimuths.len(),
                    spread.to_degrees()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
