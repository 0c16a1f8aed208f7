//! The demo's chain (synth, render, export-2dsg, objects, instance-cloud, FROSS on the
//! ground-truth 2D scene graphs, eval) on a tiny generated scene, with recall bounds that follow
//! from the scene's ground truth.
//!
//! The ground truth is read here directly from the files (`objects.json`, the mapping,
//! `relationships.json` and every `bb.txt`), independently of the export and of FROSS.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use replica_ssg::commands::demo::{DemoConfig, run_demo};
use replica_ssg::commands::fross::DEFAULT_HELLINGER;
use serde_json::Value;
use workspace_tests::read_json;

/// One annotated box of a frame: `(id, x, y, w, h)` in COCO form.
type FrameBox = (u32, i64, i64, i64, i64);

/// What the scene's files say, computed without the code under test.
struct GroundTruth {
    /// Evaluated objects: instance id -> Visual Genome class (labels that map to a class).
    class_of: HashMap<u32, String>,
    /// Per frame, the evaluated ids annotated in it (box area `w * h >= 1`, as the export).
    frames: Vec<HashSet<u32>>,
    /// Per frame, `(id, x, y, w, h)` of those boxes (COCO form).
    boxes: Vec<Vec<FrameBox>>,
    /// Per frame, the file name stem `frame-XXXXXX`.
    stems: Vec<String>,
    /// `(subject, object, predicate)` of every relationship with a Visual Genome predicate.
    triplets: Vec<(u32, u32, String)>,
}

fn ground_truth(root: &Path, scene: &str) -> GroundTruth {
    let mapping = read_json(&root.join("ReplicaSSG/replica_to_visual_genome.json")).expect("map");
    let classes: HashSet<&str> = mapping["VisualGenome_list"]
        .as_array()
        .expect("classes")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let predicates: HashSet<&str> = mapping["VisualGenome_rel"]
        .as_array()
        .expect("predicates")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let objects = read_json(&root.join("ReplicaSSG/objects.json")).expect("objects");
    let scan = objects["scans"]
        .as_array()
        .expect("scans")
        .iter()
        .find(|scan| scan["scan"] == scene)
        .expect("scene in objects.json");
    let mut class_of = HashMap::new();
    for object in scan["objects"].as_array().expect("objects") {
        let label = object["label"].as_str().expect("label");
        let id: u32 = object["id"].as_str().expect("id").parse().expect("id");
        if let Some(class) = mapping["Replica2VisualGenome"][label].as_str()
            && classes.contains(class)
        {
            class_of.insert(id, class.to_owned());
        }
    }
    let relationships = read_json(&root.join("ReplicaSSG/relationships.json")).expect("rels");
    let triplets = relationships["scans"]
        .as_array()
        .expect("scans")
        .iter()
        .find(|scan| scan["scan"] == scene)
        .expect("scene in relationships.json")["relationships"]
        .as_array()
        .expect("relationships")
        .iter()
        .filter_map(|r| {
            let predicate = r[3].as_str()?;
            predicates.contains(predicate).then(|| {
                let id = |v: &Value| u32::try_from(v.as_u64().expect("id")).expect("u32");
                (id(&r[0]), id(&r[1]), predicate.to_owned())
            })
        })
        .collect();
    let sequence = root.join("data").join(scene).join("sequence");
    let mut names: Vec<String> = std::fs::read_dir(&sequence)
        .expect("sequence")
        .filter_map(|entry| entry.ok()?.file_name().into_string().ok())
        .filter(|name| name.ends_with(".bb.txt"))
        .collect();
    names.sort();
    let boxes: Vec<Vec<FrameBox>> = names
        .iter()
        .map(|name| {
            let text = std::fs::read_to_string(sequence.join(name)).expect("bb.txt");
            text.lines()
                .filter_map(|line| {
                    let v: Vec<i64> = line.split(' ').map(|f| f.parse().expect("int")).collect();
                    let id = u32::try_from(v[0]).expect("id");
                    let (w, h) = (v[3] - v[1], v[4] - v[2]);
                    (class_of.contains_key(&id) && w * h >= 1).then_some((id, v[1], v[2], w, h))
                })
                .collect()
        })
        .collect();
    let frames = boxes
        .iter()
        .map(|frame| frame.iter().map(|b| b.0).collect())
        .collect();
    let stems = names
        .iter()
        .map(|name| name.trim_end_matches(".bb.txt").to_owned())
        .collect();
    GroundTruth {
        class_of,
        frames,
        boxes,
        stems,
        triplets,
    }
}

#[test]
fn demo_chain_on_a_tiny_scene_meets_the_ground_truth_bounds() {
    let temp = tempfile::tempdir().expect("temp dir");
    let args = DemoConfig::with(
        temp.path().to_path_buf(),
        "tiny_room",
        3,
        (240, 135),
        (4.0, 15.0),
        DEFAULT_HELLINGER,
    );
    let report = run_demo(&args, true).expect("demo chain");
    let root = temp.path();
    // Every stage wrote its file.
    for path in [
        "2DSG/test.json",
        "2DSG/rel.json",
        "ReplicaSSG/objects.json",
        "data/tiny_room/labels.instances.annotated.v2.ply",
        "fross_test.json",
    ] {
        assert!(root.join(path).is_file(), "{path} missing");
    }
    assert_eq!(report.stage_seconds.len(), 8);
    // 4 fps x 15 s = 60 frames, give or take the rounding of each keyframe segment's budget.
    assert_eq!(report.render.rendered, report.render.num_frames);
    assert!(
        (50..=70).contains(&report.render.rendered),
        "{}",
        report.render.rendered
    );

    let gt = ground_truth(root, "tiny_room");
    let results = &report.evaluation.report;
    assert_eq!(results.objects.len(), gt.class_of.len());
    assert_eq!(results.triplets.len(), gt.triplets.len());
    assert_eq!(
        report.export.split(schema::splits::Split::Test).images,
        gt.frames.len()
    );
    let n_objects = gt.class_of.len() as f64;
    let n_triplets = gt.triplets.len() as f64;

    // Upper bounds. A node exists only where a box was lifted, so an object annotated in no
    // frame cannot be recalled; an edge gets votes only from frames where both ends are
    // annotated, so a triplet whose ends never share a frame cannot be recalled; relationship
    // recall additionally needs both classes right, so it cannot exceed predicate recall.
    let seen: HashSet<u32> = gt.frames.iter().flatten().copied().collect();
    let co_visible = |s: u32, o: u32| gt.frames.iter().any(|f| f.contains(&s) && f.contains(&o));
    let visible_objects = gt.class_of.keys().filter(|id| seen.contains(id)).count();
    let visible_triplets = gt
        .triplets
        .iter()
        .filter(|(s, o, _)| co_visible(*s, *o))
        .count();
    assert!(results.object_recall() <= visible_objects as f64 / n_objects);
    assert!(results.predicate_recall() <= visible_triplets as f64 / n_triplets);
    assert!(results.relationship_recall() <= results.predicate_recall());

    // Lower bounds. FROSS merges only nodes of the same class, so an object whose Visual Genome
    // class no other object of the scene has is never merged with another object, and every
    // node of that class comes from its own boxes. Depth and poses are exact (rendered). The
    // evaluation matches a node through its sample points (docs/fross-spec.md 2: the pixels
    // (trunc(u - w/4) + 50 i, trunc(v - h/4) + 50 j) inside the central half of each box, each
    // back-projected with its own depth). When at least 80 % of the object's sample pixels show
    // the object itself in the instance image, at least 80 % of its node's points lie on its
    // surface; a point on a face of the 0.2 m synth grid is within 0.1 m of that face's centroid
    // (the cloud) for 78.5 % of the face's area (pi 0.1^2 / 0.2^2), so the node's share of the
    // object is about 0.8 x 0.785 = 0.63 >= 0.5 while any other object gets at most 0.2 (ratio
    // <= 0.32 <= 0.75): it matches, with its own class. A triplet between two such objects whose pair carries no other annotated
    // predicate gets votes for that predicate only (the ground-truth 2D scene graphs vote
    // nothing else), from every frame showing both, so its edge's top predicate is right.
    let sequence = root.join("data/tiny_room/sequence");
    let mut on_itself: HashMap<u32, (usize, usize)> = HashMap::new();
    for (frame, stem) in gt.boxes.iter().zip(&gt.stems) {
        let instance = image::open(sequence.join(format!("{stem}.instance.png")))
            .expect("instance.png")
            .into_luma16();
        for &(id, x, y, w, h) in frame {
            let (u, v) = (x + w / 2, y + h / 2);
            let (u, v, w, h) = (u as f64, v as f64, w as f64, h as f64);
            let (x1, x2) = ((u - w / 4.0) as i64, (u + w / 4.0) as i64);
            let (y1, y2) = ((v - h / 4.0) as i64, (v + h / 4.0) as i64);
            let entry = on_itself.entry(id).or_default();
            for px in (x1..x2).step_by(50) {
                for py in (y1..y2).step_by(50) {
                    let pixel = instance.get_pixel(px as u32, py as u32).0[0];
                    entry.0 += usize::from(u32::from(pixel) == id);
                    entry.1 += 1;
                }
            }
        }
    }
    let mut class_count: HashMap<&str, usize> = HashMap::new();
    for class in gt.class_of.values() {
        *class_count.entry(class).or_default() += 1;
    }
    let sure: HashSet<u32> = gt
        .class_of
        .iter()
        .filter(|(id, class)| {
            let (hits, total) = on_itself.get(id).copied().unwrap_or_default();
            class_count[class.as_str()] == 1 && total >= 5 && hits * 10 >= total * 8
        })
        .map(|(id, _)| *id)
        .collect();
    let mut predicates_of_pair: HashMap<(u32, u32), usize> = HashMap::new();
    for (s, o, _) in &gt.triplets {
        *predicates_of_pair.entry((*s, *o)).or_default() += 1;
    }
    let sure_triplets: Vec<&(u32, u32, String)> = gt
        .triplets
        .iter()
        .filter(|(s, o, _)| {
            sure.contains(s)
                && sure.contains(o)
                && predicates_of_pair[&(*s, *o)] == 1
                && co_visible(*s, *o)
        })
        .collect();
    assert!(
        sure.len() >= 3,
        "too few objects meet the criterion: {on_itself:?}"
    );
    for result in &results.objects {
        if sure.contains(&result.id) {
            assert!(
                result.hit(),
                "object {} ({}) not recalled",
                result.id,
                gt.class_of[&result.id]
            );
        }
    }
    assert!(
        !sure_triplets.is_empty(),
        "no triplet between two such objects"
    );
    for (s, o, predicate) in &sure_triplets {
        let result = results
            .triplets
            .iter()
            .find(|t| t.subject_id == *s && t.object_id == *o)
            .expect("triplet evaluated");
        assert!(
            result.relationship_hit(),
            "({s}, {o}, {predicate}) not recalled"
        );
    }
    assert!(results.object_recall() >= sure.len() as f64 / n_objects);
    assert!(results.relationship_recall() >= sure_triplets.len() as f64 / n_triplets);
}
