//! `replica-ssg export-graph`: a FROSS predictions file as graphviz DOT (class and predicate
//! labels, nodes filled with their class colour) or as node-link JSON (means, covariances,
//! votes), for other viewers. Formats: `schema::graph_export`, `docs/graph-export.md`.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use schema::graph_export::{self, NodeLinkFile};
use schema::predictions::Predictions;

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GraphFormat {
    /// graphviz DOT, one `digraph` per scene.
    #[value(name = "dot")]
    Dot,
    /// Node-link JSON (networkx's layout per scene).
    #[value(name = "json")]
    Json,
}

/// Arguments of `replica-ssg export-graph`.
#[derive(Clone, Debug, clap::Args)]
pub struct ExportGraphArgs {
    /// The predictions file written by `replica-ssg fross --out`.
    #[arg(long)]
    pub predictions: PathBuf,
    /// Output format.
    #[arg(long, value_enum)]
    pub format: GraphFormat,
    /// Only this scene (default: every scene of the file).
    #[arg(long)]
    pub scene: Option<String>,
    /// Output file (default: standard output).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The validated configuration of `export-graph`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExportGraphConfig {
    /// Predictions file.
    pub predictions: PathBuf,
    /// Output format.
    pub format: GraphFormat,
    /// Only this scene.
    pub scene: Option<String>,
    /// Output file; `None`: standard output.
    pub out: Option<PathBuf>,
}

impl From<ExportGraphArgs> for ExportGraphConfig {
    fn from(args: ExportGraphArgs) -> Self {
        Self {
            predictions: args.predictions,
            format: args.format,
            scene: args.scene,
            out: args.out,
        }
    }
}

/// The exported bytes.
///
/// # Errors
/// An unreadable or invalid predictions file (naming it and the place), a scene not in it.
pub fn export(config: &ExportGraphConfig) -> anyhow::Result<Vec<u8>> {
    let predictions = Predictions::read(&config.predictions)?;
    if let Some(scene) = &config.scene
        && !predictions.scenes.iter().any(|s| &s.scene == scene)
    {
        let available: Vec<&str> = predictions
            .scenes
            .iter()
            .map(|s| s.scene.as_str())
            .collect();
        anyhow::bail!(
            "scene {scene:?} is not in {} (it has: {})",
            config.predictions.display(),
            available.join(", ")
        );
    }
    let scene = config.scene.as_deref();
    Ok(match config.format {
        GraphFormat::Dot => {
            graph_export::to_dot(&predictions, scene, &renderer::overlay::class_color).into_bytes()
        }
        GraphFormat::Json => NodeLinkFile::from_predictions(&predictions, scene).to_json_bytes()?,
    })
}

/// Runs the command.
///
/// # Errors
/// As [`export`], or the output cannot be written.
pub fn run(config: &ExportGraphConfig) -> anyhow::Result<()> {
    let bytes = export(config)?;
    match &config.out {
        Some(path) => schema::io::write_atomic(path, &bytes)?,
        None => std::io::stdout()
            .write_all(&bytes)
            .context("writing to standard output")?,
    }
    Ok(())
}
