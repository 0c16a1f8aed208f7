//! The per-stage timing report of a run, as the paper reports it (docs/fross-variants.md
//! section 4): per-frame latency of each stage and frames per second.

use serde_json::{Value, json};

/// Per-frame timings and counts of a run.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    /// Frames seen (every frame given to the keyframe selection).
    pub frames: usize,
    /// Frames merged (keyframes).
    pub keyframes: usize,
    /// Object stage (predicted input: keeping boxes) per frame, microseconds.
    pub object_us: Vec<f64>,
    /// Relationship stage (predicted input: ranking pairs) per keyframe, microseconds.
    pub relation_us: Vec<f64>,
    /// Lifting time per keyframe, microseconds (FROSS only; Kim's node model is in `merge_us`).
    pub lift_us: Vec<f64>,
    /// Merging time per keyframe, microseconds.
    pub merge_us: Vec<f64>,
    /// Processing time of the whole run (every stage of every frame, keyframe decisions
    /// included; file reading excluded), microseconds.
    pub processing_us: f64,
    /// Nodes over all scenes at the end.
    pub nodes: usize,
    /// Edges over all scenes at the end.
    pub edges: usize,
    /// `"gaussian"` or `"kim"`.
    pub merger: &'static str,
    /// The keyframe strategy's name.
    pub strategy: &'static str,
    /// With `--slam-poses`: frames ORB-SLAM3 lost that `slam import --lost skip` left without a
    /// pose, so they were not fused (docs/slam.md section 5).
    pub slam_skipped: Option<usize>,
    /// With `--slam-poses`: lost frames fused with a held pose (`slam import --lost hold`).
    pub slam_held: usize,
    /// Input frames (predicted lines or 2DSG images) of scenes outside the split: left out,
    /// with a warning.
    pub outside_split: usize,
}

impl RunSummary {
    /// Frames per second over the run: frames seen / processing time.
    #[must_use]
    pub fn fps(&self) -> f64 {
        if self.processing_us > 0.0 {
            self.frames as f64 / (self.processing_us / 1e6)
        } else {
            0.0
        }
    }

    /// Keyframes / frames (`main.py`'s "KF ratio").
    #[must_use]
    pub fn keyframe_ratio(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.keyframes as f64 / self.frames as f64
        }
    }
}

/// `(mean, median, max)`; zeros when empty.
#[must_use]
pub fn stats(values: &[f64]) -> (f64, f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let median = if n % 2 == 1 {
        sorted[n / 2]
    } else {
        f64::midpoint(sorted[n / 2 - 1], sorted[n / 2])
    };
    (mean, median, sorted[n - 1])
}

fn stages(summary: &RunSummary) -> Vec<(&'static str, &[f64])> {
    vec![
        ("objects", &summary.object_us),
        ("relationships", &summary.relation_us),
        ("lifting", &summary.lift_us),
        ("merging", &summary.merge_us),
    ]
}

/// The end-of-run report: counts, per-stage per-frame times, frames per second.
#[must_use]
pub fn summary_text(summary: &RunSummary) -> String {
    let mut out = format!(
        "merger: {}\nkeyframes: {} of {} frames (ratio {:.4}, strategy {})\nnodes: {}\nedges: {}\nper-frame time (ms)   mean     median   max\n",
        summary.merger,
        summary.keyframes,
        summary.frames,
        summary.keyframe_ratio(),
        summary.strategy,
        summary.nodes,
        summary.edges,
    );
    for (name, values) in stages(summary) {
        if values.is_empty() {
            continue;
        }
        let (mean, median, max) = stats(values);
        out.push_str(&format!(
            "  {name:<16}{:>9.4} {:>8.4} {:>8.4}\n",
            mean / 1e3,
            median / 1e3,
            max / 1e3
        ));
    }
    out.push_str(&format!("frames per second: {:.1}\n", summary.fps()));
    if let Some(skipped) = summary.slam_skipped {
        out.push_str(&format!(
            "slam poses: {skipped} lost frames not fused (slam import --lost skip), {} fused with a held pose\n",
            summary.slam_held
        ));
    }
    out
}

/// The same report as JSON (`--json`): stage times in microseconds.
#[must_use]
pub fn summary_json(summary: &RunSummary) -> Value {
    let mut stage_map = serde_json::Map::new();
    for (name, values) in stages(summary) {
        let (mean, median, max) = stats(values);
        stage_map.insert(
            name.to_owned(),
            json!({"count": values.len(), "mean_us": mean, "median_us": median, "max_us": max}),
        );
    }
    json!({
        "merger": summary.merger,
        "keyframe_strategy": summary.strategy,
        "frames": summary.frames,
        "keyframes": summary.keyframes,
        "keyframe_ratio": summary.keyframe_ratio(),
        "nodes": summary.nodes,
        "edges": summary.edges,
        "stages": Value::Object(stage_map),
        "processing_us": summary.processing_us,
        "fps": summary.fps(),
    })
}
