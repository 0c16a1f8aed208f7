//! `replica-ssg render --shard I/N` and `render --verify` end to end on generated scenes
//! (docs/cluster.md): N shards as N concurrent processes write the same bytes as one unsharded
//! `--all-scenes` run; the shard index from the job schedulers' variables; bad specs; a shard
//! with another width or renderer refused by the sequence manifest; `--verify` finding a deleted
//! and a truncated file. Small frames (32 x 24) and the CPU rasteriser keep them fast.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use replica_ssg::commands::synth::SynthConfig;
use schema::render_manifest::{FrameLog, RenderSettings};
use workspace_tests::{error_text, folder_bytes, run_cli};

/// Two generated scenes (about 19 frames each at 2 fps for 4 s: the frame budget gives every
/// keyframe segment at least one frame).
const SCENES: [(&str, u64); 2] = [("shard_a", 11), ("shard_b", 12)];

/// The settings of every render here.
const SETTINGS: [&str; 10] = [
    "--width",
    "32",
    "--height",
    "24",
    "--fps",
    "2",
    "--seconds",
    "4",
    "--renderer",
    "cpu",
];

fn synth_root() -> tempfile::TempDir {
    let root = tempfile::tempdir().expect("temp dir");
    for (scene, seed) in SCENES {
        replica_ssg::commands::synth::run(&SynthConfig::new(root.path(), scene, seed))
            .expect("synth");
    }
    root
}

fn sequence_dir(root: &Path, scene: &str) -> PathBuf {
    root.join("data").join(scene).join("sequence")
}

/// `replica-ssg render --dataset ROOT <extra> <SETTINGS>` as a child process, without any of
/// the job schedulers' index variables unless `env` sets them.
fn command(root: &Path, extra: &[&str], env: &[(&str, &str)]) -> Command {
    let mut command = Command::new(crate::REPLICA_SSG);
    command
        .args(["render", "--dataset"])
        .arg(root)
        .args(extra)
        .args(SETTINGS)
        .args(["--jobs", "1"])
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null());
    for name in replica_ssg::commands::render::shard::INDEX_VARIABLES {
        command.env_remove(name);
    }
    for (name, value) in env {
        command.env(name, value);
    }
    command
}

fn output(root: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    command(root, extra, env).output().expect("run replica-ssg")
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// In-process `render --dataset ROOT <extra> <SETTINGS>`.
fn render(root: &Path, extra: &[&str]) -> anyhow::Result<std::process::ExitCode> {
    let mut args = vec!["render", "--dataset", root.to_str().expect("utf-8 path")];
    args.extend_from_slice(extra);
    args.extend_from_slice(&SETTINGS);
    run_cli(args)
}

#[test]
fn three_shard_processes_write_the_bytes_of_one_unsharded_run() {
    let whole = synth_root();
    render(whole.path(), &["--all-scenes"]).expect("unsharded run");
    let sharded = synth_root();
    // Chunks of 4 frames: with ~38 frames, every scene is split between two shards and the
    // middle shard spans both scenes, so two processes write each sequence folder at once.
    let children: Vec<_> = (0..3)
        .map(|i| {
            let shard = format!("{i}/3");
            command(
                sharded.path(),
                &["--shard", &shard, "--shard-chunk", "4"],
                &[],
            )
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn a shard")
        })
        .collect();
    let mut shares = Vec::new();
    for child in children {
        let out = child.wait_with_output().expect("shard runs");
        assert!(out.status.success(), "shard failed: {}", stderr(&out));
        shares.push(stdout(&out).lines().next().unwrap_or_default().to_owned());
    }
    assert!(
        shares[1].contains("shard_a") && shares[1].contains("shard_b"),
        "the middle shard spans both scenes: {shares:?}"
    );
    for (scene, _) in SCENES {
        let (a, b) = (
            sequence_dir(whole.path(), scene),
            sequence_dir(sharded.path(), scene),
        );
        // The frame log lists frames in the order they completed (shards and writer threads
        // interleave): the same records, each frame once, no line cut by a concurrent append.
        let read_log = |dir: &Path| FrameLog::read(&dir.join(FrameLog::FILE_NAME)).expect("log");
        let ((log_a, cut_a), (log_b, cut_b)) = (read_log(&a), read_log(&b));
        assert_eq!((cut_a, cut_b), (0, 0), "{scene}: no cut lines");
        assert_eq!(log_a, log_b, "{scene}: the same frame records");
        let lines = std::fs::read_to_string(b.join(FrameLog::FILE_NAME))
            .expect("log text")
            .lines()
            .count();
        assert_eq!(lines, log_b.frames.len(), "{scene}: one line per frame");
        // Everything else byte for byte: every frame file, `_info.txt`, `_render.json` (the
        // same settings and renderer), the empty lock file.
        let (mut files_a, mut files_b) = (
            folder_bytes(&a).expect("folder a"),
            folder_bytes(&b).expect("folder b"),
        );
        for files in [&mut files_a, &mut files_b] {
            files.remove(FrameLog::FILE_NAME);
        }
        assert_eq!(
            files_a.keys().collect::<Vec<_>>(),
            files_b.keys().collect::<Vec<_>>(),
            "{scene}: the same file names"
        );
        assert_eq!(
            files_a.len(),
            3 + 6 * log_a.frames.len(),
            "{scene}: _info.txt, _render.json, .render.lock and six files per frame"
        );
        for (name, bytes) in &files_a {
            assert!(bytes == &files_b[name], "{scene}: {name} differs");
        }
    }
    let verified = output(sharded.path(), &["--verify"], &[]);
    assert!(verified.status.success(), "{}", stdout(&verified));
    assert!(
        stdout(&verified).starts_with("verified 2 scenes, ")
            && stdout(&verified).contains("complete and consistent; drawn by cpu (2 scenes)"),
        "{}",
        stdout(&verified)
    );
}

#[test]
fn the_shard_index_comes_from_the_schedulers_variables() {
    // `--poses-only`: the share is printed first and nothing is drawn.
    let root = synth_root();
    let share = |extra: &[&str], env: &[(&str, &str)]| {
        let mut args = vec!["--poses-only", "--shard-chunk", "4"];
        args.extend_from_slice(extra);
        let out = output(root.path(), &args, env);
        assert!(out.status.success(), "{extra:?} {env:?}: {}", stderr(&out));
        stdout(&out).lines().next().unwrap_or_default().to_owned()
    };
    let explicit: Vec<String> = (0..3)
        .map(|i| share(&["--shard", &format!("{i}/3")], &[]))
        .collect();
    assert!(explicit[2].starts_with("shard 2/3: "), "{explicit:?}");
    let auto = ["--shard", "auto/3"];
    assert_eq!(share(&auto, &[("SLURM_ARRAY_TASK_ID", "1")]), explicit[1]);
    assert_eq!(share(&auto, &[("JOB_COMPLETION_INDEX", "2")]), explicit[2]);
    assert_eq!(
        share(&auto, &[("AWS_BATCH_JOB_ARRAY_INDEX", "0")]),
        explicit[0]
    );
    // Slurm first, then Kubernetes, then AWS Batch; an explicit index ignores them all.
    let all = [
        ("AWS_BATCH_JOB_ARRAY_INDEX", "2"),
        ("JOB_COMPLETION_INDEX", "1"),
        ("SLURM_ARRAY_TASK_ID", "0"),
    ];
    assert_eq!(share(&auto, &all), explicit[0]);
    assert_eq!(share(&auto, &all[..2]), explicit[1]);
    assert_eq!(share(&["--shard", "2/3"], &all), explicit[2]);
    // Bad values name the variable.
    for (env, says) in [
        (
            vec![("SLURM_ARRAY_TASK_ID", "seven")],
            "SLURM_ARRAY_TASK_ID=\"seven\"",
        ),
        (
            vec![("JOB_COMPLETION_INDEX", "3")],
            "JOB_COMPLETION_INDEX=3",
        ),
        (
            vec![("AWS_BATCH_JOB_ARRAY_INDEX", "")],
            "AWS_BATCH_JOB_ARRAY_INDEX=\"\"",
        ),
        (vec![], "one of SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX"),
    ] {
        let out = output(root.path(), &["--poses-only", "--shard", "auto/3"], &env);
        assert!(!out.status.success(), "{env:?} is refused");
        assert!(stderr(&out).contains(says), "{env:?}: {}", stderr(&out));
    }
}

#[test]
fn bad_shard_specs_are_clear_errors() {
    let root = tempfile::tempdir().expect("temp dir");
    let root = root.path().to_str().expect("utf-8 path");
    for (args, says) in [
        (vec!["--shard", "3/3"], "I must be below N"),
        (vec!["--shard", "x/3"], "not a whole number or `auto`"),
        (vec!["--shard", "3"], "expected I/N"),
        (vec!["--shard", "0/0"], "N must be at least 1"),
        (
            vec!["--shard", "0/2", "--shard-chunk", "0"],
            "--shard-chunk 0",
        ),
        (
            vec!["--shard", "0/2", "--frames", "0..3"],
            "cannot be used with",
        ),
        (vec!["--scene", "a", "--all-scenes"], "cannot be used with"),
        (vec![], "--all-scenes"),
    ] {
        let mut argv = vec!["render", "--dataset", root];
        argv.extend_from_slice(&args);
        let text = error_text(run_cli(argv));
        assert!(text.contains(says), "{args:?}: {text}");
    }
    // A dataset without scene folders.
    let text = error_text(run_cli(["render", "--dataset", root, "--shard", "0/2"]));
    assert!(text.contains("holds no scene folder"), "{text}");
}

#[test]
fn a_shard_with_another_width_or_renderer_is_refused() {
    let root = synth_root();
    let scene = SCENES[0].0;
    // Chunks of 4 frames, so that each shard has frames of the one scene.
    let first = ["--scene", scene, "--shard", "0/2", "--shard-chunk", "4"];
    render(root.path(), &first).expect("first shard");
    let manifest_path = sequence_dir(root.path(), scene).join(RenderSettings::FILE_NAME);
    let manifest = RenderSettings::read_if_exists(&manifest_path)
        .expect("manifest")
        .expect("written");
    assert_eq!(manifest.renderer.as_deref(), Some("cpu"));
    // The second shard with another width.
    let mut argv = vec![
        "render",
        "--dataset",
        root.path().to_str().expect("utf-8"),
        "--scene",
        scene,
        "--shard",
        "1/2",
        "--shard-chunk",
        "4",
    ];
    let mut other_width = argv.clone();
    other_width.extend(["--width", "48"]);
    other_width.extend(SETTINGS[2..].iter().copied());
    let text = error_text(run_cli(other_width));
    assert!(text.contains("other settings (width)"), "{text}");
    // ... and on the GPU (lavapipe in CI): `renderer` differs.
    argv.extend(SETTINGS[..8].iter().copied());
    argv.extend(["--renderer", "gpu"]);
    let text = error_text(run_cli(argv));
    assert!(
        text.contains("other settings (renderer)") && text.contains("drawn by the cpu renderer"),
        "{text}"
    );
    // A manifest of an older toolkit (no `renderer`) over recorded frames: unknown, refused ...
    let legacy = RenderSettings {
        renderer: None,
        ..manifest.clone()
    };
    legacy.write(&manifest_path).expect("write");
    let second = ["--scene", scene, "--shard", "1/2", "--shard-chunk", "4"];
    let text = error_text(render(root.path(), &second));
    assert!(
        text.contains("does not record which renderer drew its frames"),
        "{text}"
    );
    // ... unless --overwrite; and without recorded frames (a fresh --poses-only folder) it is
    // taken over.
    render(
        root.path(),
        &["--scene", scene, "--frames", "0..2", "--overwrite"],
    )
    .expect("--overwrite renders over it");
    let fresh = synth_root();
    render(fresh.path(), &["--scene", scene, "--poses-only"]).expect("poses only");
    let fresh_manifest = sequence_dir(fresh.path(), scene).join(RenderSettings::FILE_NAME);
    let read = |path: &Path| {
        RenderSettings::read_if_exists(path)
            .expect("manifest")
            .expect("written")
    };
    assert_eq!(read(&fresh_manifest).renderer, None, "nothing drawn yet");
    render(fresh.path(), &["--scene", scene, "--frames", "0..2"]).expect("takes it over");
    assert_eq!(read(&fresh_manifest).renderer.as_deref(), Some("cpu"));
    // A --poses-only run keeps the renderer the manifest records.
    render(fresh.path(), &["--scene", scene, "--poses-only"]).expect("poses only again");
    assert_eq!(read(&fresh_manifest).renderer.as_deref(), Some("cpu"));
}

#[test]
fn verify_finds_a_deleted_and_a_truncated_file_and_passes_when_complete() {
    let root = synth_root();
    render(root.path(), &["--all-scenes"]).expect("render");
    let verified = output(root.path(), &["--verify"], &[]);
    assert!(verified.status.success(), "{}", stdout(&verified));
    let line = stdout(&verified);
    assert!(
        line.starts_with("verified 2 scenes, ") && line.lines().count() == 1,
        "{line}"
    );
    let (a, b) = (
        sequence_dir(root.path(), SCENES[0].0),
        sequence_dir(root.path(), SCENES[1].0),
    );
    // While a render holds a sequence's lock (shared, as shards do), it is still being written.
    let lock = std::fs::File::open(a.join(".render.lock")).expect("lock file");
    lock.lock_shared().expect("lock");
    let writing = output(root.path(), &["--verify"], &[]);
    assert!(!writing.status.success());
    assert!(
        stdout(&writing).contains("1 scenes a render is still writing: shard_a"),
        "{}",
        stdout(&writing)
    );
    drop(lock);
    std::fs::remove_file(a.join("frame-000003.instance.png")).expect("delete");
    let color = b.join("frame-000005.color.jpg");
    let size = std::fs::metadata(&color).expect("colour").len();
    std::fs::File::options()
        .write(true)
        .open(&color)
        .and_then(|f| f.set_len(size / 2))
        .expect("truncate");
    let failed = output(root.path(), &["--verify"], &[]);
    assert!(!failed.status.success(), "incomplete: a non-zero exit");
    let report = stdout(&failed);
    assert!(
        report.contains("1 frames with a file missing: shard_a frame 3: instance.png missing"),
        "{report}"
    );
    assert!(
        report.contains(&format!(
            "1 frames with a file of another size than recorded: shard_b frame 5: color.jpg has \
             {} bytes, {size} recorded",
            size / 2
        )),
        "{report}"
    );
    assert!(
        stderr(&failed).contains("2 of ") && stderr(&failed).contains("frames are not complete"),
        "{}",
        stderr(&failed)
    );
    // One scene alone, and the other scene's problems are not its own.
    let one = output(root.path(), &["--verify", "--scene", SCENES[1].0], &[]);
    assert!(!one.status.success());
    assert!(!stdout(&one).contains("shard_a"), "{}", stdout(&one));
    // A resumed render repairs exactly those frames.
    render(root.path(), &["--all-scenes"]).expect("resume");
    let repaired = output(root.path(), &["--verify", "--checksums"], &[]);
    assert!(repaired.status.success(), "{}", stdout(&repaired));
    assert!(
        stdout(&repaired).contains("every file has its recorded CRC-32"),
        "{}",
        stdout(&repaired)
    );
    // A byte changed in place: the sizes agree, the CRC-32 does not.
    let depth = a.join("frame-000001.depth.pgm");
    let mut bytes = std::fs::read(&depth).expect("depth");
    let last = bytes.len() - 1;
    bytes[last] ^= 1;
    std::fs::write(&depth, bytes).expect("write");
    assert!(output(root.path(), &["--verify"], &[]).status.success());
    let changed = output(root.path(), &["--verify", "--checksums"], &[]);
    assert!(!changed.status.success());
    assert!(
        stdout(&changed).contains(
            "1 frames with a file of another CRC-32 than recorded: shard_a frame 1: depth.pgm"
        ),
        "{}",
        stdout(&changed)
    );
    render(root.path(), &["--all-scenes", "--overwrite"]).expect("render again");
    // Settings other than the rendering command line's are named.
    let mut other = command(root.path(), &["--verify"], &[]);
    other.args(["--hfov", "80"]);
    let other = other.output().expect("run");
    assert!(!other.status.success());
    assert!(
        stdout(&other).contains("2 scenes whose _render.json records other settings"),
        "{}",
        stdout(&other)
    );
}
