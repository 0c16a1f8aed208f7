//! `synth --format 3rscan` + `render-3rscan` end to end on a generated scan (lavapipe in CI):
//! every output of rio_renderer's mode 0, and an independent CPU ray cast of the same OBJ and
//! label PLY through the same poses agreeing with the rendered depth and instance images on at
//! least 99.5% of the sampled pixels (a quarter of each frame) (the acceptance bar; expected values come from the ray
//! cast, the conventions from docs/3rscan.md section 4); `validate`'s layout doctor before and
//! after the chain.

use std::path::Path;

use clap::Parser as _;
use glam::DVec3;
use rayon::prelude::*;
use renderer::mesh::{load_ply, load_textured_obj};
use renderer::raycast::RayCaster;
use replica_ssg::commands::rscan::doctor::{Level, Problem, diagnose};
use replica_ssg::commands::rscan::frame::{self, LabelScene, render_intrinsics};
use schema::rscan::visibility::read_visibility;
use schema::rscan::{RscanLayout, SsgObjectsFile};
use schema::sequence::{SequenceInfo, read_boxes, read_pose_txt};

const SCAN: &str = "0cac7578-8d6f-2d13-8c2d-bfa7a04f8af3";
const FRAMES: usize = 3;

fn run(argv: &[&str]) {
    let cli = replica_ssg::cli::Cli::try_parse_from(argv).expect("arguments parse");
    replica_ssg::run(cli).expect("command runs");
}

fn generated_root() -> tempfile::TempDir {
    let root = tempfile::tempdir().expect("temp dir");
    let path = root.path().to_str().expect("utf-8");
    run(&[
        "replica-ssg",
        "synth",
        "--format",
        "3rscan",
        "--out",
        path,
        "--scene",
        SCAN,
        "--seed",
        "3",
        "--frames",
        &FRAMES.to_string(),
    ]);
    root
}

fn gray16(path: &Path) -> (u32, u32, Vec<u16>) {
    let image = image::open(path).expect("png").into_luma16();
    (image.width(), image.height(), image.into_raw())
}

#[test]
fn rendered_depth_and_instances_agree_with_a_cpu_ray_cast() {
    let root = generated_root();
    let path = root.path().to_str().expect("utf-8");
    // The layout doctor (validate on a 3RScan root) before rendering: one error per rendered
    // output, naming the command that writes it.
    let errors = |problems: &[Problem]| -> Vec<String> {
        problems
            .iter()
            .filter(|p| p.level == Level::Error)
            .map(|p| p.message.clone())
            .collect()
    };
    let before = errors(&diagnose(root.path()));
    assert_eq!(before.len(), frame::SUFFIXES.len(), "{before:?}");
    for (message, suffix) in before.iter().zip(frame::SUFFIXES) {
        assert!(
            message.starts_with(&format!("0 {suffix} files for {FRAMES} frames"))
                && message.contains("render-3rscan"),
            "{message}"
        );
    }
    run(&[
        "replica-ssg",
        "render-3rscan",
        "--dataset",
        path,
        "--scan",
        SCAN,
    ]);
    // After rendering, labels and export-2dsg: no error and no warning but the empty train and
    // validation splits of the generated root (it has one test scan).
    assert_eq!(errors(&diagnose(root.path())), Vec::<String>::new());
    workspace_tests::scannet_labels_and_export(path).expect("labels and export-2dsg");
    let problems = diagnose(root.path());
    assert_eq!(problems.len(), 2, "{problems:?}");
    for (problem, split) in problems
        .iter()
        .zip(["train_scans.txt", "validation_scans.txt"])
    {
        assert_eq!(problem.level, Level::Warning);
        assert!(problem.path.ends_with(split), "{problem:?}");
    }
    // Kim et al.'s merger on 3RScan (the raw colour frames turned like the depth): with one-hot
    // ground-truth classes every node's summed class scores equal its detections, and the
    // detections are at most the boxes of 2DSG20/test.json (boxes whose window loses its points
    // are dropped).
    let kim_out = root.path().join("kim.json");
    run(&[
        "replica-ssg",
        "fross",
        "--dataset",
        path,
        "--split",
        "test",
        "--gt-2dsg",
        "--label-categories",
        "scannet",
        "--merger",
        "kim",
        "--kim-classes",
        "positive",
        "--no-progress",
        "--out",
        kim_out.to_str().expect("utf-8"),
    ]);
    let kim = schema::predictions::Predictions::read(&kim_out).expect("Kim predictions");
    let boxes: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.path().join("2DSG20/test.json")).expect("test.json"),
    )
    .expect("COCO");
    let annotations = boxes["annotations"].as_array().expect("annotations").len() as u64;
    let nodes = &kim.scenes[0].nodes;
    assert!(!nodes.is_empty());
    let detections: u64 = nodes.iter().map(|n| n.detections).sum();
    assert!(
        detections >= 1 && detections <= annotations,
        "{detections} of {annotations}"
    );
    for node in nodes {
        let scores = node.class_scores.as_ref().expect("Kim class scores");
        assert_eq!(scores.len(), 20);
        assert_eq!(scores.iter().sum::<f64>(), node.detections as f64);
        assert!(scores[node.class as usize] >= 1.0);
    }
    let cli = replica_ssg::cli::Cli::try_parse_from(["replica-ssg", "validate", "--dataset", path])
        .expect("arguments parse");
    let code = replica_ssg::run(cli).expect("validate runs");
    assert_eq!(
        code,
        std::process::ExitCode::SUCCESS,
        "validate finds no error"
    );

    let layout = RscanLayout::new(root.path());
    let dir = layout.sequence_dir(SCAN);
    let info = SequenceInfo::read(&dir.join("_info.txt")).expect("info");
    assert_eq!((info.color.width, info.color.height), (960, 540));
    assert_eq!((info.depth.width, info.depth.height), (224, 172));
    let k = render_intrinsics(&info.color);
    let obj = load_textured_obj(&layout.mesh_obj(SCAN)).expect("obj");
    let objects = SsgObjectsFile::read(&layout.objects_json()).expect("objects");
    let labels = LabelScene::new(
        &load_ply(&layout.label_ply(SCAN)).expect("label ply"),
        objects.scan(SCAN).expect("scan"),
    )
    .expect("label scene");
    let obj_caster = RayCaster::new(&obj);
    let label_caster = RayCaster::new(&labels.mesh);

    let (mut agree, mut total, mut object_pixels) = (0_usize, 0_usize, 0_usize);
    for f in 0..FRAMES {
        let name = |suffix: &str| dir.join(format!("frame-{f:06}.{suffix}"));
        for suffix in frame::SUFFIXES {
            assert!(name(suffix).is_file(), "{suffix} of frame {f}");
        }
        let pose = read_pose_txt(&name("pose.txt")).expect("pose");
        let (dw, dh, depth) = gray16(&name("rendered.depth.png"));
        let (iw, ih, instances) = gray16(&name("rendered.instances.png"));
        // Portrait: 540 wide, 960 tall.
        assert_eq!((dw, dh, iw, ih), (540, 960, 540, 960));
        let labels_png = image::open(name("rendered.labels.png"))
            .expect("labels")
            .into_rgb8();
        assert_eq!(labels_png.dimensions(), (540, 960));
        let color = image::open(name("rendered.color.jpg")).expect("color");
        assert_eq!((color.width(), color.height()), (540, 960));
        // A quarter of the pixels, a different quarter in each frame (x and y of one parity:
        // frame 0 even/even, frame 1 odd x, frame 2 odd y), cast in parallel: the full image at
        // three frames cost 2.5 minutes of CI with the debug-built ray caster. Landscape (x, y)
        // is saved at row x, column H - 1 - y.
        let (x0, y0) = ((f % 2) as u32, ((f / 2) % 2) as u32);
        let near = f64::from(frame::NEAR_M);
        let far = f64::from(frame::FAR_M);
        let rows: Vec<u32> = (y0..k.height).step_by(2).collect();
        let (row_agree, row_total, row_objects) = rows
            .par_iter()
            .map(|&y| {
                let (mut agree, mut total, mut objects) = (0_usize, 0_usize, 0_usize);
                for x in (x0..k.width).step_by(2) {
                    let saved = (x * k.height + (k.height - 1 - y)) as usize;
                    let ray = DVec3::new(
                        (f64::from(x) + 0.5 - k.cx) / k.fx,
                        (f64::from(y) + 0.5 - k.cy) / k.fy,
                        1.0,
                    );
                    let direction = pose.rotation * ray;
                    let expected_depth = obj_caster
                        .cast(pose.translation, direction, near, far)
                        .map_or(frame::BACKGROUND_DEPTH_MM, |hit| {
                            (hit.t * f64::from(frame::RENDERED_DEPTH_UNITS_PER_M)) as u16
                        });
                    let expected_id = label_caster
                        .cast(pose.translation, direction, near, far)
                        .map_or(0, |hit| {
                            let index = labels.mesh.triangle_instance_ids[hit.triangle];
                            labels.palette.instance_ids[index as usize]
                        });
                    let depth_ok = depth[saved].abs_diff(expected_depth) <= 1;
                    let id_ok = instances[saved] == expected_id;
                    total += 1;
                    agree += usize::from(depth_ok && id_ok);
                    objects += usize::from(expected_id != 0);
                    // The labels image shows the colour of the instance's palette entry.
                    if id_ok && expected_id != 0 {
                        let rgb = labels_png.get_pixel(k.height - 1 - y, x);
                        assert!(
                            labels.palette.colors.contains(&rgb.0),
                            "frame {f} pixel ({x}, {y}): labels colour {rgb:?} not a mesh colour"
                        );
                    }
                }
                (agree, total, objects)
            })
            .reduce(|| (0, 0, 0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2));
        agree += row_agree;
        total += row_total;
        object_pixels += row_objects;
        // bb.txt: the extremes of every object id of the instance image, landscape pixels.
        let boxes = read_boxes(&name("bb.txt")).expect("bb.txt");
        assert!(!boxes.is_empty(), "frame {f} sees objects");
        for b in &boxes {
            let id = u16::try_from(b.id.0).expect("16-bit id");
            let (mut x1, mut y1, mut x2, mut y2) = (u32::MAX, u32::MAX, 0, 0);
            for y in 0..k.height {
                for x in 0..k.width {
                    if instances[(x * k.height + (k.height - 1 - y)) as usize] == id {
                        (x1, y1, x2, y2) = (x1.min(x), y1.min(y), x2.max(x), y2.max(y));
                    }
                }
            }
            assert_eq!(
                (b.x1, b.y1, b.x2, b.y2),
                (x1, y1, x2, y2),
                "box of {id} in frame {f}"
            );
        }
        // visibility.txt: ascending ids, ratios of the counts, every visible object has a row.
        let rows = read_visibility(&name("visibility.txt")).expect("visibility");
        assert!(rows.windows(2).all(|w| w[0].id < w[1].id));
        for row in &rows {
            if row.truncation_all > 0.0 {
                assert!(
                    (row.truncation_ratio - row.truncation_inside / row.truncation_all).abs()
                        < 1e-5
                );
                assert!(row.truncation_inside <= row.truncation_all);
            }
            if row.occlusion_all > 0.0 {
                assert!(row.occlusion_visible <= row.occlusion_all, "{row:?}");
            }
        }
        for b in &boxes {
            assert!(
                rows.iter().any(|r| r.id == b.id),
                "object {} has a visibility row",
                b.id
            );
        }
    }
    let fraction = agree as f64 / total as f64;
    println!(
        "{agree} of {total} pixels agree ({:.4}%), {object_pixels} on objects",
        100.0 * fraction
    );
    assert!(object_pixels > total / 2, "the frames look at the room");
    assert!(
        fraction >= 0.995,
        "only {:.4}% of pixels agree",
        100.0 * fraction
    );

    // A second run finds every frame complete and writes nothing.
    let before = std::fs::metadata(dir.join("frame-000000.visibility.txt"))
        .and_then(|m| m.modified())
        .expect("mtime");
    let summary = replica_ssg::commands::rscan::render::render(
        &replica_ssg::commands::rscan::render::Render3rscanConfig {
            dataset: root.path().to_path_buf(),
            scan: SCAN.to_owned(),
            frames: None,
            overwrite: false,
        },
    )
    .expect("second run");
    assert_eq!((summary.rendered, summary.skipped), (0, FRAMES));
    let after = std::fs::metadata(dir.join("frame-000000.visibility.txt"))
        .and_then(|m| m.modified())
        .expect("mtime");
    assert_eq!(before, after);
}

#[test]
fn missing_inputs_are_errors_naming_the_file() {
    let root = generated_root();
    let layout = RscanLayout::new(root.path());
    let config = replica_ssg::commands::rscan::render::Render3rscanConfig {
        dataset: root.path().to_path_buf(),
        scan: SCAN.to_owned(),
        frames: Some("0".parse().expect("range")),
        overwrite: false,
    };
    let render = || {
        format!(
            "{:#}",
            replica_ssg::commands::rscan::render::render(&config).expect_err("fails")
        )
    };
    let texture = layout.scan_dir(SCAN).join("mesh.refined_0.png");
    std::fs::rename(&texture, texture.with_extension("bak")).expect("move texture");
    let message = render();
    assert!(message.contains("mesh.refined_0.png"), "{message}");
    std::fs::rename(texture.with_extension("bak"), &texture).expect("restore");

    let pose = layout.sequence_dir(SCAN).join("frame-000000.pose.txt");
    let pose_text = std::fs::read(&pose).expect("pose");
    std::fs::remove_file(&pose).expect("remove pose");
    let message = render();
    assert!(message.contains("frame-000000.pose.txt"), "{message}");
    std::fs::write(&pose, "1 0 0\n").expect("bad pose");
    let message = render();
    assert!(
        message.contains("frame-000000.pose.txt") && message.contains("line 1"),
        "{message}"
    );
    std::fs::write(&pose, pose_text).expect("restore pose");

    std::fs::remove_file(layout.objects_json()).expect("remove objects");
    let message = render();
    assert!(message.contains("objects.json"), "{message}");
}
