//! `replica-ssg bench`: frames per second of the renderer on a scene's own camera path, for
//! each output set (depth + instance ids; + RGB from vertex colours; + RGB from PTex) and end to
//! end with encoding and writing every file (into a temporary folder), naming the adapter.
//!
//! The adapter is the one `render` uses (a discrete GPU first, then integrated, then a CPU driver
//! such as lavapipe; `WGPU_ADAPTER_NAME` picks one by name), so the same command runs unchanged
//! on a GPU node (renderer/benches/README.md).

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use renderer::RenderedFrame;
use renderer::backend::SceneRenderer;
use renderer::gpu::{CameraView, Outputs};
use schema::layout::DatasetLayout;
use schema::sequence::pose_txt;

use super::render::pipeline::{load_semantic_mesh, prepare_renderer};
use super::render::{self, ColorMode, FrameRange, RenderConfig, RendererArg};
use crate::config::ConfigError;

/// Default frames of the camera path to measure.
pub const DEFAULT_FRAMES: FrameRange = FrameRange {
    start: 0,
    end: Some(30),
};

/// Arguments of `replica-ssg bench`.
#[derive(Clone, Debug, clap::Args)]
pub struct BenchArgs {
    /// Dataset root (holding `ReplicaSSG/trajectories.json` and `data/<scene>/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Scene name.
    #[arg(long)]
    pub scene: String,
    /// Frames of the scene's camera path to render (as `render --frames`) [default: 0..30].
    #[arg(long)]
    pub frames: Option<FrameRange>,
    /// Image width in pixels.
    #[arg(long, default_value_t = render::DEFAULT_WIDTH)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = render::DEFAULT_HEIGHT)]
    pub height: u32,
    /// Encoding and writing threads of the end-to-end run [default: number of cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Which renderer to measure, as `render --renderer` (auto: the CPU rasteriser when the only
    /// Vulkan adapter is a CPU driver such as lavapipe, the GPU otherwise).
    #[arg(long, value_enum, default_value_t = RendererArg::Auto)]
    pub renderer: RendererArg,
}

/// The validated settings of `replica-ssg bench`.
#[derive(Clone, Debug)]
pub struct BenchConfig {
    /// The `render` settings whose camera path and output the bench uses (`frames` holds the
    /// frames to render).
    pub render: RenderConfig,
}

impl TryFrom<BenchArgs> for BenchConfig {
    type Error = ConfigError;

    fn try_from(args: BenchArgs) -> Result<Self, ConfigError> {
        if args.jobs == Some(0) {
            return Err(ConfigError::new("--jobs 0", "at least one thread"));
        }
        let mut render = RenderConfig::new(&args.dataset, &args.scene);
        render.width = args.width;
        render.height = args.height;
        render.jobs = args.jobs;
        render.frames = args.frames.unwrap_or(DEFAULT_FRAMES);
        render.renderer = args.renderer.into();
        render.check()?;
        Ok(Self { render })
    }
}

/// One measured output set.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchRow {
    /// What was produced.
    pub label: String,
    /// Frames rendered.
    pub frames: usize,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// CPU seconds of the whole process (all threads) over the same span, where the system
    /// reports them (Linux): on a shared machine the steadier figure of work done.
    pub cpu_seconds: Option<f64>,
}

impl BenchRow {
    /// Frames per second.
    #[must_use]
    pub fn frames_per_second(&self) -> f64 {
        self.frames as f64 / self.seconds.max(f64::MIN_POSITIVE)
    }
}

/// What the bench measured.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchReport {
    /// The adapter's name, backend and type.
    pub adapter: String,
    /// Scene, frames and size.
    pub setup: String,
    /// One row per output set.
    pub rows: Vec<BenchRow>,
}

/// CPU time used so far by this process, all threads together (user + system), in seconds;
/// `None` where `/proc/self/stat` is not readable (other systems than Linux).
fn process_cpu_seconds() -> Option<f64> {
    // proc(5): after the command name in parentheses, fields 14 and 15 (utime, stime) in clock
    // ticks; USER_HZ is 100 on every Linux target (the kernel's ABI, whatever its HZ).
    const TICKS_PER_SECOND: f64 = 100.0;
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after_name = &stat[stat.rfind(')')? + 1..];
    let mut fields = after_name.split_whitespace().skip(11);
    let user: u64 = fields.next()?.parse().ok()?;
    let system: u64 = fields.next()?.parse().ok()?;
    Some((user + system) as f64 / TICKS_PER_SECOND)
}

/// Renders `views` pipelined (the GPU's readback ring full; the CPU renders at submission) and
/// returns the seconds taken, wall clock and CPU.
fn time_frames(
    renderer: &mut SceneRenderer,
    views: &[CameraView],
    outputs: Outputs,
) -> anyhow::Result<(f64, Option<f64>)> {
    let mut frame = RenderedFrame::default();
    // One frame first, so that pipeline compilation and first-touch costs are not measured.
    if let Some(view) = views.first() {
        renderer.submit(view, outputs)?;
        while renderer.finish_into(&mut frame)? {}
    }
    let cpu_before = process_cpu_seconds();
    let started = Instant::now();
    for view in views {
        if renderer.num_in_flight() == renderer.num_slots() {
            renderer.finish_into(&mut frame)?;
        }
        renderer.submit(view, outputs)?;
    }
    while renderer.finish_into(&mut frame)? {}
    let seconds = started.elapsed().as_secs_f64();
    let cpu_seconds = process_cpu_seconds()
        .zip(cpu_before)
        .map(|(after, before)| after - before);
    Ok((seconds, cpu_seconds))
}

/// Runs the bench.
///
/// # Errors
/// Missing scene files, no adapter, or a failed render or write.
pub fn bench(config: &BenchConfig) -> anyhow::Result<BenchReport> {
    let args = &config.render;
    let trajectory = render::plan_trajectory(args)?;
    let range = args
        .frames
        .resolve(trajectory.num_frames())
        .map_err(anyhow::Error::msg)?;
    let intrinsics = args.intrinsics();
    let poses: Vec<schema::Pose> = range
        .clone()
        .map(|frame| trajectory.published_pose_of_frame(frame))
        .collect();
    let views: Vec<CameraView> = poses
        .iter()
        .map(|&pose| CameraView::with_habitat_clip(intrinsics, pose))
        .collect();
    let layout = DatasetLayout::detect(&args.dataset);
    let semantic = load_semantic_mesh(&layout, &args.scene)?;
    let mut rows = Vec::new();
    let mut adapter = String::new();
    // Vertex colours, then PTex when the scene has textures: one upload each.
    for color in [ColorMode::Vertex, ColorMode::Ptex] {
        let ptex_available =
            renderer::ptex::PtexScene::is_available(&layout.scene_dir(&args.scene));
        if color == ColorMode::Ptex && !ptex_available {
            continue;
        }
        let (mut renderer, _) = prepare_renderer(
            &layout,
            &args.scene,
            color,
            args.renderer,
            &semantic,
            &intrinsics,
        )?;
        renderer.description().clone_into(&mut adapter);
        let sets: &[(&str, Outputs)] = if color == ColorMode::Vertex {
            &[
                ("depth + instance", Outputs::DEPTH_INSTANCE),
                ("+ RGB from vertex colours", Outputs::ALL),
            ]
        } else {
            &[("+ RGB from PTex", Outputs::ALL)]
        };
        for &(label, outputs) in sets {
            let (seconds, cpu_seconds) = time_frames(&mut renderer, &views, outputs)?;
            rows.push(BenchRow {
                label: label.to_owned(),
                frames: views.len(),
                seconds,
                cpu_seconds,
            });
        }
    }
    drop(semantic);

    // End to end: the render command's own loop and writer pool, into a temporary folder.
    let out = tempfile::tempdir()?;
    let pose_texts: Vec<String> = poses.iter().map(pose_txt).collect();
    let frames: Vec<(usize, &str)> = range
        .clone()
        .zip(pose_texts.iter().map(String::as_str))
        .collect();
    let timing = render::run_frames(args, out.path(), &frames, range.start, &poses)?;
    rows.push(BenchRow {
        label: format!(
            "end to end, written ({:.1} ms encoding per frame)",
            timing.encode_seconds * 1000.0 / frames.len().max(1) as f64
        ),
        frames: frames.len(),
        seconds: timing.seconds,
        // Not measured: the run loads the scene again, which its CPU time would include.
        cpu_seconds: None,
    });
    Ok(BenchReport {
        adapter,
        setup: format!(
            "{}: frames {}..{} at {} x {}",
            args.scene, range.start, range.end, intrinsics.width, intrinsics.height
        ),
        rows,
    })
}

/// Runs the bench and prints its table.
///
/// # Errors
/// As [`bench()`].
pub fn run(config: &BenchConfig) -> anyhow::Result<()> {
    let report = bench(config)?;
    let mut out = crate::config::stdout();
    writeln!(out, "adapter: {}", report.adapter)?;
    writeln!(out, "{}", report.setup)?;
    for row in &report.rows {
        let per_frame = |seconds: f64| 1000.0 * seconds / row.frames.max(1) as f64;
        let cpu = row.cpu_seconds.map_or(String::new(), |cpu| {
            format!(", {:.1} ms of CPU per frame", per_frame(cpu))
        });
        writeln!(
            out,
            "{:52} {:7.2} frames/s ({:.1} ms per frame{cpu})",
            row.label,
            row.frames_per_second(),
            per_frame(row.seconds),
        )?;
    }
    Ok(())
}
