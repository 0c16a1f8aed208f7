//! 2D scene graphs and instance clouds of the fixture dataset `tests/fixtures/fross/` (written by
//! the published `boxes2coco.py` and `extract_instance_ply.py`).

use std::path::PathBuf;

use schema::coco::{CocoFile, RelFile};
use schema::instance_cloud::InstanceCloud;

fn fixture_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/fross")
}

#[test]
fn coco_files_round_trip_byte_identical() {
    let dir = fixture_root().join("2DSG");
    let mut num_annotations = 0;
    for name in ["train.json", "val.json", "test.json"] {
        let path = dir.join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        let coco = CocoFile::read(&path).unwrap();
        assert_eq!(coco.to_json_string(), text, "{name}");
        assert_eq!(coco.categories.len(), 150, "{name}");
        num_annotations += coco.annotations.len();
        for annotation in &coco.annotations {
            let [_, _, w, h] = annotation.bbox;
            assert_eq!(annotation.area, u64::from(w) * u64::from(h));
        }
    }
    // The fixture README: 1346 boxes (all in test).
    assert_eq!(num_annotations, 1346);
}

#[test]
fn rel_json_round_trips_byte_identical() {
    let path = fixture_root().join("2DSG/rel.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let rel = RelFile::read(&path).unwrap();
    assert_eq!(rel.to_json_string(), text);
    assert_eq!(rel.rel_categories.len(), 50);
    // The fixture README: 1639 per-image relationships, over the 160 test images.
    assert_eq!(rel.test.len(), 160);
    assert_eq!(rel.test.values().map(Vec::len).sum::<usize>(), 1639);
    assert!(rel.train.is_empty() && rel.val.is_empty());
}

#[test]
fn instance_clouds_round_trip_byte_identical() {
    // Vertex counts from each file's `element vertex` line.
    for (scene, num_points) in [("synth_room", 16664), ("synth_office", 12704)] {
        let path = fixture_root()
            .join("data")
            .join(scene)
            .join(InstanceCloud::FILE_NAME);
        let text = std::fs::read_to_string(&path).unwrap();
        let cloud = InstanceCloud::read(&path).unwrap();
        assert_eq!(cloud.points.len(), num_points, "{scene}");
        assert_eq!(cloud.to_text(), text, "{scene}");
    }
    // First vertex of synth_room: `0.158333331346511841 0.0333333350718021393 0 28 33 40 1`.
    let path = fixture_root()
        .join("data/synth_room")
        .join(InstanceCloud::FILE_NAME);
    let first = InstanceCloud::read(&path).unwrap().points[0];
    assert_eq!(
        first.position.to_array(),
        [0.158_333_33, 0.033_333_335, 0.0]
    );
    assert_eq!((first.color, first.object_id), ([28, 33, 40], 1));
}
