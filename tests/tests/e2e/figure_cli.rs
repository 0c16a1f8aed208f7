//! `replica-ssg figure`: the drawing pinned on a tiny scene (a known mean lands on its pixel, a
//! box on its pixels), a frame figure of the bundled fixture with FROSS's predictions (no GPU),
//! and rendered figures of a generated scene (lavapipe in CI) from a run with `XDG_RUNTIME_DIR`
//! unset that prints no `error:` line.

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{DVec2, DVec3};
use image::RgbImage;
use renderer::overlay::{GraphView, class_color, project_gaussian};
use replica_ssg::commands::figure::draw::{self, Figure};
use replica_ssg::commands::figure::layout::{self, FrameBox, Style};
use schema::predictions::{PredictedEdge, PredictedNode, ScenePredictions};
use schema::{Intrinsics, Pose};

fn fixture() -> PathBuf {
    workspace_tests::fross_fixture()
}

fn node(id: u64, class: u32, mean: [f64; 3], sigma_m: f64) -> PredictedNode {
    let v = sigma_m * sigma_m;
    PredictedNode {
        id,
        class,
        mean,
        covariance: [[v, 0.0, 0.0], [0.0, v, 0.0], [0.0, 0.0, v]],
        weight: 1.0,
        detections: 1,
        points: Vec::new(),
        class_scores: None,
    }
}

#[test]
fn a_known_mean_lands_on_its_pixel() {
    // Camera at the origin looking along +x (yaw 0, pitch 0), 960 x 540 at 90 degrees: fx = 480,
    // cx = 480, cy = 270. The mean (2, 1, 0.5) is 2 m ahead, 1 m left, 0.5 m up: camera point
    // (-1, -0.5, 2), so u = 480 - 480 / 2 = 240, v = 270 - 480 * 0.5 / 2 = 150.
    let pose = Pose::from_yaw_pitch(DVec3::ZERO, 0.0, 0.0);
    let k = Intrinsics::from_hfov(960, 540, 90.0);
    let scene = ScenePredictions {
        scene: "tiny".into(),
        frames: 1,
        nodes: vec![
            node(5, 3, [2.0, 1.0, 0.5], 0.1),
            node(9, 7, [3.0, -1.0, 0.0], 0.2),
        ],
        edges: vec![PredictedEdge {
            subject: 5,
            object: 9,
            counts: vec![0, 4, 1],
        }],
    };
    let view = GraphView::project(&scene, 2.0, &pose, &k);
    let mean = view.nodes[0].mean.expect("in front");
    assert!((mean - DVec2::new(240.0, 150.0)).length() < 1e-9, "{mean}");
    assert_eq!(view.edges.len(), 1);
    assert_eq!(view.edges[0].predicate, 1);

    let classes: Vec<String> = (0..8).map(|i| format!("class{i}")).collect();
    let predicates = vec!["near".to_owned(), "on".to_owned(), "under".to_owned()];
    let style = Style::for_width(960);
    let shapes = layout::graph_shapes(&view, &k, &classes, &predicates, &style);
    let mut image = RgbImage::new(960, 540);
    draw::rasterize(
        &Figure {
            width: 960,
            height: 540,
            shapes: shapes.clone(),
        },
        &mut image,
        &draw::font().expect("font"),
    );
    // The dot at the mean: the four pixels around (240, 150) are the class colour.
    for (x, y) in [(239, 149), (240, 149), (239, 150), (240, 150)] {
        assert_eq!(image.get_pixel(x, y).0, class_color(3), "pixel ({x}, {y})");
    }
    // The ellipse outline (drawn at 90% opacity over black) passes through centre + axis.
    let ellipse = project_gaussian(
        DVec3::new(2.0, 1.0, 0.5),
        glam::DMat3::IDENTITY * 0.01,
        2.0,
        &pose,
        &k,
    )
    .expect("in front");
    let on = ellipse.center + ellipse.axes[0];
    let pixel = image.get_pixel(on.x as u32, on.y as u32).0;
    let expected = class_color(3).map(|c| (f64::from(c) * 0.9).round() as u8);
    let close = pixel
        .iter()
        .zip(expected)
        .all(|(a, b)| (i32::from(*a) - i32::from(b)).abs() <= 60);
    assert!(
        close,
        "outline pixel {pixel:?}, expected about {expected:?}"
    );
    // Labels: the classes and the top predicate `on` (4 votes against 1).
    let texts: Vec<&str> = shapes
        .iter()
        .filter_map(|s| match s {
            draw::Shape::Label { text, .. } => Some(text.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(texts, ["on", "class3", "class7"]);
}

#[test]
fn frame_boxes_land_on_their_pixels() {
    let k = Intrinsics::from_hfov(200, 100, 90.0);
    let boxes = [
        FrameBox {
            id: 4,
            class: 2,
            rect: [10, 20, 60, 70],
        },
        FrameBox {
            id: 8,
            class: 5,
            rect: [120, 10, 180, 90],
        },
    ];
    let shapes = layout::frame_shapes(
        &boxes,
        &[(0, 1, 0)],
        &[
            "a".into(),
            "b".into(),
            "cup".into(),
            "d".into(),
            "e".into(),
            "table".into(),
        ],
        &["on".into()],
        &Style::for_width(200),
    );
    let mut image = RgbImage::new(200, 100);
    draw::rasterize(
        &layout::figure(&k, shapes.clone()),
        &mut image,
        &draw::font().expect("font"),
    );
    // The inclusive box [10, 60] x [20, 70] spans [10, 61] x [20, 71]: its bottom edge runs along
    // y = 71, covering rows 70 and 71 partly; its right edge x = 61; a pixel inside stays black.
    let c = class_color(2);
    let lit = |x: u32, y: u32| image.get_pixel(x, y).0 != [0, 0, 0];
    assert!(lit(30, 71) || lit(30, 70), "bottom edge");
    assert!(lit(61, 45) || lit(60, 45), "right edge");
    assert_eq!(image.get_pixel(40, 50).0, [0, 0, 0], "inside");
    assert!(
        shapes
            .iter()
            .any(|s| matches!(s, draw::Shape::Rect { color, .. } if *color == c))
    );
    let texts: Vec<&str> = shapes
        .iter()
        .filter_map(|s| match s {
            draw::Shape::Label { text, .. } => Some(text.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(texts, ["cup 4", "table 8", "on"]);
}

fn run(args: &[&str], envs_removed: &[&str]) -> std::process::Output {
    let mut command = Command::new(crate::REPLICA_SSG);
    command.args(args);
    for name in envs_removed {
        command.env_remove(name);
    }
    let out = command.output().expect("replica-ssg runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn assert_figure(png: &Path, width: u32, height: u32) -> String {
    let image = image::open(png).expect("PNG").to_rgb8();
    assert_eq!(image.dimensions(), (width, height));
    let svg = std::fs::read_to_string(png.with_extension("svg")).expect("SVG next to the PNG");
    assert!(svg.starts_with("<svg "), "svg");
    assert!(
        svg.contains("data:image/jpeg;base64,"),
        "embedded background"
    );
    svg
}

#[test]
fn frame_figure_of_the_fixture_with_predictions() {
    let dir = tempfile::tempdir().expect("temp dir");
    let predictions = dir.path().join("p.json");
    let fixture = fixture();
    let dataset = fixture.to_str().expect("utf-8");
    run(
        &[
            "fross",
            "--dataset",
            dataset,
            "--split",
            "test",
            "--gt-2dsg",
            "--out",
            predictions.to_str().expect("utf-8"),
        ],
        &[],
    );
    let png = dir.path().join("frame.png");
    let out = run(
        &[
            "figure",
            "--dataset",
            dataset,
            "--scene",
            "synth_room",
            "--frame",
            "40",
            "--predictions",
            predictions.to_str().expect("utf-8"),
            "--out",
            png.to_str().expect("utf-8"),
        ],
        &[],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("boxes"), "{stdout}");
    // The fixture is 192 x 144.
    let svg = assert_figure(&png, 192, 144);
    assert!(svg.contains("<text"), "labels are SVG text");
    assert!(svg.contains("<polygon"), "ellipses and arrow heads");
}

#[test]
fn rendered_figures_and_a_quiet_terminal() {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = dir.path().to_str().expect("utf-8");
    run(
        &["synth", "--out", root, "--scene", "fig", "--seed", "2"],
        &[],
    );
    let xdg = ["XDG_RUNTIME_DIR"];
    for (name, extra) in [
        ("overview", vec![]),
        ("keyframe", vec!["--keyframe", "1"]),
        ("camera", vec!["--camera", "0.5,-1.0,1.4,90,-20"]),
    ] {
        let png = dir.path().join(format!("{name}.png"));
        let mut args = vec![
            "figure",
            "--dataset",
            root,
            "--scene",
            "fig",
            "--width",
            "240",
            "--height",
            "135",
            "--out",
            png.to_str().expect("utf-8"),
        ];
        args.extend(extra);
        let out = run(&args, &xdg);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !stderr.lines().any(|l| l.contains("error:")),
            "{name}: an `error:` line with XDG_RUNTIME_DIR unset:\n{stderr}"
        );
        let svg = assert_figure(&png, 240, 135);
        // The ground truth of a generated room: some of its 30 objects are in view.
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(!stdout.contains(": 0 nodes"), "{name}: {stdout}");
        assert!(svg.contains("<text"), "{name}: labels");
    }
    // A bad camera is an argument error.
    let out = Command::new(crate::REPLICA_SSG)
        .args([
            "figure",
            "--dataset",
            root,
            "--scene",
            "fig",
            "--camera",
            "1,2,3",
            "--out",
            "x.png",
        ])
        .output()
        .expect("runs");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("x,y,z,yaw,pitch"));
}
