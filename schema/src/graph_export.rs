//! Scene graphs for other viewers (`replica-ssg export-graph`): a node-link JSON file and
//! graphviz DOT, both built from a FROSS [`Predictions`] file. `docs/graph-export.md` documents
//! both formats.
//!
//! The node-link JSON is one object; each element of `scenes` is a graph in networkx's
//! node-link layout (`networkx.node_link_graph(scene, edges="links")` loads it):
//!
//! ```text
//! {
//!   "format": "replica-ssg-scene-graph", "version": 1,
//!   "split": "test", "object_classes": [...], "predicates": [...],
//!   "scenes": [{
//!     "directed": true, "multigraph": false,
//!     "graph": {"scene": "room_0", "frames": 3600},
//!     "nodes": [{"id": 4, "class": 27, "label": "chair", "mean": [x, y, z],
//!                "covariance": [[..], [..], [..]], "weight": 12.0, "detections": 40}],
//!     "links": [{"source": 4, "target": 7, "predicate": 30, "label": "on",
//!                "votes": {"near": 2, "on": 5}}]
//!   }]
//! }
//! ```
//!
//! `label` of a link is its top predicate (majority vote, ties to the higher index, as
//! [`PredictedEdge::top_predicate`]); `votes` lists the non-zero counts by predicate name in
//! predicate order. A DOT file holds one `digraph` per scene; nodes are `n<id>` with
//! `label="<class> <id>"`, edges carry `label="<top predicate>"` and `votes="name:count ..."`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::predictions::{PredictedEdge, Predictions, ScenePredictions};

/// The value of the node-link file's `format` field.
pub const NODE_LINK_FORMAT: &str = "replica-ssg-scene-graph";

/// The node-link format version written.
pub const NODE_LINK_VERSION: u32 = 1;

/// Errors reading or writing an exported graph.
#[derive(Debug, thiserror::Error)]
pub enum GraphExportError {
    /// The file could not be read or written.
    #[error("cannot read or write {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The node-link JSON is malformed.
    #[error(transparent)]
    Json(#[from] crate::error::JsonError),
    /// A DOT file does not parse.
    #[error("{path}: line {line}: expected {expected}, found {found}")]
    Dot {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What the parser expected.
        expected: String,
        /// What it found.
        found: String,
    },
    /// A value cannot be written (a non-finite number).
    #[error("{place}: expected finite numbers")]
    NotFinite {
        /// Where.
        place: String,
    },
}

/// Graph-level attributes of one scene (networkx's `graph` dictionary).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraphAttributes {
    /// Scene name.
    pub scene: String,
    /// Frames FROSS processed.
    pub frames: u64,
}

/// One node: a 3D Gaussian with its class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeLinkNode {
    /// Node id (stable within the scene, as in the predictions file).
    pub id: u64,
    /// Class index into `object_classes`.
    pub class: u32,
    /// Class name.
    pub label: String,
    /// Mean, metres, Replica world (z up).
    pub mean: [f64; 3],
    /// Covariance, row-major, square metres.
    pub covariance: [[f64; 3]; 3],
    /// Merge weight.
    pub weight: f64,
    /// Detections merged into the node.
    pub detections: u64,
}

/// One directed link with its predicate votes.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct NodeLinkLink {
    /// Subject node id.
    pub source: u64,
    /// Object node id.
    pub target: u64,
    /// Top predicate index into `predicates`.
    pub predicate: u32,
    /// Top predicate name.
    pub label: String,
    /// Non-zero votes by predicate name, in predicate order.
    pub votes: BTreeMap<String, u32>,
}

/// One scene's graph in networkx's node-link layout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeLinkGraph {
    /// Always true.
    pub directed: bool,
    /// Always false (one link per ordered pair).
    pub multigraph: bool,
    /// Scene attributes.
    pub graph: GraphAttributes,
    /// Nodes in slot order.
    pub nodes: Vec<NodeLinkNode>,
    /// Links by subject then object slot.
    pub links: Vec<NodeLinkLink>,
}

/// A whole node-link file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeLinkFile {
    /// Always [`NODE_LINK_FORMAT`].
    pub format: String,
    /// [`NODE_LINK_VERSION`].
    pub version: u32,
    /// The split of the predictions.
    pub split: String,
    /// Object class names.
    pub object_classes: Vec<String>,
    /// Predicate names.
    pub predicates: Vec<String>,
    /// One graph per scene.
    pub scenes: Vec<NodeLinkGraph>,
}

fn name_of(names: &[String], index: u32) -> String {
    names
        .get(index as usize)
        .cloned()
        .unwrap_or_else(|| format!("#{index}"))
}

fn scene_graph(
    scene: &ScenePredictions,
    classes: &[String],
    predicates: &[String],
) -> NodeLinkGraph {
    let nodes = scene
        .nodes
        .iter()
        .map(|node| NodeLinkNode {
            id: node.id,
            class: node.class,
            label: name_of(classes, node.class),
            mean: node.mean,
            covariance: node.covariance,
            weight: node.weight,
            detections: node.detections,
        })
        .collect();
    let links = scene
        .edges
        .iter()
        .filter_map(|edge| {
            let predicate = edge.top_predicate()?;
            Some(NodeLinkLink {
                source: edge.subject,
                target: edge.object,
                predicate,
                label: name_of(predicates, predicate),
                votes: votes(edge, predicates),
            })
        })
        .collect();
    NodeLinkGraph {
        directed: true,
        multigraph: false,
        graph: GraphAttributes {
            scene: scene.scene.clone(),
            frames: scene.frames,
        },
        nodes,
        links,
    }
}

fn votes(edge: &PredictedEdge, predicates: &[String]) -> BTreeMap<String, u32> {
    edge.counts
        .iter()
        .zip(0_u32..)
        .filter(|(count, _)| **count > 0)
        .map(|(count, index)| (name_of(predicates, index), *count))
        .collect()
}

/// The votes of an edge as `name:count` words in predicate order.
fn votes_text(edge: &PredictedEdge, predicates: &[String]) -> String {
    let mut text = String::new();
    for (count, index) in edge.counts.iter().zip(0_u32..) {
        if *count > 0 {
            if !text.is_empty() {
                text.push(' ');
            }
            let _ = write!(text, "{}:{count}", name_of(predicates, index));
        }
    }
    text
}

impl NodeLinkFile {
    /// The node-link graphs of the scenes of `predictions` (all when `scene` is `None`).
    #[must_use]
    pub fn from_predictions(predictions: &Predictions, scene: Option<&str>) -> Self {
        Self {
            format: NODE_LINK_FORMAT.to_owned(),
            version: NODE_LINK_VERSION,
            split: predictions.split.clone(),
            object_classes: predictions.object_classes.clone(),
            predicates: predictions.predicates.clone(),
            scenes: predictions
                .scenes
                .iter()
                .filter(|s| scene.is_none_or(|name| s.scene == name))
                .map(|s| scene_graph(s, &predictions.object_classes, &predictions.predicates))
                .collect(),
        }
    }

    /// The file's bytes: pretty JSON (two-space indent) with a final newline.
    ///
    /// # Errors
    /// [`GraphExportError::NotFinite`] for a non-finite mean or covariance.
    pub fn to_json_bytes(&self) -> Result<Vec<u8>, GraphExportError> {
        let mut bytes =
            serde_json::to_vec_pretty(self).map_err(|e| GraphExportError::NotFinite {
                place: format!("a node's mean or covariance ({e})"),
            })?;
        bytes.push(b'\n');
        Ok(bytes)
    }

    /// Parses a node-link file; `path` names it in messages.
    ///
    /// # Errors
    /// [`GraphExportError::Json`] with the line and column.
    pub fn from_json_slice(bytes: &[u8], path: &Path) -> Result<Self, GraphExportError> {
        serde_json::from_slice(bytes).map_err(|e| crate::error::JsonError::new(path, &e).into())
    }

    /// Reads a node-link file.
    ///
    /// # Errors
    /// [`GraphExportError`] naming the file.
    pub fn read(path: &Path) -> Result<Self, GraphExportError> {
        let bytes = std::fs::read(path).map_err(|source| GraphExportError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json_slice(&bytes, path)
    }
}

/// Quotes a DOT string: `"` and `\` are escaped with a backslash, newlines become `\n`.
fn dot_quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            _ => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The DOT text of the scenes of `predictions` (all when `scene` is `None`): one `digraph` per
/// scene. `fill` gives the fill colour (`#rrggbb`) of a node's class index.
#[must_use]
pub fn to_dot(
    predictions: &Predictions,
    scene: Option<&str>,
    fill: &dyn Fn(u32) -> [u8; 3],
) -> String {
    let classes = &predictions.object_classes;
    let predicates = &predictions.predicates;
    let mut out = String::new();
    for s in predictions
        .scenes
        .iter()
        .filter(|s| scene.is_none_or(|name| s.scene == name))
    {
        let _ = writeln!(out, "digraph {} {{", dot_quote(&s.scene));
        let _ = writeln!(
            out,
            "  graph [label={}, labelloc=t];",
            dot_quote(&format!("{} ({} frames)", s.scene, s.frames))
        );
        out.push_str("  node [shape=ellipse, style=filled, fontname=\"Helvetica\"];\n");
        out.push_str("  edge [fontname=\"Helvetica\", fontsize=10];\n");
        for node in &s.nodes {
            let [r, g, b] = fill(node.class);
            let class = name_of(classes, node.class);
            let _ = writeln!(
                out,
                "  n{} [label={}, class={}, fillcolor=\"#{r:02x}{g:02x}{b:02x}\"];",
                node.id,
                dot_quote(&format!("{class} {}", node.id)),
                dot_quote(&class),
            );
        }
        for edge in &s.edges {
            let Some(top) = edge.top_predicate() else {
                continue;
            };
            let _ = writeln!(
                out,
                "  n{} -> n{} [label={}, votes={}];",
                edge.subject,
                edge.object,
                dot_quote(&name_of(predicates, top)),
                dot_quote(&votes_text(edge, predicates)),
            );
        }
        out.push_str("}\n");
    }
    out
}

/// DOT attributes `name = value`, in order.
pub type DotAttributes = Vec<(String, String)>;

/// One graph of a DOT file as [`parse_dot`] reads it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DotGraph {
    /// `true` for `digraph`.
    pub directed: bool,
    /// The graph's name (empty when it has none).
    pub name: String,
    /// Graph attributes (`graph [..]` and `a = b` statements), in order.
    pub attributes: DotAttributes,
    /// Node statements: id and attributes, in order.
    pub nodes: Vec<(String, DotAttributes)>,
    /// Edges: subject id, object id and attributes, in order (a chain `a -> b -> c` gives two).
    pub edges: Vec<(String, String, DotAttributes)>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Token {
    Id(String),
    Punct(&'static str),
}

impl Token {
    fn describe(&self) -> String {
        match self {
            Self::Id(id) => format!("{id:?}"),
            Self::Punct(p) => format!("`{p}`"),
        }
    }
}

struct DotTokens<'a> {
    tokens: Vec<(Token, usize)>,
    next: usize,
    path: &'a Path,
}

fn tokenize<'a>(text: &str, path: &'a Path) -> Result<DotTokens<'a>, GraphExportError> {
    let error = |line: usize, expected: &str, found: String| GraphExportError::Dot {
        path: path.to_path_buf(),
        line,
        expected: expected.to_owned(),
        found,
    };
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut line = 1;
    let mut i = 0;
    while let Some(&c) = chars.get(i) {
        let next = chars.get(i + 1).copied();
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c == '#' || (c == '/' && next == Some('/')) {
            while chars.get(i).is_some_and(|&c| c != '\n') {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            i += 2;
            loop {
                match chars.get(i) {
                    None => return Err(error(line, "`*/`", "the end of the file".into())),
                    Some('*') if chars.get(i + 1) == Some(&'/') => {
                        i += 2;
                        break;
                    }
                    Some('\n') => line += 1,
                    Some(_) => {}
                }
                i += 1;
            }
        } else if c == '"' {
            let start_line = line;
            let mut value = String::new();
            i += 1;
            loop {
                match chars.get(i) {
                    None => {
                        return Err(error(
                            start_line,
                            "a closing `\"`",
                            "the end of the file".into(),
                        ));
                    }
                    Some('"') => {
                        i += 1;
                        break;
                    }
                    Some('\\') => {
                        match chars.get(i + 1) {
                            Some('"') => value.push('"'),
                            Some('\\') => value.push('\\'),
                            Some('n') => value.push('\n'),
                            Some('\n') => line += 1, // a line continuation
                            Some(&other) => {
                                value.push('\\');
                                value.push(other);
                            }
                            None => {}
                        }
                        i += 2;
                    }
                    Some(&other) => {
                        if other == '\n' {
                            line += 1;
                        }
                        value.push(other);
                        i += 1;
                    }
                }
            }
            tokens.push((Token::Id(value), start_line));
        } else if c == '-' && (next == Some('>') || next == Some('-')) {
            tokens.push((
                Token::Punct(if next == Some('>') { "->" } else { "--" }),
                line,
            ));
            i += 2;
        } else if let Some(p) = ["{", "}", "[", "]", "=", ";", ","]
            .into_iter()
            .find(|p| p.starts_with(c))
        {
            tokens.push((Token::Punct(p), line));
            i += 1;
        } else if c.is_alphanumeric() || c == '_' || c == '.' || c == '-' {
            let mut value = String::new();
            while let Some(&c) = chars.get(i) {
                if c.is_alphanumeric() || c == '_' || c == '.' || (c == '-' && value.is_empty()) {
                    value.push(c);
                    i += 1;
                } else {
                    break;
                }
            }
            tokens.push((Token::Id(value), line));
        } else {
            return Err(error(line, "a DOT token", format!("{c:?}")));
        }
    }
    Ok(DotTokens {
        tokens,
        next: 0,
        path,
    })
}

impl DotTokens<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.next).map(|(t, _)| t)
    }

    fn error(&self, expected: &str) -> GraphExportError {
        let (found, line) = match self.tokens.get(self.next) {
            Some((token, line)) => (token.describe(), *line),
            None => (
                "the end of the file".to_owned(),
                self.tokens.last().map_or(1, |(_, line)| *line),
            ),
        };
        GraphExportError::Dot {
            path: self.path.to_path_buf(),
            line,
            expected: expected.to_owned(),
            found,
        }
    }

    fn punct(&mut self, p: &'static str) -> Result<(), GraphExportError> {
        if self.peek() == Some(&Token::Punct(p)) {
            self.next += 1;
            Ok(())
        } else {
            Err(self.error(&format!("`{p}`")))
        }
    }

    fn eat(&mut self, p: &'static str) -> bool {
        let found = self.peek() == Some(&Token::Punct(p));
        if found {
            self.next += 1;
        }
        found
    }

    fn id(&mut self, expected: &str) -> Result<String, GraphExportError> {
        match self.peek() {
            Some(Token::Id(id)) => {
                let id = id.clone();
                self.next += 1;
                Ok(id)
            }
            _ => Err(self.error(expected)),
        }
    }

    /// `[a=b, c=d; ...]`, possibly several lists in a row; none gives an empty list.
    fn attributes(&mut self) -> Result<Vec<(String, String)>, GraphExportError> {
        let mut attributes = Vec::new();
        while self.eat("[") {
            while !self.eat("]") {
                let key = self.id("an attribute name or `]`")?;
                self.punct("=")?;
                let value = self.id("an attribute value")?;
                attributes.push((key, value));
                let _ = self.eat(",") || self.eat(";");
            }
        }
        Ok(attributes)
    }
}

/// Parses DOT text (`path` names it in messages): a sequence of `graph`/`digraph` blocks with
/// node statements, edge statements (chains included), `graph`/`node`/`edge` attribute
/// statements and `a = b` graph attributes. Subgraphs are not supported (an error).
///
/// # Errors
/// [`GraphExportError::Dot`] naming the line and what was expected.
pub fn parse_dot(text: &str, path: &Path) -> Result<Vec<DotGraph>, GraphExportError> {
    let mut tokens = tokenize(text, path)?;
    let mut graphs = Vec::new();
    while tokens.peek().is_some() {
        let mut graph = DotGraph::default();
        let mut keyword = tokens.id("`graph` or `digraph`")?;
        if keyword.eq_ignore_ascii_case("strict") {
            keyword = tokens.id("`graph` or `digraph`")?;
        }
        graph.directed = if keyword.eq_ignore_ascii_case("digraph") {
            true
        } else if keyword.eq_ignore_ascii_case("graph") {
            false
        } else {
            tokens.next -= 1;
            return Err(tokens.error("`graph` or `digraph`"));
        };
        if let Some(Token::Id(_)) = tokens.peek() {
            graph.name = tokens.id("a graph name")?;
        }
        tokens.punct("{")?;
        let edge_op = if graph.directed { "->" } else { "--" };
        while !tokens.eat("}") {
            let id = tokens.id("a statement or `}`")?;
            if id.eq_ignore_ascii_case("subgraph") {
                tokens.next -= 1;
                return Err(tokens.error("a node or edge statement (subgraphs are not supported)"));
            }
            let lower = id.to_ascii_lowercase();
            if matches!(lower.as_str(), "graph" | "node" | "edge")
                && tokens.peek() == Some(&Token::Punct("["))
            {
                let attributes = tokens.attributes()?;
                if lower == "graph" {
                    graph.attributes.extend(attributes);
                }
            } else if tokens.eat("=") {
                let value = tokens.id("an attribute value")?;
                graph.attributes.push((id, value));
            } else if tokens.peek() == Some(&Token::Punct(edge_op)) {
                let mut chain = vec![id];
                while tokens.eat(edge_op) {
                    chain.push(tokens.id("a node id")?);
                }
                let attributes = tokens.attributes()?;
                for pair in chain.windows(2) {
                    graph
                        .edges
                        .push((pair[0].clone(), pair[1].clone(), attributes.clone()));
                }
            } else {
                let attributes = tokens.attributes()?;
                graph.nodes.push((id, attributes));
            }
            let _ = tokens.eat(";");
        }
        graphs.push(graph);
    }
    Ok(graphs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_round_trips_through_the_parser() {
        let text = format!(
            "digraph {} {{ a [label={}]; a -> b -> c [label=x]; // comment\n /* block */ }}",
            dot_quote("room \"0\""),
            dot_quote("back\\slash\nline")
        );
        let graphs = parse_dot(&text, Path::new("t.dot")).expect("parses");
        assert_eq!(graphs.len(), 1);
        assert_eq!(graphs[0].name, "room \"0\"");
        assert_eq!(
            graphs[0].nodes,
            vec![(
                "a".to_owned(),
                vec![("label".to_owned(), "back\\slash\nline".to_owned())]
            )]
        );
        assert_eq!(graphs[0].edges.len(), 2);
        assert_eq!(graphs[0].edges[1].0, "b");
        assert_eq!(graphs[0].edges[1].1, "c");
    }

    #[test]
    fn parse_errors_name_the_line() {
        let error = parse_dot("digraph g {\n a -> ;\n}", Path::new("bad.dot"))
            .expect_err("missing node")
            .to_string();
        assert_eq!(
            error, "bad.dot: line 2: expected a node id, found `;`",
            "{error}"
        );
        let error = parse_dot("digraph g {\n a [label=\"x]\n}", Path::new("bad.dot"))
            .expect_err("open string")
            .to_string();
        assert!(
            error.contains("line 2") && error.contains("closing"),
            "{error}"
        );
    }
}
