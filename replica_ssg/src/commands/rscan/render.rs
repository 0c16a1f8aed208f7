//! `replica-ssg render-3rscan --dataset ROOT --scan ID`: writes into `ROOT/data/ID/sequence/`
//! what `rio_renderer_render_all ROOT/data ID sequence 0` writes (docs/3rscan.md section 4,
//! conventions in [`super::frame`]), headless on the GPU, loudly: every missing or malformed
//! input is an error naming the file (rio exits 0 with nothing written, or black images).
//!
//! Inputs: `sequence/_info.txt` (colour size and intrinsics), `frame-XXXXXX.pose.txt` from
//! 000000 up to the first missing number (rio's rule), `mesh.refined.v2.obj` with its material
//! and texture (colour, depth), `labels.instances.annotated.v2.ply` (labels, instances,
//! visibility) and 3DSSG's `objects.json` (`3DSSG/objects.json`, else `data/objects.json`).
//! Like `render`, every file is written under a temporary name and renamed, a frame whose six
//! files exist is skipped when the command runs again (`--overwrite` renders it again), and
//! `--frames A..B` renders a slice for sharding.

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use renderer::gpu::{CameraView, ColorSource, FrameRenderer, GpuContext, Outputs, SceneGpu};
use renderer::mesh::{load_ply, load_textured_obj};
use schema::rscan::{RscanLayout, SsgObjectsFile};
use schema::sequence::{SequenceInfo, read_pose_txt};
use schema::{Intrinsics, Pose};

use super::frame::{
    self, FAR_M, FrameRenders, LabelScene, NEAR_M, render_intrinsics, truncation_intrinsics,
};
use crate::commands::render::FrameRange;
use crate::commands::render::encode::{frame_file_name, remove_stale_partials};
use crate::commands::render::pipeline::progress_bar;

/// Arguments of `replica-ssg render-3rscan`.
#[derive(Clone, Debug, clap::Args)]
pub struct Render3rscanArgs {
    /// 3RScan root (holding `data/<scan>/` and `3DSSG/objects.json` or `data/objects.json`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Scan id (folder under `data/`).
    #[arg(long)]
    pub scan: String,
    /// Render only these frames: `A..B` (half-open), `A..`, `..B`, `A..=B` or `N`.
    #[arg(long)]
    pub frames: Option<FrameRange>,
    /// Render frames again even when their six files exist.
    #[arg(long)]
    pub overwrite: bool,
}

/// The validated settings of `render-3rscan`.
#[derive(Clone, Debug, PartialEq)]
pub struct Render3rscanConfig {
    /// 3RScan root.
    pub dataset: PathBuf,
    /// Scan id.
    pub scan: String,
    /// Frames to render (all when `None`).
    pub frames: Option<FrameRange>,
    /// Render complete frames again.
    pub overwrite: bool,
}

impl TryFrom<Render3rscanArgs> for Render3rscanConfig {
    type Error = anyhow::Error;

    fn try_from(args: Render3rscanArgs) -> anyhow::Result<Self> {
        let scan = args.scan;
        anyhow::ensure!(
            !scan.is_empty() && !scan.contains(['/', '\\']) && !scan.contains(".."),
            "--scan {scan:?}: expected a scan folder name"
        );
        Ok(Self {
            dataset: args.dataset,
            scan,
            frames: args.frames,
            overwrite: args.overwrite,
        })
    }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct Render3rscanSummary {
    /// Frames of the sequence (pose files found).
    pub num_frames: usize,
    /// The frames asked for.
    pub selected: std::ops::Range<usize>,
    /// Frames rendered.
    pub rendered: usize,
    /// Frames skipped because they were complete.
    pub skipped: usize,
    /// Seconds of rendering and writing.
    pub seconds: f64,
}

/// Reads `frame-000000.pose.txt`, `frame-000001.pose.txt`, ... up to the first missing one.
///
/// # Errors
/// No `frame-000000.pose.txt`, or a malformed pose file (named).
pub fn read_poses(sequence_dir: &std::path::Path) -> anyhow::Result<Vec<Pose>> {
    let mut poses = Vec::new();
    loop {
        let path = sequence_dir.join(frame_file_name(poses.len(), "pose.txt"));
        if !path.is_file() {
            break;
        }
        poses.push(read_pose_txt(&path)?);
    }
    anyhow::ensure!(
        !poses.is_empty(),
        "{} does not exist: rio_renderer reads poses from frame-000000.pose.txt up to the first \
         missing number (unzip the scan's sequence.zip into sequence/)",
        sequence_dir.join(frame_file_name(0, "pose.txt")).display()
    );
    Ok(poses)
}

fn require_file(path: &std::path::Path, what: &str) -> anyhow::Result<()> {
    anyhow::ensure!(path.is_file(), "{what} {} does not exist", path.display());
    Ok(())
}

fn view(intrinsics: Intrinsics, pose: Pose) -> CameraView {
    CameraView {
        intrinsics,
        world_from_camera: pose,
        near_meters: NEAR_M,
        far_meters: FAR_M,
    }
}

/// Renders the frames `config` asks for.
///
/// # Errors
/// A missing or malformed input (named), no GPU, or a file that cannot be written.
pub fn render(config: &Render3rscanConfig) -> anyhow::Result<Render3rscanSummary> {
    let layout = RscanLayout::new(&config.dataset);
    let scan = config.scan.as_str();
    let scan_dir = layout.scan_dir(scan);
    anyhow::ensure!(
        scan_dir.is_dir(),
        "scan folder {} does not exist",
        scan_dir.display()
    );
    let dir = layout.sequence_dir(scan);
    let info_path = dir.join(SequenceInfo::FILE_NAME);
    require_file(&info_path, "the sequence's calibration")?;
    let info = SequenceInfo::read(&info_path)?;
    let poses = read_poses(&dir)?;
    let objects_path = layout.existing_objects_json();
    require_file(
        &objects_path,
        "3DSSG's objects.json (3DSSG/objects.json or data/objects.json)",
    )?;
    let objects_file = SsgObjectsFile::read(&objects_path)?;
    let objects = objects_file.scan(scan).with_context(|| {
        format!(
            "scan {scan:?} is not in {} ({} scans there)",
            objects_path.display(),
            objects_file.scans.len()
        )
    })?;
    let label_path = layout.label_ply(scan);
    require_file(&label_path, "the label mesh")?;
    let obj_path = layout.mesh_obj(scan);
    require_file(&obj_path, "the textured mesh")?;

    let range = config
        .frames
        .unwrap_or(FrameRange::ALL)
        .resolve(poses.len())
        .map_err(anyhow::Error::msg)?;
    let removed = remove_stale_partials(&dir, &range);
    if removed > 0 {
        tracing::info!("removed {removed} temporary files left by an interrupted run");
    }
    let todo: Vec<usize> = range
        .clone()
        .filter(|&f| config.overwrite || !frame::is_complete(&dir, f))
        .collect();
    let skipped = range.len() - todo.len();
    if todo.is_empty() {
        return Ok(Render3rscanSummary {
            num_frames: poses.len(),
            selected: range,
            rendered: 0,
            skipped,
            seconds: 0.0,
        });
    }

    let label_mesh =
        load_ply(&label_path).with_context(|| format!("loading {}", label_path.display()))?;
    let labels = LabelScene::new(&label_mesh, objects)
        .with_context(|| format!("objects of scan {scan:?} in {}", objects_path.display()))?;
    drop(label_mesh);
    let obj =
        load_textured_obj(&obj_path).with_context(|| format!("loading {}", obj_path.display()))?;
    let ctx = GpuContext::new_headless()?;
    tracing::info!(
        "rendering {} frames of {scan} at {} x {} on {} ({} objects)",
        todo.len(),
        info.color.width,
        info.color.height,
        ctx.adapter_name(),
        labels.objects.len()
    );
    let obj_scene = SceneGpu::upload(&ctx, &obj, ColorSource::VertexColors(&obj))?;
    drop(obj);
    let label_scene = SceneGpu::upload(&ctx, &labels.mesh, ColorSource::None)?;
    let mut alone_scenes: HashMap<u32, SceneGpu> = HashMap::new();
    let k = render_intrinsics(&info.color);
    let k_truncation = truncation_intrinsics(&info.color);
    let mut renderer = FrameRenderer::new(&ctx, k.width, k.height)?;

    let started = Instant::now();
    let progress = progress_bar(todo.len());
    for &frame_index in &todo {
        let pose = poses[frame_index];
        let color = renderer.render(&ctx, &obj_scene, &view(k, pose), Outputs::ALL)?;
        let label = renderer.render(&ctx, &label_scene, &view(k, pose), Outputs::DEPTH_INSTANCE)?;
        let truncation = renderer.render(
            &ctx,
            &label_scene,
            &view(k_truncation, pose),
            Outputs::DEPTH_INSTANCE,
        )?;
        let mut alone = Vec::new();
        for index in frame::visible_objects(&labels, &label.instance_ids) {
            let scene = match alone_scenes.entry(index) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => e.insert(SceneGpu::upload(
                    &ctx,
                    &labels.faces_touching(index),
                    ColorSource::None,
                )?),
            };
            let rendered = renderer.render(&ctx, scene, &view(k, pose), Outputs::DEPTH_INSTANCE)?;
            let count = rendered
                .instance_ids
                .iter()
                .filter(|&&i| i == index)
                .count();
            alone.push((index, count as u32));
        }
        let renders = FrameRenders {
            width: k.width,
            height: k.height,
            rgb: color.rgb,
            depth_meters: color.depth_meters,
            labels: label.instance_ids,
            truncation: truncation.instance_ids,
            alone,
        };
        let outputs = frame::frame_outputs(&labels, &renders);
        frame::write_frame(&dir, frame_index, &outputs)?;
        progress.inc(1);
    }
    progress.finish_and_clear();
    Ok(Render3rscanSummary {
        num_frames: poses.len(),
        selected: range,
        rendered: todo.len(),
        skipped,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Runs the command and prints what it did.
///
/// # Errors
/// Any failure of [`render`].
pub fn run(config: &Render3rscanConfig) -> anyhow::Result<()> {
    let summary = render(config)?;
    println!(
        "{}: frames {}..{} of {}: rendered {}, skipped {} complete; {:.1} s",
        config.scan,
        summary.selected.start,
        summary.selected.end,
        summary.num_frames,
        summary.rendered,
        summary.skipped,
        summary.seconds
    );
    Ok(())
}
