//! `replica-ssg sweep`: FROSS and the evaluation for each value of one parameter, in parallel
//! (one graph per job), written as a Markdown and a CSV table and a plot of the recalls against
//! the value: the form of the paper's Table 5 (docs/fross-variants.md section 5).

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use rayon::prelude::*;

use ::fross::keyframe::KeyframeStrategy;
use ::fross::kim::similarity::ClassTopMode;

use crate::commands::eval::{self, EvalConfig};
use crate::commands::fross::{
    self, FrossConfig, FrossInput, MergerArg, MergerKind, SampleCountArg,
};
use crate::config::SplitArg;

/// Default output folder of `replica-ssg sweep`.
pub const DEFAULT_OUT_DIR: &str = "sweep";
/// The most values one sweep may have.
pub const MAX_VALUES: usize = 1000;

/// Arguments of `replica-ssg sweep` (exactly one of the swept parameters).
#[derive(Debug, Clone, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["gt_2dsg", "predictions"])))]
#[command(group(clap::ArgGroup::new("swept").required(true).args(["hellinger", "kf_interval", "obj_thresh", "rel_topk"])))]
pub struct SweepArgs {
    /// Dataset root (holds `data/`, `ReplicaSSG/`, `2DSG/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// The split to run.
    #[arg(long, value_enum)]
    pub split: SplitArg,
    /// Use the ground-truth 2D scene graphs.
    #[arg(long)]
    pub gt_2dsg: bool,
    /// Use predicted 2D scene graphs from this JSON Lines file.
    #[arg(long)]
    pub predictions: Option<PathBuf>,
    /// Sweep the Hellinger threshold: `start:stop:step` (stop included), e.g. `0.5:0.95:0.05`.
    #[arg(long)]
    pub hellinger: Option<String>,
    /// Sweep the periodic keyframe interval: `start:stop:step` (integers).
    #[arg(long)]
    pub kf_interval: Option<String>,
    /// Sweep the object threshold of predicted boxes: `start:stop:step`.
    #[arg(long)]
    pub obj_thresh: Option<String>,
    /// Sweep the relationships kept per predicted frame: `start:stop:step` (integers).
    #[arg(long)]
    pub rel_topk: Option<String>,
    /// Sample point counts of every run (`published` reproduces the published code).
    #[arg(long, value_enum, default_value_t = SampleCountArg::Real)]
    pub sample_count: SampleCountArg,
    /// The merger of every run.
    #[arg(long, value_enum, default_value_t = MergerArg::Gaussian)]
    pub merger: MergerArg,
    /// Output folder: `sweep_<parameter>.{md,csv,png,svg}` and `runs/` (every run's predictions).
    #[arg(long, default_value = DEFAULT_OUT_DIR)]
    pub out: PathBuf,
}

/// The swept parameter and its values.
#[derive(Clone, Debug, PartialEq)]
pub enum Swept {
    /// `--hellinger`.
    Hellinger(Vec<f64>),
    /// `--kf-interval` (periodic keyframes).
    KfInterval(Vec<usize>),
    /// `--obj-thresh`.
    ObjThresh(Vec<f64>),
    /// `--rel-topk`.
    RelTopk(Vec<usize>),
}

impl Swept {
    /// The parameter's name as on the command line.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Hellinger(_) => "hellinger",
            Self::KfInterval(_) => "kf-interval",
            Self::ObjThresh(_) => "obj-thresh",
            Self::RelTopk(_) => "rel-topk",
        }
    }

    /// The values as numbers.
    #[must_use]
    pub fn values(&self) -> Vec<f64> {
        match self {
            Self::Hellinger(v) | Self::ObjThresh(v) => v.clone(),
            Self::KfInterval(v) | Self::RelTopk(v) => v.iter().map(|&x| x as f64).collect(),
        }
    }

    /// The FROSS arguments of value `i`.
    fn apply(&self, i: usize, args: &mut FrossConfig) {
        match self {
            Self::Hellinger(v) => args.hellinger = v[i],
            Self::KfInterval(v) => {
                args.keyframes = KeyframeStrategy::Periodic { interval: v[i] };
            }
            Self::ObjThresh(v) => args.object_threshold = v[i],
            Self::RelTopk(v) => args.top_k_relationships = v[i],
        }
    }
}

/// The validated sweep.
#[derive(Clone, Debug)]
pub struct SweepConfig {
    /// Every run's other options.
    pub base: FrossConfig,
    /// The swept parameter.
    pub swept: Swept,
    /// Output folder.
    pub out: PathBuf,
}

/// Parses `start:stop:step` into `start + i step` for `i = 0, 1, ...` up to `stop` (included,
/// within a millionth of a step), rounded to 12 decimals.
///
/// # Errors
/// A message naming `flag` and what was expected.
pub fn parse_range(flag: &str, text: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let expected = || {
        anyhow!("{flag}: expected start:stop:step with step > 0 and start <= stop, found {text:?}")
    };
    let [a, b, s] = parts.as_slice() else {
        return Err(expected());
    };
    let (start, stop, step): (f64, f64, f64) = (
        a.trim().parse().map_err(|_| expected())?,
        b.trim().parse().map_err(|_| expected())?,
        s.trim().parse().map_err(|_| expected())?,
    );
    if !(start.is_finite() && stop.is_finite() && step.is_finite() && step > 0.0 && start <= stop) {
        return Err(expected());
    }
    let count = ((stop - start) / step + 1e-6).floor() + 1.0;
    if count > MAX_VALUES as f64 {
        bail!("{flag}: {text:?} has {count} values, expected at most {MAX_VALUES}");
    }
    Ok((0..count as usize)
        .map(|i| ((start + i as f64 * step) * 1e12).round() / 1e12)
        .collect())
}

fn parse_int_range(flag: &str, text: &str) -> Result<Vec<usize>> {
    let values = parse_range(flag, text)?;
    values
        .iter()
        .map(|&v| {
            if v.fract() == 0.0 && v >= 1.0 {
                Ok(v as usize)
            } else {
                bail!("{flag}: expected whole numbers of at least 1, found {v} in {text:?}")
            }
        })
        .collect()
}

impl TryFrom<SweepArgs> for SweepConfig {
    type Error = anyhow::Error;

    fn try_from(a: SweepArgs) -> Result<Self> {
        let swept = match (&a.hellinger, &a.kf_interval, &a.obj_thresh, &a.rel_topk) {
            (Some(t), None, None, None) => Swept::Hellinger(parse_range("--hellinger", t)?),
            (None, Some(t), None, None) => Swept::KfInterval(parse_int_range("--kf-interval", t)?),
            (None, None, Some(t), None) => Swept::ObjThresh(parse_range("--obj-thresh", t)?),
            (None, None, None, Some(t)) => Swept::RelTopk(parse_int_range("--rel-topk", t)?),
            _ => bail!(
                "expected exactly one of --hellinger, --kf-interval, --obj-thresh, --rel-topk"
            ),
        };
        if matches!(swept, Swept::ObjThresh(_) | Swept::RelTopk(_)) && a.predictions.is_none() {
            bail!(
                "--{}: only changes predicted 2D scene graphs: give --predictions FILE",
                swept.name()
            );
        }
        let mut base = FrossConfig::new(a.dataset, PathBuf::new());
        base.split = a.split.into();
        base.input = match (a.gt_2dsg, a.predictions) {
            (false, Some(path)) => FrossInput::Predictions(path),
            (true, None) => FrossInput::Gt2dsg,
            _ => bail!("--gt-2dsg / --predictions: expected exactly one of them"),
        };
        base.sample_count = a.sample_count.into();
        base.merger = match a.merger {
            MergerArg::Gaussian => MergerKind::Gaussian,
            MergerArg::Kim => MergerKind::Kim(ClassTopMode::Published),
        };
        base.no_progress = true;
        base.check()?;
        Ok(Self {
            base,
            swept,
            out: a.out,
        })
    }
}

/// The recalls of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// The swept value.
    pub value: f64,
    /// Object, predicate, relationship recall@1, mean object and mean predicate recall@1.
    pub recalls: [f64; 5],
    /// Nodes over all scenes.
    pub nodes: usize,
    /// Keyframes over all scenes.
    pub keyframes: usize,
}

/// Metric names, in `SweepRow::recalls` order.
pub const METRICS: [&str; 5] = [
    "object R@1",
    "predicate R@1",
    "relationship R@1",
    "object mR@1",
    "predicate mR@1",
];

/// Runs every value (in parallel) and returns the rows in value order.
///
/// # Errors
/// The first failing run, with its value.
pub fn compute(config: &SweepConfig) -> Result<Vec<SweepRow>> {
    let runs = config.out.join("runs");
    std::fs::create_dir_all(&runs).with_context(|| format!("creating {}", runs.display()))?;
    let values = config.swept.values();
    (0..values.len())
        .into_par_iter()
        .map(|i| -> Result<SweepRow> {
            let mut args = config.base.clone();
            config.swept.apply(i, &mut args);
            args.out = runs.join(format!("{}-{}.json", config.swept.name(), values[i]));
            let (predictions, summary) = fross::compute(&args)
                .with_context(|| format!("--{} {}", config.swept.name(), values[i]))?;
            predictions.write(&args.out)?;
            let evaluation = eval::compute(&EvalConfig {
                dataset: args.dataset.clone(),
                split: args.split,
                predictions: args.out.clone(),
                json: false,
                explain: false,
                label_categories: args.label_categories,
            })?;
            let r = &evaluation.report;
            Ok(SweepRow {
                value: values[i],
                recalls: [
                    r.object_recall(),
                    r.predicate_recall(),
                    r.relationship_recall(),
                    r.mean_object_recall(),
                    r.mean_predicate_recall(),
                ],
                nodes: summary.nodes,
                keyframes: summary.keyframes,
            })
        })
        .collect()
}

/// The Markdown table.
#[must_use]
pub fn markdown(name: &str, rows: &[SweepRow]) -> String {
    let mut out = format!("| {name} | {} | nodes | keyframes |\n", METRICS.join(" | "));
    out.push_str(&format!("|{}\n", "---:|".repeat(METRICS.len() + 3)));
    for r in rows {
        let cells: Vec<String> = r.recalls.iter().map(|v| format!("{v:.4}")).collect();
        out.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            r.value,
            cells.join(" | "),
            r.nodes,
            r.keyframes
        ));
    }
    out
}

/// The CSV table (full precision).
#[must_use]
pub fn csv(name: &str, rows: &[SweepRow]) -> String {
    let mut out = format!(
        "{name},object_recall,predicate_recall,relationship_recall,object_mean_recall,predicate_mean_recall,nodes,keyframes\n"
    );
    for r in rows {
        let cells: Vec<String> = r
            .recalls
            .iter()
            .map(std::string::ToString::to_string)
            .collect();
        out.push_str(&format!(
            "{},{},{},{}\n",
            r.value,
            cells.join(","),
            r.nodes,
            r.keyframes
        ));
    }
    out
}

/// Runs the sweep and writes the tables and the plot.
///
/// # Errors
/// A failing run or an unwritable output.
pub fn run(config: &SweepConfig) -> Result<()> {
    let rows = compute(config)?;
    let name = config.swept.name();
    let stem = config.out.join(format!("sweep_{name}"));
    let md = markdown(name, &rows);
    schema::io::write_atomic(&stem.with_extension("md"), md.as_bytes())
        .with_context(|| format!("writing {}", stem.with_extension("md").display()))?;
    schema::io::write_atomic(&stem.with_extension("csv"), csv(name, &rows).as_bytes())
        .with_context(|| format!("writing {}", stem.with_extension("csv").display()))?;
    let series: Vec<crate::plot::Series> = METRICS
        .iter()
        .enumerate()
        .map(|(m, label)| crate::plot::Series {
            label: (*label).to_owned(),
            points: rows.iter().map(|r| (r.value, r.recalls[m])).collect(),
        })
        .collect();
    let title = format!(
        "Recall against --{name} ({})",
        config.base.split.short_name()
    );
    let written = crate::plot::line_chart(
        &crate::plot::LineChart {
            title: &title,
            x_label: name,
            y_label: "recall@1",
            series: &series,
            equal_aspect: false,
            y_range: Some((0.0, 1.0)),
        },
        &stem,
    )?;
    let mut out = crate::config::stdout();
    write!(out, "{md}")?;
    writeln!(out, "wrote {}.md, {}.csv", stem.display(), stem.display())?;
    for path in written {
        writeln!(out, "wrote {}", path.display())?;
    }
    out.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_the_stop_and_reject_bad_input() {
        let v = parse_range("--hellinger", "0.5:0.95:0.05").expect("range");
        assert_eq!(v.len(), 10);
        assert_eq!(v[0], 0.5);
        assert_eq!(v[1], 0.55);
        assert_eq!(v[9], 0.95);
        assert_eq!(
            parse_int_range("--rel-topk", "1:10:3").expect("ints"),
            vec![1, 4, 7, 10]
        );
        for bad in ["0.5:0.9", "a:b:c", "1:0:0.1", "0:1:0", "0:1:-1"] {
            let e = parse_range("--hellinger", bad).expect_err(bad).to_string();
            assert!(e.contains("--hellinger: expected start:stop:step"), "{e}");
        }
        assert!(parse_int_range("--kf-interval", "0.5:2:0.5").is_err());
        assert!(parse_range("--hellinger", "0:1:0.0000001").is_err());
    }

    #[test]
    fn tables_have_one_row_per_value() {
        let rows = vec![SweepRow {
            value: 0.85,
            recalls: [0.5, 0.25, 0.125, 1.0, 0.0],
            nodes: 3,
            keyframes: 4,
        }];
        let md = markdown("hellinger", &rows);
        assert!(
            md.contains("| 0.85 | 0.5000 | 0.2500 | 0.1250 | 1.0000 | 0.0000 | 3 | 4 |"),
            "{md}"
        );
        let c = csv("hellinger", &rows);
        assert_eq!(c.lines().nth(1), Some("0.85,0.5,0.25,0.125,1,0,3,4"));
    }
}
