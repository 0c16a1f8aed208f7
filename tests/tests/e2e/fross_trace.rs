//! Traces the golden fixture run frame by frame against the published trace
//! (`reference/fross_hell0.85_trace.json`), to find the first divergence.

use std::path::PathBuf;

use fross::GlobalGraph as _;
use replica_ssg::commands::fross::{FrossConfig, compute_with};

fn fixture() -> PathBuf {
    workspace_tests::fross_fixture()
}

/// The published code's settings, its sample-count bug included.
fn args(hellinger: f64) -> FrossConfig {
    FrossConfig {
        hellinger,
        sample_count: ::fross::SampleCountMode::Published,
        ..FrossConfig::new(fixture(), "unused.json")
    }
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn per_frame_state_matches_the_published_trace() {
    let text = std::fs::read_to_string(fixture().join("reference/fross_hell0.85_trace.json"))
        .expect("trace file of the fixture");
    let trace: serde_json::Value = serde_json::from_str(&text).expect("trace JSON");
    let mut frame_number: std::collections::HashMap<String, usize> =
        std::collections::HashMap::default();
    let mut first_divergence: Option<String> = None;
    compute_with(&args(0.85), &mut |scene, frame, graph| {
        let n = frame_number.entry(scene.to_owned()).or_insert(0);
        let step = &trace["scenes"][scene][*n];
        *n += 1;
        if first_divergence.is_some() {
            return;
        }
        let classes: Vec<u64> = graph.nodes().map(|v| u64::from(v.class)).collect();
        let expected: Vec<u64> = step["classes"]
            .as_array()
            .expect("classes")
            .iter()
            .map(|c| c.as_u64().expect("class"))
            .collect();
        let counts: Vec<u64> = graph.nodes().map(|v| v.points.len() as u64).collect();
        let expected_counts: Vec<u64> = step["num_points"]
            .as_array()
            .expect("num_points")
            .iter()
            .map(|c| c.as_u64().expect("count"))
            .collect();
        let mut worst = 0.0f64;
        if classes == expected {
            for (node, mean) in graph.nodes().zip(step["means"].as_array().expect("means")) {
                for (axis, value) in mean.as_array().expect("mean").iter().enumerate() {
                    worst = worst.max(relative(node.gaussian.mean[axis], value.as_f64().expect("f64")));
                }
            }
        }
        if classes != expected || counts != expected_counts || worst > 1e-9 {
            first_divergence = Some(format!(
                "{scene} frame {frame} (update {n}): classes {classes:?}\n expected {expected:?}\n points {counts:?}\n expected {expected_counts:?}\n worst mean relative error {worst:e}"
            ));
        }
    })
    .expect("FROSS runs on the fixture");
    assert!(
        first_divergence.is_none(),
        "{}",
        first_divergence.unwrap_or_default()
    );
}
