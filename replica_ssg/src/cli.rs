//! The command line: one subcommand per job, each with its raw arguments (`XArgs`) in
//! `commands/<name>`; [`Command::run`] turns them into the command's validated `XConfig` and runs
//! it.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::commands;

/// Builds, extends, validates and evaluates ReplicaSSG 3D semantic scene graph datasets.
#[derive(Debug, Parser)]
#[command(name = "replica-ssg", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check annotations against the mapping, the scenes and the published annotator's rules.
    Validate(commands::validate::ValidateArgs),
    /// Generate a furnished room in Replica's exact file format, with its annotations.
    Synth(commands::synth::SynthArgs),
    /// Render a scene's sequence (RGB, depth, instance ids, poses, boxes) along its trajectory,
    /// or every scene's, or a job array task's share (`--shard`); `--verify` checks the result.
    Render(commands::render::RenderArgs),
    /// Write `ReplicaSSG/objects.json` from every scene's `habitat/info_semantic.json`.
    Objects(commands::objects::ObjectsArgs),
    /// Write a scene's evaluation point cloud `labels.instances.annotated.v2.ply`.
    InstanceCloud(commands::instance_cloud::InstanceCloudArgs),
    /// Write the per-frame ground-truth 2D scene graphs `2DSG/{train,val,test}.json` and `rel.json`.
    #[command(name = "export-2dsg")]
    Export2dsg(commands::export_2dsg::Export2dsgArgs),
    /// Run FROSS on a split and write its 3D scene graph predictions.
    Fross(commands::fross::FrossArgs),
    /// Run FROSS and the evaluation for each value of one parameter; tables and a plot.
    Sweep(commands::sweep::SweepArgs),
    /// Evaluate FROSS predictions against the ground truth (recalls and per-class tables).
    Eval(commands::eval::EvalArgs),
    /// SLAM trajectories: export for ORB-SLAM3, import its poses, simulate, trajectory error.
    #[command(subcommand_required = true)]
    Slam(commands::slam::SlamArgs),
    /// Render a 3RScan scan as `rio_renderer_render_all <data> <scan> sequence 0` does.
    #[command(name = "render-3rscan")]
    Render3rscan(commands::rscan::render::Render3rscanArgs),
    /// Derive label sets: `3dssg-to-scannet` writes `3DSSG_subset/relationships20.json`.
    Labels(commands::rscan::labels::LabelsArgs),
    /// Dataset statistics per split and scene (classes, predicates, visibility), with plots.
    Stats(commands::stats::StatsArgs),
    /// Export FROSS predictions as graphviz DOT or node-link JSON.
    #[command(name = "export-graph")]
    ExportGraph(commands::export_graph::ExportGraphArgs),
    /// A scene rendered from a view with its 3D scene graph drawn over it, or a frame with its
    /// 2D scene graph (PNG and SVG).
    Figure(commands::figure::FigureArgs),
    /// Frames per second of the renderer on a scene's camera path, per output set and end to end.
    Bench(commands::bench::BenchArgs),
    /// The whole chain on a generated scene: synth, render, export, FROSS, evaluate, print the table.
    Demo(commands::demo::DemoArgs),
}

impl Command {
    /// Validates the arguments into the command's configuration and runs it. Returns the
    /// process exit code (1 when `validate` finds errors).
    ///
    /// # Errors
    /// An argument that does not validate, or any failure of the command, with context naming
    /// the file or scene involved.
    pub fn run(self) -> anyhow::Result<ExitCode> {
        use commands::{
            bench, demo, eval, export_2dsg, export_graph, figure, fross, instance_cloud, objects,
            render, slam, stats, sweep, synth, validate,
        };
        let done = |()| ExitCode::SUCCESS;
        match self {
            Self::Validate(args) => validate::run(&args.try_into()?),
            Self::Synth(args) => synth::run(&args.try_into()?).map(done),
            Self::Render(args) => render::run_command(&args.try_into()?).map(done),
            Self::Objects(args) => objects::run(&args.try_into()?).map(done),
            Self::InstanceCloud(args) => instance_cloud::run(&args.try_into()?).map(done),
            Self::Export2dsg(args) => export_2dsg::run(&args.try_into()?).map(done),
            Self::Fross(args) => fross::run(&args.try_into()?).map(done),
            Self::Eval(args) => eval::run(&args.try_into()?).map(done),
            Self::Slam(args) => slam::run(&args.try_into()?).map(done),
            Self::Sweep(args) => sweep::run(&args.try_into()?).map(done),
            Self::Render3rscan(args) => commands::rscan::render::run(&args.try_into()?).map(done),
            Self::Labels(args) => commands::rscan::labels::run(&args.into()).map(done),
            Self::Stats(args) => stats::run(&args.into()).map(done),
            Self::ExportGraph(args) => export_graph::run(&args.into()).map(done),
            Self::Figure(args) => figure::run(&args.try_into()?).map(done),
            Self::Bench(args) => bench::run(&args.try_into()?).map(done),
            Self::Demo(args) => demo::run(&args.try_into()?).map(done),
        }
    }
}
