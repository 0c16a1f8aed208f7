//! The render loop and its writer pool: the render thread keeps the renderer's ring full (on a
//! GPU, frame N+1 renders while frame N is copied out; the CPU rasteriser renders at submission
//! on all cores) and hands each finished frame to a bounded channel; a rayon pool of `--jobs`
//! threads encodes and writes them.

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use rayon::iter::{ParallelBridge as _, ParallelIterator as _};
use renderer::backend::{Device, RendererChoice, SceneRenderer};
use renderer::gpu::{CameraView, ColorSource, GpuContext, Outputs, SceneGpu};
use renderer::mesh::load_replica_ply;
use renderer::ptex::PtexScene;
use renderer::{CpuMesh, RenderedFrame};
use schema::layout::DatasetLayout;
use schema::{Intrinsics, Pose};

use super::{ColorMode, RenderCommandError, encode};

/// What to render.
pub(super) struct Job<'a> {
    pub layout: &'a DatasetLayout,
    pub scene: &'a str,
    pub dir: &'a Path,
    pub intrinsics: Intrinsics,
    /// Depth units per metre, from the `_info.txt` written.
    pub depth_shift: u32,
    pub color: ColorMode,
    pub jobs: Option<usize>,
    pub discard: bool,
    /// Frames to render with the `pose.txt` text of each.
    pub frames: &'a [(usize, &'a str)],
    /// The first frame of the run's range.
    pub first_frame: usize,
    /// The poses of the run's range: `poses[frame - first_frame]` is `frame`'s pose.
    pub poses: &'a [Pose],
}

/// How long things took.
pub(crate) struct Timing {
    pub seconds: f64,
    pub gpu_wait_seconds: f64,
    pub writer_wait_seconds: f64,
    pub encode_seconds: f64,
}

/// A finished frame on its way to a writer.
struct Finished<'a> {
    frame: usize,
    pose_text: &'a str,
    rendered: RenderedFrame,
}

/// The frames progress bar of `render` (also used by `render-3rscan`).
pub(crate) fn progress_bar(len: usize) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    if let Some(style) = progress_style() {
        bar.set_style(style);
    }
    bar
}

/// Elapsed time, the bar, frames done of the frames to render, frames per second (one decimal)
/// and the time left. `None` only if the template were malformed.
fn progress_style() -> Option<ProgressStyle> {
    let style = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} frames, {frames_per_sec}, {eta} left",
    )
    .ok()?;
    Some(style.progress_chars("=> ").with_key(
        "frames_per_sec",
        |state: &ProgressState, out: &mut dyn std::fmt::Write| {
            // Writing into the bar's line buffer cannot fail.
            let _ = write!(out, "{:.1} frames/s", state.per_sec());
        },
    ))
}

/// The scene's semantic mesh `habitat/mesh_semantic.ply` (depth and instance ids).
pub(crate) fn load_semantic_mesh(
    layout: &DatasetLayout,
    scene: &str,
) -> Result<CpuMesh, RenderCommandError> {
    let semantic_path = layout.mesh_semantic_ply(scene);
    load_replica_ply(&semantic_path).map_err(|source| RenderCommandError::Mesh {
        path: semantic_path.clone(),
        source: Box::new(source),
    })
}

/// A scene on the GPU: its device and its uploaded meshes.
pub(crate) struct UploadedScene {
    pub ctx: GpuContext,
    pub scene: SceneGpu,
}

/// The colour source the mode asks for: `mesh.ply` and, for PTex, the textures.
struct ColorData {
    mesh: CpuMesh,
    ptex: Option<PtexScene>,
}

impl ColorData {
    fn load(
        layout: &DatasetLayout,
        scene: &str,
        color: ColorMode,
    ) -> Result<Self, RenderCommandError> {
        let scene_dir = layout.scene_dir(scene);
        let mesh_path = layout.mesh_ply(scene);
        let mesh = load_replica_ply(&mesh_path).map_err(|source| RenderCommandError::Mesh {
            path: mesh_path.clone(),
            source: Box::new(source),
        })?;
        let use_ptex = match color {
            ColorMode::Auto => PtexScene::is_available(&scene_dir),
            ColorMode::Ptex => true,
            ColorMode::Vertex => false,
        };
        let ptex = if use_ptex {
            Some(
                PtexScene::load(&scene_dir, &mesh).map_err(|source| RenderCommandError::Ptex {
                    path: scene_dir.clone(),
                    source: Box::new(source),
                })?,
            )
        } else {
            None
        };
        Ok(Self { mesh, ptex })
    }

    fn source(&self) -> ColorSource<'_> {
        match &self.ptex {
            Some(p) => ColorSource::Ptex(p),
            None => ColorSource::VertexColors(&self.mesh),
        }
    }
}

/// Loads the colour source the mode asks for (`mesh.ply`, PTex textures) and uploads it with the
/// semantic mesh to a headless device.
pub(crate) fn upload_scene(
    layout: &DatasetLayout,
    scene: &str,
    color: ColorMode,
    semantic: &CpuMesh,
) -> Result<UploadedScene, RenderCommandError> {
    let data = ColorData::load(layout, scene, color)?;
    let ctx = GpuContext::new_headless().map_err(Box::new)?;
    let uploaded = SceneGpu::upload(&ctx, semantic, data.source()).map_err(Box::new)?;
    Ok(UploadedScene {
        ctx,
        scene: uploaded,
    })
}

/// The scene prepared on the renderer `choice` selects (`--renderer`), for `intrinsics`-sized
/// frames, and whether its colour is PTex.
pub(crate) fn prepare_renderer(
    layout: &DatasetLayout,
    scene: &str,
    color: ColorMode,
    choice: RendererChoice,
    semantic: &CpuMesh,
    intrinsics: &Intrinsics,
) -> Result<(SceneRenderer, bool), RenderCommandError> {
    let device = Device::open(choice).map_err(Box::new)?;
    prepare_renderer_on(layout, scene, color, device, semantic, intrinsics)
}

/// The scene prepared on `device` for `intrinsics`-sized frames, and whether its colour is PTex.
pub(crate) fn prepare_renderer_on(
    layout: &DatasetLayout,
    scene: &str,
    color: ColorMode,
    device: Device,
    semantic: &CpuMesh,
    intrinsics: &Intrinsics,
) -> Result<(SceneRenderer, bool), RenderCommandError> {
    let data = ColorData::load(layout, scene, color)?;
    let renderer = SceneRenderer::new(
        device,
        semantic,
        data.source(),
        renderer::ptex::ToneMapping::HABITAT,
        intrinsics.width,
        intrinsics.height,
    )
    .map_err(Box::new)?;
    Ok((renderer, data.ptex.is_some()))
}

/// Loads the scene, renders `job.frames` on `device` and writes them.
pub(super) fn run(job: &Job<'_>, device: Device) -> Result<Timing, RenderCommandError> {
    let semantic = load_semantic_mesh(job.layout, job.scene)?;
    let (mut renderer, ptex) = prepare_renderer_on(
        job.layout,
        job.scene,
        job.color,
        device,
        &semantic,
        &job.intrinsics,
    )?;
    tracing::info!(
        "rendering {} frames of {} at {} x {} on {} ({} colour)",
        job.frames.len(),
        job.scene,
        job.intrinsics.width,
        job.intrinsics.height,
        renderer.description(),
        if ptex { "PTex" } else { "vertex" }
    );
    // The renderer holds its own copies now.
    drop(semantic);

    let threads = job
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, usize::from))
        .max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("render-writer-{i}"))
        .build()
        .map_err(|e| RenderCommandError::Worker(e.to_string()))?;
    let progress = progress_bar(job.frames.len());
    let started = Instant::now();
    let (sender, receiver) = sync_channel::<Finished<'_>>(threads * 2);
    let encode_nanos = AtomicU64::new(0);
    let (loop_result, write_result) = std::thread::scope(|s| {
        let progress_ref = &progress;
        let encode_nanos = &encode_nanos;
        let writer = s.spawn(move || {
            pool.install(|| {
                receiver.into_iter().par_bridge().try_for_each(|finished| {
                    let began = Instant::now();
                    encode::write_frame(
                        job.dir,
                        finished.frame,
                        &finished.rendered,
                        finished.pose_text,
                        job.depth_shift,
                    )?;
                    let nanos = u64::try_from(began.elapsed().as_nanos()).unwrap_or(u64::MAX);
                    encode_nanos.fetch_add(nanos, Ordering::Relaxed);
                    progress_ref.inc(1);
                    Ok::<(), RenderCommandError>(())
                })
            })
        });
        let loop_result = render_loop(job, &mut renderer, sender, &progress);
        let write_result = writer
            .join()
            .unwrap_or_else(|_| Err(RenderCommandError::Worker("a writer panicked".to_owned())));
        (loop_result, write_result)
    });
    progress.finish_and_clear();
    // A writer error is the cause when the render loop stopped because the writers went away.
    write_result?;
    let (gpu_wait, writer_wait) = loop_result?;
    Ok(Timing {
        seconds: started.elapsed().as_secs_f64(),
        gpu_wait_seconds: gpu_wait.as_secs_f64(),
        writer_wait_seconds: writer_wait.as_secs_f64(),
        encode_seconds: Duration::from_nanos(encode_nanos.into_inner()).as_secs_f64(),
    })
}

/// Submits every frame, finishing the oldest when the renderer's ring is full, and sends the
/// finished frames to the writers. Returns the time spent waiting for the renderer (on the CPU:
/// rendering) and for the writers.
fn render_loop<'a>(
    job: &Job<'a>,
    renderer: &mut SceneRenderer,
    sender: SyncSender<Finished<'a>>,
    progress: &ProgressBar,
) -> Result<(Duration, Duration), RenderCommandError> {
    let mut gpu_wait = Duration::ZERO;
    let mut writer_wait = Duration::ZERO;
    let mut in_flight = std::collections::VecDeque::with_capacity(renderer.num_slots());
    let mut next = job.frames.iter();
    // Reused when frames are discarded.
    let mut discarded = RenderedFrame::default();
    loop {
        // Keep the ring full.
        while in_flight.len() < renderer.num_slots() {
            let Some(&(frame, pose_text)) = next.next() else {
                break;
            };
            let view =
                CameraView::with_habitat_clip(job.intrinsics, job.poses[frame - job.first_frame]);
            let waited = Instant::now();
            renderer.submit(&view, Outputs::ALL).map_err(Box::new)?;
            gpu_wait += waited.elapsed();
            in_flight.push_back((frame, pose_text));
        }
        let Some((frame, pose_text)) = in_flight.pop_front() else {
            break;
        };
        let waited = Instant::now();
        let mut rendered = if job.discard {
            std::mem::take(&mut discarded)
        } else {
            RenderedFrame::default()
        };
        renderer.finish_into(&mut rendered).map_err(Box::new)?;
        gpu_wait += waited.elapsed();
        if job.discard {
            discarded = rendered;
            progress.inc(1);
            continue;
        }
        let waited = Instant::now();
        let sent = sender.send(Finished {
            frame,
            pose_text,
            rendered,
        });
        writer_wait += waited.elapsed();
        if sent.is_err() {
            // The writers stopped on an error; it is reported by the caller.
            break;
        }
    }
    // Frames still in flight (after a writer error) are dropped with the renderer.
    Ok((gpu_wait, writer_wait))
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use indicatif::{ProgressDrawTarget, TermLike};

    use super::*;

    /// A terminal that records what the bar writes.
    #[derive(Debug, Default, Clone)]
    struct Recorder(Arc<Mutex<String>>);

    impl TermLike for Recorder {
        fn width(&self) -> u16 {
            200
        }
        fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn write_line(&self, s: &str) -> std::io::Result<()> {
            self.write_str(s)
        }
        fn write_str(&self, s: &str) -> std::io::Result<()> {
            self.0.lock().expect("recorder lock").push_str(s);
            Ok(())
        }
        fn clear_line(&self) -> std::io::Result<()> {
            Ok(())
        }
        fn flush(&self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn progress_bar_shows_frames_frames_per_second_and_time_left() {
        let recorder = Recorder::default();
        let bar = progress_bar(50);
        bar.set_draw_target(ProgressDrawTarget::term_like(Box::new(recorder.clone())));
        std::thread::sleep(Duration::from_millis(20));
        bar.inc(10);
        bar.abandon();
        let text = recorder.0.lock().expect("recorder lock").clone();
        assert!(text.contains(" 10/50 frames, "), "{text:?}");
        assert!(text.trim_end().ends_with(" left"), "{text:?}");
        // The rate has one decimal and names its unit: "<digits>.<digit> frames/s".
        let rate = text
            .split(", ")
            .find(|part| part.ends_with(" frames/s"))
            .unwrap_or_else(|| panic!("no frames/s in {text:?}"));
        let number = rate.trim_end_matches(" frames/s");
        let (whole, decimals) = number.split_once('.').expect("a decimal point");
        assert!(
            !whole.is_empty() && whole.bytes().all(|b| b.is_ascii_digit()),
            "{rate:?}"
        );
        assert_eq!(decimals.len(), 1, "{rate:?}");
        assert!(number.parse::<f64>().expect("a number") > 0.0, "{rate:?}");
    }
}
