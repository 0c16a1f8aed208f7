//! `replica-ssg stats`: every count checked against an independent count of the raw files (plain
//! `serde_json` and string splitting, none of the toolkit's readers) on a generated dataset with
//! hand-written boxes, and the published annotations' totals (581 relationships, 309 `near`).

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn replica_ssg(args: &[&str]) -> std::process::Output {
    Command::new(crate::REPLICA_SSG)
        .args(args)
        .output()
        .expect("replica-ssg runs")
}

fn ok(args: &[&str]) -> String {
    let out = replica_ssg(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("json")
}

/// Two generated scenes (one test, one val), `_info.txt` from `render --poses-only`, and
/// `frames` hand-written `bb.txt` files per scene: box `k` of frame `f` is object id
/// `(f * 7 + k * 3) % ids` with a size that varies (some boxes of zero area).
fn dataset(frames: usize) -> tempfile::TempDir {
    let root = tempfile::tempdir().expect("temp dir");
    let r = root.path().to_str().expect("utf-8");
    for (scene, seed, split) in [("stats_a", "3", "test"), ("stats_b", "4", "val")] {
        ok(&[
            "synth", "--out", r, "--scene", scene, "--seed", seed, "--split", split,
        ]);
        ok(&[
            "render",
            "--dataset",
            r,
            "--scene",
            scene,
            "--poses-only",
            "--fps",
            "1",
            "--seconds",
            "4",
        ]);
        let objects = json(&root.path().join("ReplicaSSG/objects.json"));
        let ids = objects["scans"]
            .as_array()
            .expect("scans")
            .iter()
            .find(|s| s["scan"] == scene)
            .expect("scene")["objects"]
            .as_array()
            .expect("objects")
            .len();
        let dir = root.path().join("data").join(scene).join("sequence");
        for f in 0..frames {
            let mut text = String::new();
            for k in 0..(5 + f % 4) {
                let id = (f * 7 + k * 3) % ids;
                let (x, y) = (10 * k, 5 * f);
                let (w, h) = ((f + k) % 5 * 6, (f * k) % 3 * 4);
                text.push_str(&format!("{id} {x} {y} {} {}\n", x + w, y + h));
            }
            std::fs::write(dir.join(format!("frame-{f:06}.bb.txt")), text).expect("write bb");
        }
    }
    root
}

/// The independent count of one scene, as `stats --json` names its fields.
fn count_scene(root: &Path, scene: &str, with_boxes: bool) -> BTreeMap<String, Value> {
    let mapping = json(&root.join("ReplicaSSG/replica_to_visual_genome.json"));
    let vg: BTreeSet<&str> = mapping["VisualGenome_list"]
        .as_array()
        .expect("list")
        .iter()
        .map(|v| v.as_str().expect("name"))
        .collect();
    let class_of = |label: &str| -> Option<String> {
        let target = mapping["Replica2VisualGenome"].get(label)?.as_str()?;
        vg.contains(target).then(|| target.to_owned())
    };
    let objects = json(&root.join("ReplicaSSG/objects.json"));
    let scan = objects["scans"]
        .as_array()
        .expect("scans")
        .iter()
        .find(|s| s["scan"] == scene)
        .expect("scene")
        .clone();
    let mut per_class: BTreeMap<String, u64> = BTreeMap::new();
    let mut unmapped: BTreeMap<String, u64> = BTreeMap::new();
    let mut kept_ids = BTreeSet::new();
    let mut n_objects = 0;
    for o in scan["objects"].as_array().expect("objects") {
        let label = o["label"].as_str().expect("label");
        if label == "unknown" {
            continue;
        }
        n_objects += 1;
        let id: u32 = o["id"].as_str().expect("id string").parse().expect("id");
        match class_of(label) {
            Some(class) => {
                *per_class.entry(class).or_default() += 1;
                kept_ids.insert(id);
            }
            None => *unmapped.entry(label.to_owned()).or_default() += 1,
        }
    }
    let rels_file = json(&root.join("ReplicaSSG/relationships.json"));
    let rels: Vec<(u32, u32, String)> = rels_file["scans"]
        .as_array()
        .expect("scans")
        .iter()
        .find(|s| s["scan"] == scene)
        .map(|s| {
            s["relationships"]
                .as_array()
                .expect("list")
                .iter()
                .map(|r| {
                    (
                        u32::try_from(r[0].as_u64().expect("s")).expect("u32"),
                        u32::try_from(r[1].as_u64().expect("o")).expect("u32"),
                        r[3].as_str().expect("p").to_owned(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let mut per_predicate: BTreeMap<String, u64> = BTreeMap::new();
    let mut incidences: BTreeMap<u32, u64> = BTreeMap::new();
    for (s, o, p) in &rels {
        *per_predicate.entry(p.clone()).or_default() += 1;
        *incidences.entry(*s).or_default() += 1;
        if s != o {
            *incidences.entry(*o).or_default() += 1;
        }
    }
    let mut degree_hist: BTreeMap<String, u64> = BTreeMap::new();
    for d in incidences.values() {
        *degree_hist.entry(d.to_string()).or_default() += 1;
    }
    let both_ways = {
        let set: BTreeSet<(u32, u32)> = rels.iter().map(|(s, o, _)| (*s, *o)).collect();
        set.iter()
            .filter(|(s, o)| s < o && set.contains(&(*o, *s)))
            .count()
    };
    let mut out = BTreeMap::new();
    out.insert("objects".into(), Value::from(n_objects));
    out.insert(
        "objects_per_class".into(),
        serde_json::to_value(&per_class).expect("v"),
    );
    out.insert(
        "unmapped_objects_per_replica_class".into(),
        serde_json::to_value(&unmapped).expect("v"),
    );
    out.insert("relationships".into(), Value::from(rels.len()));
    out.insert(
        "relationships_per_predicate".into(),
        serde_json::to_value(&per_predicate).expect("v"),
    );
    out.insert(
        "objects_in_relationships".into(),
        Value::from(incidences.len()),
    );
    out.insert(
        "relationships_per_object".into(),
        serde_json::to_value(&degree_hist).expect("v"),
    );
    out.insert("pairs_both_ways".into(), Value::from(both_ways));
    if with_boxes {
        let dir = root.join("data").join(scene).join("sequence");
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .expect("sequence")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.to_string_lossy().ends_with(".bb.txt"))
            .collect();
        files.sort();
        let (mut frames, mut boxes) = (0_u64, 0_u64);
        let mut per_frame: BTreeMap<String, u64> = BTreeMap::new();
        let mut areas: BTreeMap<String, u64> = BTreeMap::new();
        let mut seen: HashMap<u32, u64> = incidences.keys().map(|id| (*id, 0)).collect();
        let mut rel_seen = vec![0_u64; rels.len()];
        for file in &files {
            frames += 1;
            let mut boxed = BTreeSet::new();
            for line in std::fs::read_to_string(file).expect("bb").lines() {
                let v: Vec<i64> = line.split(' ').map(|w| w.parse().expect("int")).collect();
                let area = (v[3] - v[1]) * (v[4] - v[2]);
                let id = u32::try_from(v[0]).expect("id");
                if area >= 1 && kept_ids.contains(&id) && boxed.insert(id) {
                    boxes += 1;
                    // floor(log2(area)) by counting halvings.
                    let (mut a, mut bin) = (area, 0);
                    while a > 1 {
                        a /= 2;
                        bin += 1;
                    }
                    *areas.entry(bin.to_string()).or_default() += 1;
                }
            }
            *per_frame.entry(boxed.len().to_string()).or_default() += 1;
            for (id, n) in &mut seen {
                *n += u64::from(boxed.contains(id));
            }
            for (i, (s, o, _)) in rels.iter().enumerate() {
                rel_seen[i] += u64::from(boxed.contains(s) && boxed.contains(o));
            }
        }
        let hist = |values: Vec<u64>| {
            let mut h: BTreeMap<String, u64> = BTreeMap::new();
            for v in values {
                *h.entry(v.to_string()).or_default() += 1;
            }
            serde_json::to_value(h).expect("v")
        };
        out.insert(
            "sequences".into(),
            serde_json::json!({
                "scenes": 1,
                "frames": frames,
                "boxes": boxes,
                "boxes_per_frame": per_frame,
                "frames_per_object": hist(seen.into_values().collect()),
                "frames_per_relationship": hist(rel_seen),
                "box_area_log2": areas,
            }),
        );
    }
    out
}

/// JSON maps compare regardless of key order.
fn normalized(value: &Value) -> Value {
    serde_json::from_str(&value.to_string()).expect("json")
}

#[test]
fn counts_agree_with_an_independent_count_of_the_raw_files() {
    let root = dataset(6);
    let r = root.path().to_str().expect("utf-8");
    let out_dir = root.path().join("stats_out");
    let printed = ok(&[
        "stats",
        "--dataset",
        r,
        "--json",
        "--out",
        out_dir.to_str().expect("utf-8"),
    ]);
    let stats: Value = serde_json::from_str(&printed).expect("stats --json is JSON");
    assert_eq!(stats["format"], "replica-ssg-dataset-stats");
    assert_eq!(stats["selection"], "all");
    let scenes = stats["scenes"].as_array().expect("scenes");
    // Splits in train, val, test order: stats_b (val) first.
    let names: Vec<&str> = scenes
        .iter()
        .map(|s| s["name"].as_str().expect("name"))
        .collect();
    assert_eq!(names, ["stats_b", "stats_a"]);
    for scene in scenes {
        let name = scene["name"].as_str().expect("name");
        let expected = count_scene(root.path(), name, true);
        for (field, value) in &expected {
            assert_eq!(
                normalized(&scene["stats"][field]),
                normalized(value),
                "{name}: {field}"
            );
        }
        assert!(
            scene["stats"]["sequences"]["frames"].as_u64() == Some(6),
            "{name}: 6 frames"
        );
    }
    // The total adds the scenes up.
    let total = &stats["total"];
    let sum = |field: &str| -> u64 {
        scenes
            .iter()
            .map(|s| s["stats"][field].as_u64().expect("count"))
            .sum()
    };
    for field in [
        "objects",
        "relationships",
        "objects_in_relationships",
        "pairs_both_ways",
    ] {
        assert_eq!(total[field].as_u64(), Some(sum(field)), "total {field}");
    }
    assert_eq!(total["sequences"]["frames"].as_u64(), Some(12));

    // --out: the same JSON, a CSV whose rows carry the same numbers, and every plot twice.
    assert_eq!(
        normalized(&json(&out_dir.join("stats.json"))),
        normalized(&stats)
    );
    let csv = std::fs::read_to_string(out_dir.join("stats.csv")).expect("csv");
    let rows = schema::dataset_stats::parse_stats_csv(&csv, Path::new("stats.csv")).expect("csv");
    let find = |scope: &str, name: &str, statistic: &str, key: &str| {
        rows.iter()
            .find(|r| {
                r.scope == scope && r.name == name && r.statistic == statistic && r.key == key
            })
            .map(|r| r.value)
    };
    assert_eq!(
        find("total", "", "relationships", ""),
        total["relationships"].as_u64()
    );
    assert_eq!(
        find("scene", "stats_a", "frames", ""),
        Some(6),
        "per-scene sequence rows"
    );
    for plot in [
        "classes",
        "predicates",
        "scene_relationships",
        "scene_objects",
        "object_visibility",
        "relationship_visibility",
        "boxes_per_frame",
        "box_areas",
    ] {
        for ext in ["png", "svg"] {
            let path = out_dir.join(format!("{plot}.{ext}"));
            assert!(
                std::fs::metadata(&path).is_ok_and(|m| m.len() > 100),
                "{} written",
                path.display()
            );
        }
    }

    // --split val counts stats_b only.
    let printed = ok(&["stats", "--dataset", r, "--split", "val", "--json"]);
    let val: Value = serde_json::from_str(&printed).expect("json");
    assert_eq!(val["scenes"].as_array().map(Vec::len), Some(1));
    assert_eq!(
        normalized(&val["total"]["relationships_per_predicate"]),
        normalized(&count_scene(root.path(), "stats_b", false)["relationships_per_predicate"])
    );
}

#[test]
fn published_annotations_have_581_relationships_309_near() {
    let data = workspace_tests::published_data();
    let data = data.to_str().expect("utf-8");
    let printed = ok(&["stats", "--dataset", data, "--json"]);
    let stats: Value = serde_json::from_str(&printed).expect("json");
    let total = &stats["total"];
    // The paper's supplement and the issue: 581 relationships, 309 of them `near`.
    assert_eq!(total["relationships"], 581);
    assert_eq!(total["relationships_per_predicate"]["near"], 309);
    assert_eq!(total["relationships_per_predicate"]["on"], 156);
    // 18 scenes: 11 test, 7 val, none in train; no rendered sequences here.
    assert_eq!(total["scenes"], 18);
    let splits: Vec<(&str, u64)> = stats["splits"]
        .as_array()
        .expect("splits")
        .iter()
        .map(|s| {
            (
                s["name"].as_str().expect("n"),
                s["stats"]["scenes"].as_u64().expect("c"),
            )
        })
        .collect();
    assert_eq!(splits, [("val", 7), ("test", 11)]);
    assert!(total["sequences"].is_null());
    // The readable summary names the totals.
    let summary = ok(&["stats", "--dataset", data]);
    assert!(
        summary.contains("Relationships per predicate (581 in all)"),
        "{summary}"
    );
    assert!(summary.contains("near"), "{summary}");
}

#[test]
fn a_missing_split_list_is_an_error_naming_it() {
    let root = tempfile::tempdir().expect("temp dir");
    let r = root.path().to_str().expect("utf-8");
    ok(&[
        "synth", "--out", r, "--scene", "s", "--seed", "1", "--split", "test",
    ]);
    std::fs::remove_file(root.path().join("ReplicaSSG/test_scans.txt")).expect("remove");
    let out = replica_ssg(&["stats", "--dataset", r, "--split", "test"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("test_scans.txt"), "{stderr}");
}
