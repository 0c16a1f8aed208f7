//! `replica-ssg export-graph`: FROSS's predictions on the bundled fixture exported as DOT (parsed
//! back: every node with its class label, every edge with its top predicate and votes) and as
//! node-link JSON (means, covariances and votes equal to the predictions file's).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use schema::graph_export::{NodeLinkFile, parse_dot};
use schema::predictions::Predictions;

fn fixture() -> PathBuf {
    workspace_tests::fross_fixture()
}

fn run(args: &[&str]) -> std::process::Output {
    let out = Command::new(crate::REPLICA_SSG)
        .args(args)
        .output()
        .expect("replica-ssg runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn predictions(dir: &Path) -> (PathBuf, Predictions) {
    let path = dir.join("predictions.json");
    run(&[
        "fross",
        "--dataset",
        fixture().to_str().expect("utf-8"),
        "--split",
        "test",
        "--gt-2dsg",
        "--out",
        path.to_str().expect("utf-8"),
    ]);
    let p = Predictions::read(&path).expect("predictions");
    (path, p)
}

#[test]
fn dot_parses_back_to_the_predicted_graph() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, p) = predictions(dir.path());
    let out = run(&[
        "export-graph",
        "--predictions",
        path.to_str().expect("utf-8"),
        "--format",
        "dot",
    ]);
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let graphs = parse_dot(&text, Path::new("stdout")).expect("the DOT output parses");
    // One digraph per scene, in the predictions' order (the fixture: synth_room, synth_office).
    assert_eq!(graphs.len(), p.scenes.len());
    for (graph, scene) in graphs.iter().zip(&p.scenes) {
        assert!(graph.directed);
        assert_eq!(graph.name, scene.scene);
        assert_eq!(graph.nodes.len(), scene.nodes.len());
        for ((id, attributes), node) in graph.nodes.iter().zip(&scene.nodes) {
            let attributes: HashMap<&str, &str> = attributes
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
                .collect();
            let class = &p.object_classes[node.class as usize];
            assert_eq!(id, &format!("n{}", node.id));
            assert_eq!(attributes["label"], format!("{class} {}", node.id));
            assert_eq!(attributes["class"], class.as_str());
            assert!(attributes["fillcolor"].starts_with('#'));
        }
        let edges: Vec<_> = scene
            .edges
            .iter()
            .filter(|e| e.top_predicate().is_some())
            .collect();
        assert_eq!(graph.edges.len(), edges.len());
        assert!(!edges.is_empty(), "the fixture has edges");
        for ((subject, object, attributes), edge) in graph.edges.iter().zip(edges) {
            assert_eq!(subject, &format!("n{}", edge.subject));
            assert_eq!(object, &format!("n{}", edge.object));
            let attributes: HashMap<&str, &str> = attributes
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
                .collect();
            let top = edge.top_predicate().expect("top") as usize;
            assert_eq!(attributes["label"], p.predicates[top]);
            // votes="name:count ..." holds every non-zero count.
            let votes: u32 = attributes["votes"]
                .split(' ')
                .map(|w| {
                    let (name, count) = w.rsplit_once(':').expect("name:count");
                    assert!(p.predicates.iter().any(|p| p == name), "{name}");
                    count.parse::<u32>().expect("count")
                })
                .sum();
            assert_eq!(votes, edge.counts.iter().sum::<u32>());
        }
    }
}

#[test]
fn node_link_json_holds_means_covariances_and_votes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, p) = predictions(dir.path());
    let out_path = dir.path().join("graph.json");
    run(&[
        "export-graph",
        "--predictions",
        path.to_str().expect("utf-8"),
        "--format",
        "json",
        "--scene",
        "synth_office",
        "--out",
        out_path.to_str().expect("utf-8"),
    ]);
    let file = NodeLinkFile::read(&out_path).expect("node-link JSON reads back");
    assert_eq!(file.format, "replica-ssg-scene-graph");
    assert_eq!(file.scenes.len(), 1);
    let graph = &file.scenes[0];
    let scene = p
        .scenes
        .iter()
        .find(|s| s.scene == "synth_office")
        .expect("scene");
    assert_eq!(graph.graph.scene, "synth_office");
    assert!(graph.directed && !graph.multigraph);
    for (node, predicted) in graph.nodes.iter().zip(&scene.nodes) {
        assert_eq!(node.id, predicted.id);
        assert_eq!(node.mean, predicted.mean);
        assert_eq!(node.covariance, predicted.covariance);
        assert_eq!(node.label, p.object_classes[predicted.class as usize]);
    }
    for (link, edge) in graph.links.iter().zip(&scene.edges) {
        assert_eq!((link.source, link.target), (edge.subject, edge.object));
        let expected: u32 = edge.counts.iter().sum();
        assert_eq!(link.votes.values().sum::<u32>(), expected);
        assert_eq!(link.label, p.predicates[link.predicate as usize]);
    }
    // A scene not in the file is an error naming the scenes it has.
    let out = Command::new(crate::REPLICA_SSG)
        .args([
            "export-graph",
            "--predictions",
            path.to_str().expect("utf-8"),
            "--format",
            "dot",
            "--scene",
            "nowhere",
        ])
        .output()
        .expect("runs");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("synth_room"), "{stderr}");
}
