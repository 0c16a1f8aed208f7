//! The plots of `replica-ssg stats --out DIR`, each as PNG and SVG through [`crate::plot`].

use std::path::{Path, PathBuf};

use schema::dataset_stats::{DatasetStats, Histogram};

use super::summary::by_count;
use crate::plot::{BarChart, bar_chart};

/// At most this many bars in a histogram of frame counts.
const VISIBILITY_BINS: u64 = 20;

/// Bars of a histogram in bins of equal width over `0..=max` (labels `a-b`, or `a` for width 1).
fn binned(histogram: &Histogram) -> Vec<(String, f64)> {
    let max = histogram.keys().next_back().copied().unwrap_or(0);
    let width = (max / VISIBILITY_BINS + 1).max(1);
    let bins = max / width + 1;
    let mut counts = vec![0_u64; usize::try_from(bins).unwrap_or(0)];
    for (value, n) in histogram {
        if let Some(slot) = usize::try_from(value / width)
            .ok()
            .and_then(|i| counts.get_mut(i))
        {
            *slot += n;
        }
    }
    counts
        .iter()
        .zip(0_u64..)
        .map(|(n, i)| {
            let label = if width == 1 {
                (i * width).to_string()
            } else {
                format!("{}-{}", i * width, i * width + width - 1)
            };
            (label, *n as f64)
        })
        .collect()
}

/// Writes every plot; returns the files written (PNG and SVG of each).
pub(super) fn write_plots(stats: &DatasetStats, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let total = &stats.total;
    let mut written = Vec::new();
    let bars = |map: &std::collections::BTreeMap<String, u64>| -> Vec<(String, f64)> {
        by_count(map)
            .into_iter()
            .map(|(name, n)| (name.to_owned(), n as f64))
            .collect()
    };
    written.extend(bar_chart(
        &BarChart {
            title: &format!(
                "Objects per Visual Genome class ({} objects)",
                total.objects_per_class.values().sum::<u64>()
            ),
            x_label: "class",
            y_label: "objects",
            bars: &bars(&total.objects_per_class),
            log_y: false,
        },
        &dir.join("classes"),
    )?);
    written.extend(bar_chart(
        &BarChart {
            title: &format!(
                "Relationships per predicate ({} relationships)",
                total.relationships
            ),
            x_label: "predicate",
            y_label: "relationships (log scale)",
            bars: &bars(&total.relationships_per_predicate),
            log_y: true,
        },
        &dir.join("predicates"),
    )?);
    let per_scene = |value: &dyn Fn(&schema::dataset_stats::GroupStats) -> u64| {
        stats
            .scenes
            .iter()
            .map(|s| (s.name.clone(), value(&s.stats) as f64))
            .collect::<Vec<_>>()
    };
    written.extend(bar_chart(
        &BarChart {
            title: "Relationships per scene",
            x_label: "scene",
            y_label: "relationships",
            bars: &per_scene(&|s| s.relationships),
            log_y: false,
        },
        &dir.join("scene_relationships"),
    )?);
    written.extend(bar_chart(
        &BarChart {
            title: "Objects per scene (with a Visual Genome class)",
            x_label: "scene",
            y_label: "objects",
            bars: &per_scene(&|s| s.objects_per_class.values().sum()),
            log_y: false,
        },
        &dir.join("scene_objects"),
    )?);
    if let Some(seq) = &total.sequences {
        written.extend(bar_chart(
            &BarChart {
                title: "Frames that box each annotated object",
                x_label: "frames",
                y_label: "objects",
                bars: &binned(&seq.frames_per_object),
                log_y: false,
            },
            &dir.join("object_visibility"),
        )?);
        written.extend(bar_chart(
            &BarChart {
                title: "Frames that box both objects of each relationship",
                x_label: "frames",
                y_label: "relationships",
                bars: &binned(&seq.frames_per_relationship),
                log_y: false,
            },
            &dir.join("relationship_visibility"),
        )?);
        written.extend(bar_chart(
            &BarChart {
                title: "Boxes per frame",
                x_label: "boxes",
                y_label: "frames",
                bars: &binned(&seq.boxes_per_frame),
                log_y: false,
            },
            &dir.join("boxes_per_frame"),
        )?);
        let areas: Vec<(String, f64)> = seq
            .box_area_log2
            .iter()
            .map(|(k, n)| (format!("2^{k}"), *n as f64))
            .collect();
        written.extend(bar_chart(
            &BarChart {
                title: "Box areas (w * h, pixels, powers of two)",
                x_label: "area from",
                y_label: "boxes",
                bars: &areas,
                log_y: false,
            },
            &dir.join("box_areas"),
        )?);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_every_value() {
        // 0..=45 in bins of width 3 (45 / 20 + 1): 16 bins; 0 and 2 share the first.
        let h: Histogram = [(0, 2), (2, 1), (3, 4), (45, 1)].into_iter().collect();
        let bars = binned(&h);
        assert_eq!(bars.len(), 16);
        assert_eq!(bars[0], ("0-2".to_owned(), 3.0));
        assert_eq!(bars[1], ("3-5".to_owned(), 4.0));
        assert_eq!(bars[15], ("45-47".to_owned(), 1.0));
        // Small values: one bar per value.
        let h: Histogram = [(1, 1), (3, 2)].into_iter().collect();
        let labels: Vec<String> = binned(&h).into_iter().map(|b| b.0).collect();
        assert_eq!(labels, ["0", "1", "2", "3"]);
    }
}
