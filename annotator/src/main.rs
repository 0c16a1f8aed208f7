//! `annotator --dataset ROOT [--scene NAME]`: the ReplicaSSG annotation app.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Parser;

/// Label ReplicaSSG relationships in 3D, edit the class mapping, record camera paths.
#[derive(Debug, Parser)]
#[command(name = "annotator", version)]
struct Args {
    /// Dataset root (holds ReplicaSSG/ and data/<scene>/).
    #[arg(long)]
    dataset: PathBuf,
    /// Scene to open (else a scene picker is shown).
    #[arg(long)]
    scene: Option<String>,
    /// Print how many of the scene's relationships the geometric suggestions recover (and how
    /// many false ones they add), then exit. Needs --scene.
    #[arg(long)]
    evaluate_suggestions: bool,
    /// Measure the 3D view's frame rate headless over this many frames (at 320 x 180, the
    /// moving-camera size, 640 x 360 and 960 x 540), print it, and exit. Needs --scene.
    #[arg(long, value_name = "FRAMES")]
    measure_fps: Option<u32>,
    /// Test aid: add up to this many `near` relationships between the scene's objects, one
    /// saved edit at a time, printing `saved N` (N = triplets on disk) after each; the kill test
    /// uses it. Needs --scene.
    #[arg(long, hide = true, value_name = "EDITS")]
    selftest_edits: Option<usize>,
    /// Widest 3D render in pixels (the view is scaled beyond it).
    #[arg(long, default_value_t = 640)]
    max_render_width: u32,
}

fn run() -> anyhow::Result<()> {
    let args = Args::parse();
    if args.evaluate_suggestions {
        let scene = args
            .scene
            .as_deref()
            .context("--evaluate-suggestions needs --scene")?;
        let report = annotator::model::state::evaluate_suggestions(&args.dataset, scene)
            .with_context(|| format!("evaluate suggestions on {scene:?}"))?;
        println!("{report}");
        return Ok(());
    }
    if let Some(edits) = args.selftest_edits {
        let scene = args
            .scene
            .as_deref()
            .context("--selftest-edits needs --scene")?;
        return selftest_edits(&args.dataset, scene, edits);
    }
    if let Some(frames) = args.measure_fps {
        let scene = args
            .scene
            .as_deref()
            .context("--measure-fps needs --scene")?;
        for (w, h) in [(320, 180), (640, 360), (960, 540)] {
            let (adapter, render, total) =
                annotator::viewport::measure_fps(&args.dataset, scene, w, h, frames)
                    .map_err(|e| anyhow::anyhow!(e))
                    .with_context(|| format!("measure the view of {scene:?}"))?;
            println!(
                "{scene} {w}x{h} on {adapter}: render+readback {render:.1} fps, with compose {total:.1} fps"
            );
        }
        return Ok(());
    }
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1400.0, 860.0])
            .with_title("ReplicaSSG annotator"),
        ..Default::default()
    };
    let dataset = args.dataset.clone();
    let scene = args.scene.clone();
    let max_width = args.max_render_width;
    eframe::run_native(
        "ReplicaSSG annotator",
        options,
        Box::new(move |cc| {
            // The 3D view renders on egui's device and is shown as a texture.
            let factory = annotator::viewport::gpu_factory(cc.wgpu_render_state.as_ref());
            let app = annotator::AnnotatorApp::new(&dataset, scene.as_deref(), factory, max_width);
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("{e}"))
    .context("run the window")
}

/// Adds `near` relationships one at a time, reporting what is saved (see `--selftest-edits`).
fn selftest_edits(root: &std::path::Path, scene: &str, edits: usize) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut state = annotator::AnnotatorState::open(root)?;
    state.open_scene(scene)?;
    let ids: Vec<u32> = state.eligible_ids().into_iter().collect();
    let mut out = std::io::stdout().lock();
    let mut done = 0;
    'pairs: for (i, &a) in ids.iter().enumerate() {
        for &b in &ids[i + 1..] {
            if done == edits {
                break 'pairs;
            }
            if state
                .add_relationship(i64::from(a), "near", i64::from(b))
                .is_ok()
                && state.all_saved()
            {
                done += 1;
                writeln!(out, "saved {}", state.scene_relationships().len())?;
                out.flush()?;
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    // Before eframe or the renderer create a wgpu instance (the Vulkan loader's spurious
    // `error: XDG_RUNTIME_DIR ...` lines).
    let _ = renderer::environment::prepare_process_environment();
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("annotator: {e:#}");
            ExitCode::FAILURE
        }
    }
}
