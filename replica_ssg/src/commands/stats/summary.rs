//! The readable summary `replica-ssg stats` prints.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use schema::dataset_stats::{DatasetStats, GroupStats, Histogram};

/// Entries of a count map, largest first (ties by name).
pub(super) fn by_count(map: &BTreeMap<String, u64>) -> Vec<(&str, u64)> {
    let mut entries: Vec<(&str, u64)> = map.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    entries.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(b.0)));
    entries
}

/// Mean and maximum of a histogram's values (0 for an empty one).
pub(super) fn mean_max(histogram: &Histogram) -> (f64, u64) {
    let items: u64 = histogram.values().sum();
    let total: u64 = histogram.iter().map(|(value, n)| value * n).sum();
    let max = histogram.keys().next_back().copied().unwrap_or(0);
    if items == 0 {
        (0.0, max)
    } else {
        (total as f64 / items as f64, max)
    }
}

fn percent(part: u64, whole: u64) -> f64 {
    if whole == 0 {
        0.0
    } else {
        100.0 * part as f64 / whole as f64
    }
}

fn row(out: &mut String, name: &str, s: &GroupStats) {
    let mapped: u64 = s.objects_per_class.values().sum();
    let _ = write!(
        out,
        "{name:<24} {:>6} {:>8} {:>7} {:>6} {:>9} {:>10}",
        s.scenes, s.objects, mapped, s.relationships, s.objects_in_relationships, s.pairs_both_ways
    );
    if let Some(seq) = &s.sequences {
        let _ = write!(out, " {:>8} {:>9}", seq.frames, seq.boxes);
    }
    out.push('\n');
}

/// The summary text.
#[must_use]
pub fn summary(stats: &DatasetStats, dataset: &Path) -> String {
    let mut out = String::new();
    let total = &stats.total;
    let _ = writeln!(
        out,
        "Statistics of {} (splits: {})\n",
        dataset.display(),
        stats.selection
    );
    let with_sequences = total.sequences.is_some();
    let _ = write!(
        out,
        "{:<24} {:>6} {:>8} {:>7} {:>6} {:>9} {:>10}",
        "", "scenes", "objects", "mapped", "rels", "in rels", "both ways"
    );
    if with_sequences {
        let _ = write!(out, " {:>8} {:>9}", "frames", "boxes");
    }
    out.push('\n');
    for split in &stats.splits {
        row(&mut out, &split.name, &split.stats);
    }
    row(&mut out, "total", total);

    let _ = writeln!(
        out,
        "\nRelationships per predicate ({} in all):",
        total.relationships
    );
    for (name, count) in by_count(&total.relationships_per_predicate) {
        let _ = writeln!(
            out,
            "  {name:<16} {count:>6}  {:>5.1}%",
            percent(count, total.relationships)
        );
    }
    let mapped: u64 = total.objects_per_class.values().sum();
    let classes = by_count(&total.objects_per_class);
    let _ = writeln!(
        out,
        "\nObjects per Visual Genome class ({mapped} objects in {} classes; top 20):",
        classes.len()
    );
    for (name, count) in classes.iter().take(20) {
        let _ = writeln!(out, "  {name:<16} {count:>6}");
    }
    let unmapped = by_count(&total.unmapped_objects_per_replica_class);
    let unmapped_total: u64 = unmapped.iter().map(|(_, c)| c).sum();
    let _ = writeln!(
        out,
        "\nObjects whose Replica class maps to no Visual Genome class: {unmapped_total} in {} \
         classes",
        unmapped.len()
    );
    let listed: Vec<String> = unmapped
        .iter()
        .take(15)
        .map(|(name, count)| format!("{name} {count}"))
        .collect();
    if !listed.is_empty() {
        let more = if unmapped.len() > 15 { ", ..." } else { "" };
        let _ = writeln!(out, "  {}{more}", listed.join(", "));
    }
    let (mean, max) = mean_max(&total.relationships_per_object);
    let _ = writeln!(
        out,
        "\nRelationships per object in a relationship: mean {mean:.2}, max {max}; \
         {} pairs annotated both ways",
        total.pairs_both_ways
    );
    if let Some(seq) = &total.sequences {
        let (boxes_mean, boxes_max) = mean_max(&seq.boxes_per_frame);
        let (object_mean, _) = mean_max(&seq.frames_per_object);
        let (rel_mean, _) = mean_max(&seq.frames_per_relationship);
        let unseen_objects = seq.frames_per_object.get(&0).copied().unwrap_or(0);
        let unseen_rels = seq.frames_per_relationship.get(&0).copied().unwrap_or(0);
        let _ = writeln!(
            out,
            "\nRendered sequences: {} scenes, {} frames, {} boxes (mean {boxes_mean:.1}, max \
             {boxes_max} per frame)\n  annotated objects are boxed in {object_mean:.1} frames \
             on average ({unseen_objects} never); relationships in {rel_mean:.1} ({unseen_rels} \
             never)",
            seq.scenes, seq.frames, seq.boxes
        );
    }
    let _ = writeln!(out, "\nPer scene:");
    for scene in &stats.scenes {
        row(
            &mut out,
            &format!("{} ({})", scene.name, scene.split),
            &scene.stats,
        );
    }
    out
}
