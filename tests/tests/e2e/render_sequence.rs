//! `replica-ssg render` end to end on a generated scene (lavapipe in CI): the files of every
//! frame, their consistency, and that a render interrupted and resumed equals an uninterrupted one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::Parser as _;
use replica_ssg::commands::render::RenderCommandConfig;
use replica_ssg::commands::synth::SynthConfig;
use workspace_tests::folder_bytes;

const SCENE: &str = "render_synth";

fn synth_root() -> tempfile::TempDir {
    let root = tempfile::tempdir().expect("temp dir");
    replica_ssg::commands::synth::run(&SynthConfig::new(root.path(), SCENE, 7)).expect("synth");
    root
}

fn render(root: &Path, extra: &[&str]) {
    let root = root.to_str().expect("utf-8 path");
    let mut argv = vec![
        "replica-ssg",
        "render",
        "--dataset",
        root,
        "--scene",
        SCENE,
        "--width",
        "128",
        "--height",
        "96",
    ];
    argv.extend_from_slice(extra);
    let cli = replica_ssg::cli::Cli::try_parse_from(argv).expect("arguments parse");
    replica_ssg::run(cli).expect("render runs");
}

fn sequence_dir(root: &Path) -> PathBuf {
    root.join("data").join(SCENE).join("sequence")
}

fn assert_same_folders(a: &Path, b: &Path) {
    // The frame log records frames in the order they completed (writers run in parallel, and
    // a resumed run appends again): the same records, not the same bytes.
    let log = |dir: &Path| {
        schema::render_manifest::FrameLog::read(&dir.join("_frames.jsonl"))
            .expect("frame log")
            .0
    };
    assert_eq!(log(a), log(b), "same frame records");
    let (mut a, mut b) = (
        folder_bytes(a).expect("folder a"),
        folder_bytes(b).expect("folder b"),
    );
    for map in [&mut a, &mut b] {
        map.remove("_frames.jsonl");
    }
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "same file names"
    );
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{name} differs");
    }
}

#[test]
fn frames_have_every_file_and_they_agree() {
    let root = synth_root();
    render(root.path(), &["--frames", "0..4"]);
    let dir = sequence_dir(root.path());
    let info = std::fs::read_to_string(dir.join("_info.txt")).expect("_info.txt");
    // 128 px at 90 degrees: f = 64 / tan(45) = 64, principal point at the centre.
    assert!(info.starts_with("m_colorWidth = 128\nm_colorHeight = 96\nm_depthWidth = 128\nm_depthHeight = 96\nm_depthShift = 1000\n"));
    assert!(
        info.contains(
            "m_calibrationColorIntrinsic = 64.0 0 64.0 0 0 64.0 48.0 0 0 0 1 0 0 0 0 1\n"
        ),
        "{info}"
    );

    // Poses: the same bytes as --poses-only writes.
    let poses_root = synth_root();
    render(poses_root.path(), &["--poses-only"]);
    let poses_dir = sequence_dir(poses_root.path());
    assert_eq!(
        std::fs::read(poses_dir.join("_info.txt")).expect("info"),
        info.as_bytes()
    );

    for frame in 0..4 {
        let name = |suffix: &str| dir.join(format!("frame-{frame:06}.{suffix}"));
        assert_eq!(
            std::fs::read(name("pose.txt")).expect("pose"),
            std::fs::read(poses_dir.join(format!("frame-{frame:06}.pose.txt"))).expect("pose")
        );
        let color = image::open(name("color.jpg"))
            .expect("color.jpg decodes")
            .to_rgb8();
        assert_eq!(color.dimensions(), (128, 96));
        let depth_jpg = image::open(name("depth.jpg"))
            .expect("depth.jpg decodes")
            .to_rgb8();
        assert_eq!(depth_jpg.dimensions(), (128, 96));
        let depth =
            schema::sequence::DepthImage::read_pgm(&name("depth.pgm")).expect("depth.pgm parses");
        assert_eq!((depth.width, depth.height), (128, 96));
        let pgm = std::fs::read(name("depth.pgm")).expect("pgm");
        assert!(pgm.starts_with(b"P5\n128 96\n65535\n"));
        assert_eq!(pgm.len(), 16 + 128 * 96 * 2);
        // The camera is inside a closed room: geometry everywhere, at room distances.
        assert!(
            depth.depth_mm.iter().all(|&d| d > 0 && d < 20_000),
            "frame {frame}"
        );
        let ids = image::open(name("instance.png")).expect("instance.png decodes");
        let image::DynamicImage::ImageLuma16(ids) = ids else {
            panic!("instance.png is not 16-bit greyscale");
        };
        // bb.txt from the instance image, computed here independently: per id the extremes.
        let mut expected: BTreeMap<u16, (u32, u32, u32, u32)> = BTreeMap::new();
        for (x, y, p) in ids.enumerate_pixels() {
            let e = expected.entry(p.0[0]).or_insert((x, y, x, y));
            *e = (e.0.min(x), e.1.min(y), e.2.max(x), e.3.max(y));
        }
        let text: String = expected
            .iter()
            .map(|(id, (x1, y1, x2, y2))| format!("{id} {x1} {y1} {x2} {y2}\n"))
            .collect();
        assert_eq!(std::fs::read_to_string(name("bb.txt")).expect("bb"), text);
        assert!(expected.len() >= 3, "walls, floor and furniture are seen");
    }
    assert!(!dir.join("frame-000004.pose.txt").exists());
}

#[test]
fn interrupted_and_resumed_equals_uninterrupted() {
    let whole = synth_root();
    render(whole.path(), &["--frames", "0..6"]);

    let resumed = synth_root();
    render(resumed.path(), &["--frames", "0..3"]);
    let dir = sequence_dir(resumed.path());
    // Simulate a kill while frame 2 was being written: its instance image and pose are missing and
    // a temporary file is left behind.
    std::fs::remove_file(dir.join("frame-000002.pose.txt")).expect("remove");
    std::fs::remove_file(dir.join("frame-000002.instance.png")).expect("remove");
    std::fs::write(
        dir.join(".frame-000002.instance.png.x1Y2z3.partial"),
        b"half a PNG",
    )
    .expect("write");
    // And frame 1 holds a pose of other settings: it is not complete for this run.
    std::fs::write(
        dir.join("frame-000001.pose.txt"),
        b"1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n",
    )
    .expect("write");
    let args = replica_ssg::cli::Cli::try_parse_from([
        "replica-ssg",
        "render",
        "--dataset",
        resumed.path().to_str().expect("utf-8"),
        "--scene",
        SCENE,
        "--width",
        "128",
        "--height",
        "96",
        "--frames",
        "0..6",
    ])
    .expect("parse");
    let replica_ssg::cli::Command::Render(args) = args.command else {
        panic!("render command");
    };
    let args = RenderCommandConfig::try_from(args)
        .expect("validates")
        .render;
    let summary = replica_ssg::commands::render::render(&args).expect("resume");
    assert_eq!(summary.skipped, 1, "only frame 0 was complete");
    assert_eq!(summary.rendered, 5);
    assert_same_folders(&sequence_dir(whole.path()), &dir);

    // Nothing to do the third time.
    let summary = replica_ssg::commands::render::render(&args).expect("again");
    assert_eq!((summary.rendered, summary.skipped), (0, 6));
}

#[test]
fn killed_process_resumes_to_the_same_files() {
    let whole = synth_root();
    render(whole.path(), &["--frames", "0..24"]);

    let killed = synth_root();
    let dir = sequence_dir(killed.path());
    let root = killed.path().to_str().expect("utf-8");
    let args = [
        "render",
        "--dataset",
        root,
        "--scene",
        SCENE,
        "--width",
        "128",
        "--height",
        "96",
        "--frames",
        "0..24",
    ];
    let mut child = std::process::Command::new(crate::REPLICA_SSG)
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn replica-ssg");
    // Kill it as soon as the first frame is complete (or give up waiting after a minute).
    let started = Instant::now();
    while !dir.join("frame-000000.pose.txt").exists() && started.elapsed() < Duration::from_mins(1)
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().expect("kill");
    child.wait().expect("wait");
    let complete_at_kill = (0..24)
        .filter(|f| dir.join(format!("frame-{f:06}.pose.txt")).exists())
        .count();
    eprintln!("{complete_at_kill} of 24 frames complete when killed");
    assert!(complete_at_kill < 24, "the process was killed midway");
    // No file in the folder is truncated: every visible file decodes or parses.
    for entry in std::fs::read_dir(&dir).expect("folder") {
        let path = entry.expect("entry").path();
        let name = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        if name.ends_with(".jpg") || name.ends_with(".png") {
            image::open(&path).unwrap_or_else(|e| panic!("{name} is truncated: {e}"));
        } else if name.ends_with(".pgm") {
            schema::sequence::DepthImage::read_pgm(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
    let status = std::process::Command::new(crate::REPLICA_SSG)
        .args(args)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("run replica-ssg");
    assert!(status.success());
    assert_same_folders(&sequence_dir(whole.path()), &dir);
}

/// Closest point of triangle `(a, b, c)` to `p` (Ericson, Real-Time Collision Detection, 5.1.5).
fn closest_on_triangle(
    p: glam::DVec3,
    a: glam::DVec3,
    b: glam::DVec3,
    c: glam::DVec3,
) -> glam::DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

#[test]
fn depth_instance_and_pose_agree_with_the_mesh() {
    // Every sampled pixel, back-projected from its centre with `_info.txt`'s intrinsics, its
    // `depth.pgm` value and its `pose.txt` (camera-to-world, x right, y down, z forward), lands
    // on a triangle of `habitat/mesh_semantic.ply` that carries the pixel's `instance.png` id.
    let root = synth_root();
    render(root.path(), &["--frames", "0..3", "--color", "vertex"]);
    let dir = sequence_dir(root.path());
    let mesh_path = root
        .path()
        .join("data")
        .join(SCENE)
        .join("habitat/mesh_semantic.ply");
    let mesh = renderer::mesh::load_replica_ply(&mesh_path).expect("semantic mesh");
    let info = schema::sequence::SequenceInfo::read(&dir.join("_info.txt")).expect("_info.txt");
    let k = info.depth;
    let mut by_id: BTreeMap<u32, Vec<[glam::DVec3; 3]>> = BTreeMap::new();
    for (t, &id) in mesh.triangles.iter().zip(&mesh.triangle_instance_ids) {
        let corner = |i: u32| mesh.positions[i as usize].as_dvec3();
        by_id
            .entry(id)
            .or_default()
            .push([corner(t[0]), corner(t[1]), corner(t[2])]);
    }
    let mut checked = 0;
    for frame in 0..3 {
        let name = |suffix: &str| dir.join(format!("frame-{frame:06}.{suffix}"));
        let pose = schema::sequence::read_pose_txt(&name("pose.txt")).expect("pose.txt");
        let depth = schema::sequence::DepthImage::read_pgm(&name("depth.pgm")).expect("depth.pgm");
        let image::DynamicImage::ImageLuma16(ids) =
            image::open(name("instance.png")).expect("instance.png")
        else {
            panic!("instance.png is not 16-bit greyscale");
        };
        for y in (0..depth.height).step_by(3) {
            for x in (0..depth.width).step_by(3) {
                let z = depth
                    .depth_meters(x, y, info.depth_shift)
                    .expect("in the image");
                let id = u32::from(ids.get_pixel(x, y).0[0]);
                assert!(
                    z > 0.0 && id != 0,
                    "frame {frame} ({x}, {y}): the room is closed"
                );
                let in_camera = glam::DVec3::new(
                    (f64::from(x) + 0.5 - k.cx) / k.fx * z,
                    (f64::from(y) + 0.5 - k.cy) / k.fy * z,
                    z,
                );
                let world = pose.transform_point(in_camera);
                let distance = by_id[&id]
                    .iter()
                    .map(|[a, b, c]| (closest_on_triangle(world, *a, *b, *c) - world).length())
                    .fold(f64::INFINITY, f64::min);
                // depth.pgm truncates to whole millimetres: the point is up to 1 mm short along
                // the ray (about 1.7 mm in the image corners at 90 degrees); 3 mm of slack.
                assert!(
                    distance < 3e-3,
                    "frame {frame} ({x}, {y}) id {id} depth {z}: {distance} m from the mesh"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 3 * 43 * 32);
}

#[test]
fn a_scene_without_textures_renders_with_vertex_colours() {
    // The same scene three times: PTex (the default with textures/), --color vertex, and the
    // default after deleting textures/: the last equals the vertex-colour render byte for byte.
    let color_of = |extra: &[&str], drop_textures: bool| {
        let root = synth_root();
        if drop_textures {
            std::fs::remove_dir_all(root.path().join("data").join(SCENE).join("textures"))
                .expect("remove textures/");
        }
        let mut args = vec!["--frames", "0..1"];
        args.extend_from_slice(extra);
        render(root.path(), &args);
        std::fs::read(sequence_dir(root.path()).join("frame-000000.color.jpg")).expect("color")
    };
    let ptex = color_of(&[], false);
    let vertex = color_of(&["--color", "vertex"], false);
    let no_textures = color_of(&[], true);
    assert!(
        ptex != vertex,
        "PTex and vertex colours differ on this scene"
    );
    assert!(
        no_textures == vertex,
        "without textures/ the default is vertex colours"
    );
}

#[test]
fn bad_inputs_are_errors_naming_the_file() {
    let message = |root: &Path, extra: &[&str]| {
        let root = root.to_str().expect("utf-8 path");
        let mut argv = vec![
            "replica-ssg",
            "render",
            "--dataset",
            root,
            "--scene",
            SCENE,
            "--width",
            "32",
            "--height",
            "24",
            "--frames",
            "0..1",
        ];
        argv.extend_from_slice(extra);
        let cli = replica_ssg::cli::Cli::try_parse_from(argv).expect("arguments parse");
        format!("{:#}", replica_ssg::run(cli).expect_err("a bad input"))
    };
    let root = synth_root();
    let scene_dir = root.path().join("data").join(SCENE);

    // A trajectory of one keyframe, and one whose translation has 2 numbers.
    let trajectories = root.path().join("bad_trajectories.json");
    let one_keyframe =
        format!(r#"{{"{SCENE}": [{{"translation": [0, 1, 0], "rotation": [1, 0, 0, 0]}}]}}"#);
    std::fs::write(&trajectories, one_keyframe).expect("write");
    let path = trajectories.to_str().expect("utf-8 path");
    let text = message(root.path(), &["--trajectories", path, "--poses-only"]);
    assert!(
        text.contains("bad_trajectories.json") && text.contains("at least 2"),
        "{text}"
    );
    let short = format!(
        "{{\"{SCENE}\": [{{\"translation\": [0, 1, 0], \"rotation\": [1, 0, 0, 0]}},\n{{\"translation\": [0, 1], \"rotation\": [1, 0, 0, 0]}}]}}"
    );
    std::fs::write(&trajectories, short).expect("write");
    let text = message(root.path(), &["--trajectories", path, "--poses-only"]);
    assert!(
        text.contains("bad_trajectories.json")
            && text.contains("[1].translation")
            && text.contains("line 2"),
        "{text}"
    );

    // A truncated colour mesh, then a missing semantic mesh.
    let mesh_ply = scene_dir.join("mesh.ply");
    let bytes = std::fs::read(&mesh_ply).expect("mesh.ply");
    std::fs::write(&mesh_ply, &bytes[..bytes.len() / 2]).expect("truncate");
    // Another colour source than an earlier run's needs --overwrite (the manifest records it).
    let text = message(root.path(), &["--color", "vertex", "--overwrite"]);
    assert!(
        text.contains("mesh.ply") && text.contains("truncated"),
        "{text}"
    );
    std::fs::remove_file(scene_dir.join("habitat/mesh_semantic.ply")).expect("remove");
    let text = message(root.path(), &["--overwrite"]);
    assert!(text.contains("habitat/mesh_semantic.ply"), "{text}");
    // No frame was written by the failed runs.
    let written =
        std::fs::read_dir(sequence_dir(root.path())).map_or(0, |entries| entries.flatten().count());
    assert!(
        written <= 3,
        "only _info.txt, _render.json and .render.lock at most: {written} files"
    );
}

#[test]
fn cpu_and_gpu_renderers_write_the_same_frames() {
    // `--renderer cpu` against `--renderer gpu` (lavapipe in CI) on the generated scene with PTex
    // colour: on at least 99.9% of the pixels the same instance id and 16-bit millimetre depth
    // within 1 unit (the renderers agree to 5e-6 relative in metres where they see the same
    // triangle, renderer/tests/integration/gpu_render.rs; at silhouettes rounding may pick the
    // neighbouring triangle), colour JPEGs within 2/255 on average.
    let gpu = synth_root();
    let cpu = synth_root();
    render(gpu.path(), &["--frames", "0..3", "--renderer", "gpu"]);
    render(cpu.path(), &["--frames", "0..3", "--renderer", "cpu"]);
    let (mut pixels, mut id_mismatches, mut depth_off, mut rgb_abs) =
        (0usize, 0usize, 0usize, 0u64);
    for frame in 0..3 {
        let name = |suffix: &str| format!("frame-{frame:06}.{suffix}");
        let read = |root: &Path, suffix: &str| sequence_dir(root).join(name(suffix));
        let ids = |root: &Path| {
            image::open(read(root, "instance.png"))
                .expect("instance png")
                .to_luma16()
                .into_raw()
        };
        let depth = |root: &Path| {
            image::open(read(root, "depth.pgm"))
                .expect("depth pgm")
                .to_luma16()
                .into_raw()
        };
        let rgb = |root: &Path| {
            image::open(read(root, "color.jpg"))
                .expect("colour jpg")
                .to_rgb8()
                .into_raw()
        };
        let (ig, ic, dg, dc) = (
            ids(gpu.path()),
            ids(cpu.path()),
            depth(gpu.path()),
            depth(cpu.path()),
        );
        pixels += ig.len();
        for n in 0..ig.len() {
            if ig[n] != ic[n] {
                id_mismatches += 1;
            } else if dg[n].abs_diff(dc[n]) > 1 {
                depth_off += 1;
            }
        }
        rgb_abs += rgb(gpu.path())
            .iter()
            .zip(rgb(cpu.path()))
            .map(|(a, b)| u64::from(a.abs_diff(b)))
            .sum::<u64>();
    }
    assert!(pixels == 3 * 128 * 96, "{pixels}");
    assert!(
        (id_mismatches + depth_off) * 1000 <= pixels,
        "of {pixels} pixels, {id_mismatches} ids and {depth_off} depths differ"
    );
    let mean = rgb_abs as f64 / (3 * pixels) as f64;
    assert!(mean < 2.0, "mean colour difference {mean}");
}
