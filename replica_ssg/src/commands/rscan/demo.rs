//! `replica-ssg demo --dataset-kind 3rscan`: the 3RScan chain on a generated scan, each stage
//! through the real command line: `synth --format 3rscan`, `render-3rscan`,
//! `labels 3dssg-to-scannet`, `export-2dsg --label-set scannet20`, `fross --label-categories
//! scannet --gt-2dsg`, `eval --label-categories scannet`. One line per stage with its time,
//! then the evaluation table.

use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use clap::Parser as _;

use crate::cli::Cli;

/// The scan id of the demo (3RScan ids are UUIDs).
pub const DEMO_SCAN: &str = "d7d40d40-7a5d-2b36-977e-4e8fdc5c7a5e";

/// Runs one command line (without the program name).
fn command(args: &[&str]) -> anyhow::Result<()> {
    let cli = Cli::try_parse_from(std::iter::once("replica-ssg").chain(args.iter().copied()))
        .with_context(|| format!("demo: arguments {args:?}"))?;
    crate::run(cli).with_context(|| format!("demo: replica-ssg {}", args.join(" ")))?;
    Ok(())
}

/// Runs the chain into `out` with the room of `seed` and `frames` frames.
///
/// # Errors
/// The first stage that fails.
pub fn run(out: &Path, seed: u64, frames: usize, hellinger: f64) -> anyhow::Result<()> {
    let root = out
        .to_str()
        .with_context(|| format!("demo: the path {} is not UTF-8", out.display()))?;
    let seed = seed.to_string();
    let frames = frames.to_string();
    let hellinger = hellinger.to_string();
    let predictions = out.join("fross_test.json");
    let predictions = predictions
        .to_str()
        .with_context(|| format!("demo: the path {} is not UTF-8", out.display()))?;
    let stages: [(&str, Vec<&str>); 6] = [
        (
            "synth",
            vec![
                "synth", "--format", "3rscan", "--out", root, "--scene", DEMO_SCAN, "--seed",
                &seed, "--frames", &frames,
            ],
        ),
        (
            "render-3rscan",
            vec!["render-3rscan", "--dataset", root, "--scan", DEMO_SCAN],
        ),
        (
            "labels",
            vec!["labels", "3dssg-to-scannet", "--dataset", root],
        ),
        (
            "export-2dsg",
            vec!["export-2dsg", "--dataset", root, "--label-set", "scannet20"],
        ),
        (
            "fross",
            vec![
                "fross",
                "--dataset",
                root,
                "--split",
                "test",
                "--gt-2dsg",
                "--label-categories",
                "scannet",
                "--hellinger",
                &hellinger,
                "--out",
                predictions,
            ],
        ),
        (
            "eval",
            vec![
                "eval",
                "--dataset",
                root,
                "--split",
                "test",
                "--predictions",
                predictions,
                "--label-categories",
                "scannet",
            ],
        ),
    ];
    let count = stages.len();
    for (i, (name, args)) in stages.iter().enumerate() {
        println!("[{}/{count}] {name}", i + 1);
        let start = Instant::now();
        command(args)?;
        println!(
            "[{}/{count}] {name} done ({:.1} s)",
            i + 1,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
