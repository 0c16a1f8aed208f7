//! The command line: one subcommand per job, each with its arguments in `commands/<name>.rs`.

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
    /// Render a scene's sequence (RGB, depth, instance ids, poses, boxes) along its trajectory.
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
    /// Evaluate FROSS predictions against the ground truth (recalls and per-class tables).
    Eval(commands::eval::EvalArgs),
    /// The whole chain on a generated scene: synth, render, export, FROSS, evaluate, print the table.
    Demo(commands::demo::DemoArgs),
}
