//! `replica-ssg demo --dataset-kind 3rscan`: the 3RScan chain on a generated scan, each stage
//! the command's own `run` on the configuration of its command line: `synth --format 3rscan`,
//! `render-3rscan`, `labels 3dssg-to-scannet`, `export-2dsg --label-set scannet20`, `fross
//! --label-categories scannet --gt-2dsg`, `eval --label-categories scannet`. One line per stage with its time,
//! then the evaluation table.

use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use schema::{LabelCategories, Split};

use super::labels::LabelsConfig;
use super::render::Render3rscanConfig;
use super::synth::RscanSynthConfig;
use crate::commands::eval::EvalConfig;
use crate::commands::fross::FrossConfig;

/// The scan id of the demo (3RScan ids are UUIDs).
pub const DEMO_SCAN: &str = "d7d40d40-7a5d-2b36-977e-4e8fdc5c7a5e";

/// One stage of the chain: its command name and what it runs.
type Stage<'a> = (&'static str, Box<dyn Fn() -> anyhow::Result<()> + 'a>);

/// Runs the chain into `out` with the room of `seed` and `frames` frames.
///
/// # Errors
/// The first stage that fails, or a Hellinger threshold that is not a positive number.
pub fn run(out: &Path, seed: u64, frames: usize, hellinger: f64) -> anyhow::Result<()> {
    let predictions = out.join("fross_test.json");
    let mut fross = FrossConfig::new(out, &predictions);
    fross.split = Split::Test;
    fross.hellinger = hellinger;
    fross.label_categories = LabelCategories::Scannet;
    fross.check()?;
    let mut eval = EvalConfig::new(out, &predictions);
    eval.split = Split::Test;
    eval.label_categories = LabelCategories::Scannet;
    let stages: [Stage<'_>; 6] = [
        (
            "synth",
            Box::new(|| {
                super::synth::run(&RscanSynthConfig {
                    out: out.to_path_buf(),
                    scan: DEMO_SCAN.to_owned(),
                    seed,
                    frames,
                    split: Split::Test,
                })
            }),
        ),
        (
            "render-3rscan",
            Box::new(|| {
                super::render::run(&Render3rscanConfig {
                    dataset: out.to_path_buf(),
                    scan: DEMO_SCAN.to_owned(),
                    frames: None,
                    overwrite: false,
                })
            }),
        ),
        (
            "labels",
            Box::new(|| {
                super::labels::run(&LabelsConfig {
                    dataset: out.to_path_buf(),
                })
            }),
        ),
        ("export-2dsg", Box::new(|| super::export::run(out))),
        ("fross", Box::new(|| crate::commands::fross::run(&fross))),
        ("eval", Box::new(|| crate::commands::eval::run(&eval))),
    ];
    let count = stages.len();
    for (i, (name, stage)) in stages.iter().enumerate() {
        println!("[{}/{count}] {name}", i + 1);
        let start = Instant::now();
        stage().with_context(|| format!("demo: {name}"))?;
        println!(
            "[{}/{count}] {name} done ({:.1} s)",
            i + 1,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
