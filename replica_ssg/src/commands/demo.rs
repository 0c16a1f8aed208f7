//! `replica-ssg demo`: the whole chain on a generated scene, each stage through the other
//! commands' library functions: `synth` (a furnished room in Replica's format), `render` (its
//! RGB-D sequence with instance boxes), `export-2dsg` (ground-truth 2D scene graphs), `objects`,
//! `instance-cloud` (the evaluation cloud), `fross` on the ground-truth 2D scene graphs, and
//! `eval`, whose table it prints, and `slam` (FROSS again on simulated SLAM poses with a
//! lost-tracking gap: `slam::chain`). One line per stage with its time.
//!
//! The defaults (480 x 270, 10 fps, 20 s: about 200 frames) take about 15 s in a release build
//! on 2 CPU cores with Mesa's lavapipe (rendering about 19 frames/s), well under 3 minutes.

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;

use super::eval::{EvalConfig, Evaluation};
use super::export_2dsg::{Export2dsgOptions, Export2dsgSummary, export_2dsg};
use super::fross::{DEFAULT_HELLINGER, FrossConfig};
use super::instance_cloud::{InstanceCloudSummary, write_instance_cloud};
use super::objects::{ObjectsSummary, write_objects};
use super::render::{RenderConfig, RenderSummary, render};
use super::synth::{SynthConfig, synthesize};
use crate::config::ConfigError;

/// Default of `--out`.
pub const DEFAULT_OUT: &str = "out/demo";
/// Default of `--scene`.
pub const DEFAULT_SCENE: &str = "demo_room";
/// Default of `--seed`.
pub const DEFAULT_SEED: u64 = 0;
/// Default of `--width`, pixels.
pub const DEFAULT_WIDTH: u32 = 480;
/// Default of `--height`, pixels.
pub const DEFAULT_HEIGHT: u32 = 270;
/// Default of `--fps`.
pub const DEFAULT_FPS: f64 = 10.0;
/// Default of `--seconds`.
pub const DEFAULT_SECONDS: f64 = 20.0;
/// Default of `--rscan-frames`: the frames of `synth --format 3rscan`.
pub const DEFAULT_RSCAN_FRAMES: usize = super::rscan::synth::DEFAULT_FRAMES;

/// Arguments of `replica-ssg demo`.
#[derive(Clone, Debug, clap::Args)]
pub struct DemoArgs {
    /// Dataset root to create (or extend): the scene goes to `DIR/data/<scene>/`, the 2D scene
    /// graphs to `DIR/2DSG/`, the predictions to `DIR/fross_test.json`. FROSS and the evaluation
    /// run over every scene of `DIR`'s test split.
    #[arg(long, default_value = DEFAULT_OUT)]
    pub out: PathBuf,
    /// Scene name.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: String,
    /// Random seed of the generated room.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Image width in pixels.
    #[arg(long, default_value_t = DEFAULT_WIDTH)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = DEFAULT_HEIGHT)]
    pub height: u32,
    /// Frames per second along the camera path.
    #[arg(long, default_value_t = DEFAULT_FPS)]
    pub fps: f64,
    /// Length of the sequence in seconds.
    #[arg(long, default_value_t = DEFAULT_SECONDS)]
    pub seconds: f64,
    /// FROSS's Hellinger merging threshold.
    #[arg(long, default_value_t = DEFAULT_HELLINGER)]
    pub hellinger: f64,
    /// `replica` (the chain above) or `3rscan` (a generated 3RScan scan: synth --format 3rscan,
    /// render-3rscan, labels, export-2dsg --label-set scannet20, fross and eval on ScanNet
    /// classes; `--out`, `--seed`, `--hellinger` and `--rscan-frames` apply).
    #[arg(long, value_enum, default_value_t = DatasetKind::Replica)]
    pub dataset_kind: DatasetKind,
    /// Frames of the generated 3RScan sequence (`--dataset-kind 3rscan` only; 960 x 540 each).
    #[arg(long, default_value_t = DEFAULT_RSCAN_FRAMES)]
    pub rscan_frames: usize,
}

/// Which chain `demo` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DatasetKind {
    /// ReplicaSSG.
    #[value(name = "replica")]
    Replica,
    /// 3RScan + 3DSSG.
    #[value(name = "3rscan")]
    Rscan,
}

/// What `replica-ssg demo` runs: the configuration of every stage.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoConfig {
    /// The generated scene and the dataset root it goes to.
    pub synth: SynthConfig,
    /// Rendering of its sequence.
    pub render: RenderConfig,
    /// FROSS on the ground-truth 2D scene graphs of the test split.
    pub fross: FrossConfig,
    /// Evaluation of FROSS's predictions.
    pub eval: EvalConfig,
    /// Which chain runs: ReplicaSSG (the stages above) or 3RScan (its own chain into the same
    /// root, with the seed and the Hellinger threshold above).
    pub dataset_kind: DatasetKind,
    /// Frames of the 3RScan chain's sequence.
    pub rscan_frames: usize,
}

impl DemoConfig {
    /// The defaults of the command line, writing into `out`.
    #[must_use]
    pub fn new(out: impl Into<PathBuf>) -> Self {
        Self::with(
            out.into(),
            DEFAULT_SCENE,
            DEFAULT_SEED,
            (DEFAULT_WIDTH, DEFAULT_HEIGHT),
            (DEFAULT_FPS, DEFAULT_SECONDS),
            DEFAULT_HELLINGER,
        )
    }

    /// Scene `scene` from `seed` in `out`, rendered at `size` with `(fps, seconds)`, FROSS at
    /// the Hellinger threshold `hellinger`.
    #[must_use]
    pub fn with(
        out: PathBuf,
        scene: &str,
        seed: u64,
        size: (u32, u32),
        timing: (f64, f64),
        hellinger: f64,
    ) -> Self {
        let predictions = out.join("fross_test.json");
        Self {
            synth: SynthConfig::new(&out, scene, seed),
            render: RenderConfig {
                width: size.0,
                height: size.1,
                fps: timing.0,
                seconds: Some(timing.1),
                overwrite: true,
                ..RenderConfig::new(&out, scene)
            },
            fross: FrossConfig {
                hellinger,
                ..FrossConfig::new(&out, &predictions)
            },
            eval: EvalConfig::new(&out, predictions),
            dataset_kind: DatasetKind::Replica,
            rscan_frames: DEFAULT_RSCAN_FRAMES,
        }
    }

    /// The dataset root.
    #[must_use]
    pub fn dataset(&self) -> &std::path::Path {
        &self.synth.out
    }

    /// The scene name.
    #[must_use]
    pub fn scene(&self) -> &str {
        &self.synth.scene
    }
}

impl TryFrom<DemoArgs> for DemoConfig {
    type Error = ConfigError;

    fn try_from(args: DemoArgs) -> Result<Self, ConfigError> {
        let mut config = Self::with(
            args.out,
            &args.scene,
            args.seed,
            (args.width, args.height),
            (args.fps, args.seconds),
            args.hellinger,
        );
        config.dataset_kind = args.dataset_kind;
        if !(1..=super::rscan::synth::MAX_FRAMES).contains(&args.rscan_frames) {
            return Err(ConfigError::new(
                "--rscan-frames",
                format!(
                    "1..={}, found {}",
                    super::rscan::synth::MAX_FRAMES,
                    args.rscan_frames
                ),
            ));
        }
        config.rscan_frames = args.rscan_frames;
        config.render.check()?;
        config.fross.check()?;
        Ok(config)
    }
}

/// What every stage of a demo run produced.
#[derive(Debug)]
pub struct DemoReport {
    /// The dataset root.
    pub dataset: PathBuf,
    /// Annotated objects and relationships of the generated scene.
    pub synth_objects: usize,
    /// Relationships of the generated scene.
    pub synth_relationships: usize,
    /// The rendering run.
    pub render: RenderSummary,
    /// The 2D scene graph export.
    pub export: Export2dsgSummary,
    /// `objects.json`.
    pub objects: ObjectsSummary,
    /// The evaluation cloud.
    pub instance_cloud: InstanceCloudSummary,
    /// The predictions file.
    pub predictions: PathBuf,
    /// The evaluation of the predictions.
    pub evaluation: Evaluation,
    /// FROSS on simulated SLAM poses (`slam export`, `simulate`, `import --lost skip`).
    pub slam: super::slam::chain::SlamChain,
    /// `(stage, seconds)` in order.
    pub stage_seconds: Vec<(&'static str, f64)>,
}

/// Times one stage, prints its line, and records it.
fn stage<T>(
    stages: &mut Vec<(&'static str, f64)>,
    name: &'static str,
    quiet: bool,
    body: impl FnOnce() -> anyhow::Result<(T, String)>,
) -> anyhow::Result<T> {
    let start = Instant::now();
    let (value, line) = body().with_context(|| format!("demo stage {name}"))?;
    let seconds = start.elapsed().as_secs_f64();
    if !quiet {
        let mut out = crate::config::stdout();
        writeln!(
            out,
            "[{}/8] {name:<15} {line} ({seconds:.1} s)",
            stages.len() + 1
        )
        .and_then(|()| out.flush())?;
    }
    stages.push((name, seconds));
    Ok(value)
}

/// Runs the chain; with `quiet`, prints nothing (for tests).
///
/// # Errors
/// The first stage that fails, with its name and the file involved.
pub fn run_demo(config: &DemoConfig, quiet: bool) -> anyhow::Result<DemoReport> {
    let dataset = config.dataset().to_path_buf();
    let scene = config.scene();
    let mut stages = Vec::with_capacity(8);

    let (synth_objects, synth_relationships) = stage(&mut stages, "synth", quiet, || {
        let (generated, _) = synthesize(&config.synth)?;
        let objects = generated.layout.objects.len();
        let relationships = generated.relationships.len();
        let line = format!(
            "{scene}: {objects} objects, {relationships} relationships, {} faces",
            generated.mesh.quads.len()
        );
        Ok(((objects, relationships), line))
    })?;

    let render_summary = stage(&mut stages, "render", quiet, || {
        let summary = render(&config.render)?;
        let line = format!(
            "{} frames at {}x{} ({:.1} frames/s)",
            summary.rendered,
            config.render.width,
            config.render.height,
            summary.frames_per_second()
        );
        Ok((summary, line))
    })?;

    let export = stage(&mut stages, "export-2dsg", quiet, || {
        let summary = export_2dsg(&dataset, &Export2dsgOptions::default())?;
        let test = summary.split(schema::splits::Split::Test);
        let line = format!(
            "test: {} images, {} boxes, {} relationships",
            test.images, test.annotations, test.relationships
        );
        Ok((summary, line))
    })?;

    let objects = stage(&mut stages, "objects", quiet, || {
        let summary = write_objects(&dataset, &[scene.to_owned()])?;
        let ids: usize = summary.generated.iter().map(|(_, ids)| ids).sum();
        let line = format!("{ids} instance ids -> {}", summary.path.display());
        Ok((summary, line))
    })?;

    let instance_cloud = stage(&mut stages, "instance-cloud", quiet, || {
        let summary = write_instance_cloud(&dataset, scene)?;
        let line = format!("{} points, {} instances", summary.points, summary.instances);
        Ok((summary, line))
    })?;

    let predictions = config.fross.out.clone();
    stage(&mut stages, "fross", quiet, || {
        let (output, summary) = super::fross::compute(&config.fross)?;
        output.write(&predictions)?;
        let merge_ms = if summary.merge_us.is_empty() {
            0.0
        } else {
            summary.merge_us.iter().sum::<f64>() / summary.merge_us.len() as f64 / 1e3
        };
        let line = format!(
            "{} frames -> {} nodes, {} edges ({merge_ms:.3} ms merging per frame)",
            summary.frames, summary.nodes, summary.edges
        );
        Ok(((), line))
    })?;

    let evaluation = stage(&mut stages, "eval", quiet, || {
        let evaluation = super::eval::compute(&config.eval)?;
        let line = format!(
            "{} ground-truth objects, {} relationships",
            evaluation.report.objects.len(),
            evaluation.report.triplets.len()
        );
        Ok((evaluation, line))
    })?;

    let slam = stage(&mut stages, "slam", quiet, || {
        let chain = super::slam::chain::run_chain(&dataset, scene, &config.fross, 0)?;
        let [rel, obj, pred] = chain.recall.map(|r| 100.0 * r);
        let line = format!(
            "simulated: {} of {} frames tracked ({} lost, not fused), ATE {:.3} m -> recall rel {rel:.1} obj {obj:.1} pred {pred:.1} %",
            chain.frames - chain.lost,
            chain.frames,
            chain.lost,
            chain.ate_rmse
        );
        Ok((chain, line))
    })?;

    Ok(DemoReport {
        slam,
        dataset,
        synth_objects,
        synth_relationships,
        render: render_summary,
        export,
        objects,
        instance_cloud,
        predictions,
        evaluation,
        stage_seconds: stages,
    })
}

/// Runs the command: the chain, then the evaluation table.
///
/// # Errors
/// See [`run_demo`]; a failure to write to stdout.
pub fn run(config: &DemoConfig) -> anyhow::Result<()> {
    if config.dataset_kind == DatasetKind::Rscan {
        return super::rscan::demo::run(
            config.dataset(),
            config.synth.seed,
            config.rscan_frames,
            config.fross.hellinger,
        );
    }
    let start = Instant::now();
    let report = run_demo(config, false)?;
    let mut out = crate::config::stdout();
    writeln!(out)?;
    write!(out, "{}", super::eval::text_report(&report.evaluation))?;
    writeln!(
        out,
        "demo: {:.1} s in total; dataset in {}, predictions in {}",
        start.elapsed().as_secs_f64(),
        report.dataset.display(),
        report.predictions.display()
    )?;
    out.flush()?;
    Ok(())
}
