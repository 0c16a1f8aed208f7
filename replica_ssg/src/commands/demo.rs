//! `replica-ssg demo`: the whole chain on a generated scene, each stage through the other
//! commands' library functions: `synth` (a furnished room in Replica's format), `render` (its
//! RGB-D sequence with instance boxes), `export-2dsg` (ground-truth 2D scene graphs), `objects`,
//! `instance-cloud` (the evaluation cloud), `fross` on the ground-truth 2D scene graphs, and
//! `eval`, whose table it prints. One line per stage with its time.
//!
//! The defaults (480 x 270, 10 fps, 20 s: about 200 frames) take about 15 s in a release build
//! on 2 CPU cores with Mesa's lavapipe (rendering about 19 frames/s), well under 3 minutes.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use clap::Parser as _;

use super::eval::{EvalArgs, Evaluation};
use super::export_2dsg::{Export2dsgOptions, Export2dsgSummary, export_2dsg};
use super::fross::FrossArgs;
use super::instance_cloud::{InstanceCloudSummary, write_instance_cloud};
use super::objects::{ObjectsSummary, write_objects};
use super::render::{RenderArgs, RenderSummary, render};
use super::synth::{Scale, Split as SynthSplit, SynthArgs, synthesize};
use crate::cli::{Cli, Command};

/// Arguments of `replica-ssg demo`.
#[derive(Clone, Debug, clap::Args)]
pub struct DemoArgs {
    /// Dataset root to create (or extend): the scene goes to `DIR/data/<scene>/`, the 2D scene
    /// graphs to `DIR/2DSG/`, the predictions to `DIR/fross_test.json`. FROSS and the evaluation
    /// run over every scene of `DIR`'s test split.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Scene name.
    #[arg(long, default_value = "demo_room")]
    pub scene: String,
    /// Random seed of the generated room.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Image width in pixels.
    #[arg(long, default_value_t = 480)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 270)]
    pub height: u32,
    /// Frames per second along the camera path.
    #[arg(long, default_value_t = 10.0)]
    pub fps: f64,
    /// Length of the sequence in seconds.
    #[arg(long, default_value_t = 20.0)]
    pub seconds: f64,
    /// FROSS's Hellinger merging threshold.
    #[arg(long, default_value_t = 0.85)]
    pub hellinger: f64,
}

impl DemoArgs {
    /// The defaults of the command line, writing into `out`.
    #[must_use]
    pub fn new(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            scene: "demo_room".to_owned(),
            seed: 0,
            width: 480,
            height: 270,
            fps: 10.0,
            seconds: 20.0,
            hellinger: 0.85,
        }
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
    /// `(stage, seconds)` in order.
    pub stage_seconds: Vec<(&'static str, f64)>,
}

/// Parses the arguments of one subcommand through the real command line, so that every option
/// the demo does not set keeps the command line's default.
fn subcommand(args: &[&str]) -> anyhow::Result<Command> {
    let cli = Cli::try_parse_from(std::iter::once("replica-ssg").chain(args.iter().copied()))
        .with_context(|| format!("demo: arguments {args:?}"))?;
    Ok(cli.command)
}

fn path_arg(path: &Path) -> anyhow::Result<&str> {
    path.to_str()
        .with_context(|| format!("demo: the path {} is not UTF-8", path.display()))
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
        println!(
            "[{}/7] {name:<15} {line} ({seconds:.1} s)",
            stages.len() + 1
        );
    }
    stages.push((name, seconds));
    Ok(value)
}

/// Runs the chain; with `quiet`, prints nothing (for tests).
///
/// # Errors
/// The first stage that fails, with its name and the file involved.
pub fn run_demo(args: &DemoArgs, quiet: bool) -> anyhow::Result<DemoReport> {
    let dataset = args.out.clone();
    let root = path_arg(&dataset)?.to_owned();
    let mut stages = Vec::with_capacity(7);

    let synth_args = SynthArgs {
        out: dataset.clone(),
        scene: args.scene.clone(),
        seed: args.seed,
        scale: Scale::Small,
        split: SynthSplit::Test,
    };
    let (synth_objects, synth_relationships) = stage(&mut stages, "synth", quiet, || {
        let (scene, _) = synthesize(&synth_args)?;
        let objects = scene.layout.objects.len();
        let relationships = scene.relationships.len();
        let line = format!(
            "{}: {objects} objects, {relationships} relationships, {} faces",
            args.scene,
            scene.mesh.quads.len()
        );
        Ok(((objects, relationships), line))
    })?;

    let render_args = RenderArgs {
        width: args.width,
        height: args.height,
        fps: args.fps,
        seconds: Some(args.seconds),
        overwrite: true,
        ..RenderArgs::new(&dataset, &args.scene)
    };
    let render_summary = stage(&mut stages, "render", quiet, || {
        let summary = render(&render_args)?;
        let line = format!(
            "{} frames at {}x{} ({:.1} frames/s)",
            summary.rendered,
            args.width,
            args.height,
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
        let summary = write_objects(&dataset, std::slice::from_ref(&args.scene))?;
        let ids: usize = summary.generated.iter().map(|(_, ids)| ids).sum();
        let line = format!("{ids} instance ids -> {}", summary.path.display());
        Ok((summary, line))
    })?;

    let instance_cloud = stage(&mut stages, "instance-cloud", quiet, || {
        let summary = write_instance_cloud(&dataset, &args.scene)?;
        let line = format!("{} points, {} instances", summary.points, summary.instances);
        Ok((summary, line))
    })?;

    let predictions = dataset.join("fross_test.json");
    let predictions_arg = path_arg(&predictions)?.to_owned();
    let hellinger = args.hellinger.to_string();
    stage(&mut stages, "fross", quiet, || {
        let Command::Fross(fross_args) = subcommand(&[
            "fross",
            "--dataset",
            &root,
            "--split",
            "test",
            "--gt-2dsg",
            "--hellinger",
            &hellinger,
            "--out",
            &predictions_arg,
        ])?
        else {
            anyhow::bail!("demo: `fross` parsed as another command");
        };
        let fross_args: FrossArgs = fross_args;
        let (output, summary) = super::fross::compute(&fross_args)?;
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
        let Command::Eval(eval_args) = subcommand(&[
            "eval",
            "--dataset",
            &root,
            "--split",
            "test",
            "--predictions",
            &predictions_arg,
        ])?
        else {
            anyhow::bail!("demo: `eval` parsed as another command");
        };
        let eval_args: EvalArgs = eval_args;
        let evaluation = super::eval::compute(&eval_args)?;
        let line = format!(
            "{} ground-truth objects, {} relationships",
            evaluation.report.objects.len(),
            evaluation.report.triplets.len()
        );
        Ok((evaluation, line))
    })?;

    Ok(DemoReport {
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
/// See [`run_demo`].
pub fn run(args: &DemoArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let report = run_demo(args, false)?;
    println!();
    print!("{}", super::eval::text_report(&report.evaluation));
    println!(
        "demo: {:.1} s in total; dataset in {}, predictions in {}",
        start.elapsed().as_secs_f64(),
        report.dataset.display(),
        report.predictions.display()
    );
    Ok(())
}
