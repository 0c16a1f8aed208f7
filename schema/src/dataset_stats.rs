//! Statistics of a dataset (`replica-ssg stats`): the JSON document `--json` prints and
//! `stats.json` holds, and the long-format `stats.csv`. `docs/dataset-stats.md` defines every
//! count.
//!
//! Histograms are sparse maps from a value to how many items have it (`{"3": 5}`: five objects
//! take part in three relationships); box areas are binned by powers of two (key `k`: areas in
//! `[2^k, 2^(k+1))` pixels). The CSV has one row per number:
//! `scope,name,statistic,key,value` with `scope` one of `total`, `split`, `scene`; `name` the
//! split or scene (empty for `total`); `key` the class, predicate or histogram bin (empty for a
//! plain count). Fields holding a comma, a quote or a newline are quoted as in RFC 4180.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Result, SchemaError};

/// The value of the `format` field.
pub const FORMAT: &str = "replica-ssg-dataset-stats";

/// The version written.
pub const VERSION: u32 = 1;

/// A sparse histogram: value to number of items.
pub type Histogram = BTreeMap<u64, u64>;

/// Counts from the rendered sequences of a group of scenes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SequenceStats {
    /// Scenes with a `sequence/_info.txt`.
    pub scenes: u64,
    /// Frames with a `bb.txt`.
    pub frames: u64,
    /// Boxes kept by the 2D scene graph rule (a Visual Genome class, `w * h >= 1`).
    pub boxes: u64,
    /// Frames by the number of boxes they have.
    pub boxes_per_frame: Histogram,
    /// Annotated objects (objects in a relationship) by the number of frames that box them.
    pub frames_per_object: Histogram,
    /// Relationships by the number of frames that box both their objects.
    pub frames_per_relationship: Histogram,
    /// Boxes by `floor(log2(w * h))`.
    pub box_area_log2: Histogram,
}

/// Counts of a group of scenes (one scene, a split, or all selected scenes).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GroupStats {
    /// Scenes in the group.
    pub scenes: u64,
    /// Objects: instance ids of `objects.json` with a Replica class (not `unknown`).
    pub objects: u64,
    /// Objects per Visual Genome class they map to.
    pub objects_per_class: BTreeMap<String, u64>,
    /// Objects whose Replica class maps to no Visual Genome class, per Replica class.
    pub unmapped_objects_per_replica_class: BTreeMap<String, u64>,
    /// Relationships of `relationships.json`.
    pub relationships: u64,
    /// Relationships per predicate name.
    pub relationships_per_predicate: BTreeMap<String, u64>,
    /// Distinct objects that are the subject or object of a relationship.
    pub objects_in_relationships: u64,
    /// Objects in relationships by the number of relationships they take part in.
    pub relationships_per_object: Histogram,
    /// Unordered pairs `{a, b}` with relationships both `a -> b` and `b -> a`.
    pub pairs_both_ways: u64,
    /// Counts from rendered sequences, when any scene of the group has one.
    pub sequences: Option<SequenceStats>,
}

/// One named group.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedStats {
    /// The split or scene name.
    pub name: String,
    /// For a scene: its split (`test`, `val` or `train`); for a split: the same as `name`.
    pub split: String,
    /// Its counts.
    pub stats: GroupStats,
}

/// The whole statistics document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetStats {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The splits selected (`test`, `val` or `all`).
    pub selection: String,
    /// Every selected scene together.
    pub total: GroupStats,
    /// Per split, in the order train, val, test (splits without scenes left out).
    pub splits: Vec<NamedStats>,
    /// Per scene, in split order then split-file order.
    pub scenes: Vec<NamedStats>,
}

fn add_maps<K: Ord + Clone>(into: &mut BTreeMap<K, u64>, from: &BTreeMap<K, u64>) {
    for (key, value) in from {
        *into.entry(key.clone()).or_default() += value;
    }
}

impl SequenceStats {
    /// Adds another group's counts.
    pub fn add(&mut self, other: &Self) {
        self.scenes += other.scenes;
        self.frames += other.frames;
        self.boxes += other.boxes;
        add_maps(&mut self.boxes_per_frame, &other.boxes_per_frame);
        add_maps(&mut self.frames_per_object, &other.frames_per_object);
        add_maps(
            &mut self.frames_per_relationship,
            &other.frames_per_relationship,
        );
        add_maps(&mut self.box_area_log2, &other.box_area_log2);
    }
}

impl GroupStats {
    /// Adds another group's counts (scenes are disjoint, so every count adds up).
    pub fn add(&mut self, other: &Self) {
        self.scenes += other.scenes;
        self.objects += other.objects;
        add_maps(&mut self.objects_per_class, &other.objects_per_class);
        add_maps(
            &mut self.unmapped_objects_per_replica_class,
            &other.unmapped_objects_per_replica_class,
        );
        self.relationships += other.relationships;
        add_maps(
            &mut self.relationships_per_predicate,
            &other.relationships_per_predicate,
        );
        self.objects_in_relationships += other.objects_in_relationships;
        add_maps(
            &mut self.relationships_per_object,
            &other.relationships_per_object,
        );
        self.pairs_both_ways += other.pairs_both_ways;
        if let Some(theirs) = &other.sequences {
            self.sequences
                .get_or_insert_with(Default::default)
                .add(theirs);
        }
    }

    /// Every number as `(statistic, key, value)` rows, in a fixed order (the CSV rows).
    #[must_use]
    pub fn rows(&self) -> Vec<(&'static str, String, u64)> {
        let mut rows = vec![
            ("scenes", String::new(), self.scenes),
            ("objects", String::new(), self.objects),
        ];
        let map = |rows: &mut Vec<(&'static str, String, u64)>,
                   name: &'static str,
                   m: &BTreeMap<String, u64>| {
            rows.extend(m.iter().map(|(k, v)| (name, k.clone(), *v)));
        };
        let hist =
            |rows: &mut Vec<(&'static str, String, u64)>, name: &'static str, h: &Histogram| {
                rows.extend(h.iter().map(|(k, v)| (name, k.to_string(), *v)));
            };
        map(&mut rows, "objects_per_class", &self.objects_per_class);
        map(
            &mut rows,
            "unmapped_objects_per_replica_class",
            &self.unmapped_objects_per_replica_class,
        );
        rows.push(("relationships", String::new(), self.relationships));
        map(
            &mut rows,
            "relationships_per_predicate",
            &self.relationships_per_predicate,
        );
        rows.push((
            "objects_in_relationships",
            String::new(),
            self.objects_in_relationships,
        ));
        hist(
            &mut rows,
            "relationships_per_object",
            &self.relationships_per_object,
        );
        rows.push(("pairs_both_ways", String::new(), self.pairs_both_ways));
        if let Some(s) = &self.sequences {
            rows.push(("sequence_scenes", String::new(), s.scenes));
            rows.push(("frames", String::new(), s.frames));
            rows.push(("boxes", String::new(), s.boxes));
            hist(&mut rows, "boxes_per_frame", &s.boxes_per_frame);
            hist(&mut rows, "frames_per_object", &s.frames_per_object);
            hist(
                &mut rows,
                "frames_per_relationship",
                &s.frames_per_relationship,
            );
            hist(&mut rows, "box_area_log2", &s.box_area_log2);
        }
        rows
    }
}

/// One row of `stats.csv`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StatsCsvRow {
    /// `total`, `split` or `scene`.
    pub scope: String,
    /// Split or scene name, empty for `total`.
    pub name: String,
    /// The statistic (a field name of [`GroupStats`] or [`SequenceStats`]).
    pub statistic: String,
    /// Class, predicate or histogram bin; empty for a plain count.
    pub key: String,
    /// The number.
    pub value: u64,
}

/// The CSV header line.
pub const CSV_HEADER: &str = "scope,name,statistic,key,value";

fn csv_field(out: &mut String, field: &str) {
    if field.contains([',', '"', '\n', '\r']) {
        out.push('"');
        out.push_str(&field.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(field);
    }
}

impl DatasetStats {
    /// Every row of the CSV: the total, then each split, then each scene.
    #[must_use]
    pub fn csv_rows(&self) -> Vec<StatsCsvRow> {
        let mut rows = Vec::new();
        let mut push = |scope: &str, name: &str, stats: &GroupStats| {
            for (statistic, key, value) in stats.rows() {
                rows.push(StatsCsvRow {
                    scope: scope.to_owned(),
                    name: name.to_owned(),
                    statistic: statistic.to_owned(),
                    key,
                    value,
                });
            }
        };
        push("total", "", &self.total);
        for split in &self.splits {
            push("split", &split.name, &split.stats);
        }
        for scene in &self.scenes {
            push("scene", &scene.name, &scene.stats);
        }
        rows
    }

    /// The CSV text (header, then [`Self::csv_rows`]; `\n` line ends).
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::from(CSV_HEADER);
        out.push('\n');
        for row in self.csv_rows() {
            csv_field(&mut out, &row.scope);
            out.push(',');
            csv_field(&mut out, &row.name);
            out.push(',');
            csv_field(&mut out, &row.statistic);
            out.push(',');
            csv_field(&mut out, &row.key);
            let _ = writeln!(out, ",{}", row.value);
        }
        out
    }

    /// The JSON text (pretty, final newline).
    #[must_use]
    pub fn to_json_string(&self) -> String {
        // Only integers, strings and maps with string or integer keys: cannot fail.
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        text
    }

    /// Writes `stats.json` atomically.
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write_json(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic(path, self.to_json_string().as_bytes())
    }

    /// Writes `stats.csv` atomically.
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic(path, self.to_csv().as_bytes())
    }
}

/// Splits one CSV record (RFC 4180 quoting) starting at `text`; returns the fields and the rest.
fn csv_record(text: &str) -> Option<(Vec<String>, &str)> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut chars = text.char_indices().peekable();
    let mut quoted = false;
    while let Some((i, c)) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek().map(|(_, c)| *c) == Some('"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, '\n') => {
                fields.push(field);
                return Some((fields, &text[i + 1..]));
            }
            (false, '\r') => {}
            (false, c) => field.push(c),
        }
    }
    if quoted {
        return None;
    }
    fields.push(field);
    Some((fields, ""))
}

/// Parses `stats.csv`; `path` names it in messages.
///
/// # Errors
/// [`SchemaError::TextLine`] naming the record for a wrong header, an unclosed quote, a record
/// without five fields or a value that is not a non-negative integer.
pub fn parse_stats_csv(text: &str, path: &Path) -> Result<Vec<StatsCsvRow>> {
    let error = |line: usize, expected: &str, found: &str| {
        SchemaError::text_line(line, expected, found, path)
    };
    let mut rest = text;
    let mut rows = Vec::new();
    let mut record = 0;
    while !rest.is_empty() {
        record += 1;
        let (fields, next) = csv_record(rest).ok_or_else(|| {
            let start: String = rest.chars().take(40).collect();
            error(record, "a closing quote", &start)
        })?;
        if record == 1 {
            if fields.join(",") != CSV_HEADER {
                return Err(error(record, CSV_HEADER, &fields.join(",")));
            }
        } else if !(fields.len() == 1 && fields[0].is_empty()) {
            let [scope, name, statistic, key, value]: [String; 5] =
                fields.clone().try_into().map_err(|_| {
                    error(
                        record,
                        "5 fields `scope,name,statistic,key,value`",
                        &fields.join(","),
                    )
                })?;
            let value = value
                .parse()
                .map_err(|_| error(record, "a non-negative integer value", &value))?;
            rows.push(StatsCsvRow {
                scope,
                name,
                statistic,
                key,
                value,
            });
        }
        rest = next;
    }
    Ok(rows)
}
