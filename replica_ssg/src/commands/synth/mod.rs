//! `replica-ssg synth`: generates a furnished room in Replica's exact file format (meshes, PTex
//! textures, `info_semantic.json`) with its ReplicaSSG annotations (objects, relationships true
//! of the geometry, a keyframe path that sees every annotated object from several sides).
//!
//! The same seed gives the same bytes. Programmatic use: [`generate`] builds a [`SynthScene`] in
//! memory, [`write()`] writes it into a dataset root; [`synthesize`] does both from a [`SynthConfig`].
//!
//! Class ids are Replica's: the 1-based position of the class name in Replica's 101-name class
//! list, which is the key order of the published mapping's `Replica2VisualGenome`
//! ([`layout::REPLICA_CLASSES`]; e.g. book = 13, chair = 20, table = 80, wall = 93).
//! Instance ids are dense, `1..=K` in [`Layout::objects`] order; 0 is void.
//!
//! The room (Replica frame, z up, floor surface at z = 0, about 5.4-6.2 x 3.6-4.2 x 2.5-2.8 m):
//! floor, ceiling, four walls, window, door, sofa with two cushions, table with three chairs
//! (two side by side), two cups, a bowl and a vase on the table, a pendant lamp above it, a
//! shelf with four books, a plant in a pot, a picture, a bin and a vent (picture, bin and vent,
//! like floor, ceiling and wall, map to `unknown`). Written files (`ROOT/data/NAME/`):
//! `mesh.ply`, `habitat/mesh_semantic.ply` (same geometry, class colours), `habitat/
//! info_semantic.json`, `habitat/sorted_faces.bin` (two Morton-chunk sub-meshes),
//! `textures/parameters.json` and `textures/<i>-color-ptex.hdr`; then `ROOT/ReplicaSSG/`
//! entries merged with what is there.

pub mod geometry;
pub mod layout;
pub mod path;
pub mod ptex;
pub mod relations;
pub mod room;
pub mod scene;
pub mod write;

use std::path::{Path, PathBuf};

pub use geometry::QuadMesh;
pub use layout::{Layout, SynthObject};
pub use relations::SynthRelationship;
pub use scene::{
    PUBLISHED_MAPPING, REPLICA_MIN_FACES, Scale, SynthError, SynthScene, generate,
    generate_with_mapping, published_mapping,
};
pub use write::WrittenFiles;

use schema::mapping::ClassMapping;
use schema::splits::Split;

use crate::commands::rscan::synth::{DEFAULT_FRAMES, RscanSynthConfig};
use crate::config::SplitArg;

/// `--scale`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ScaleArg {
    /// A few thousand quads (cells of 0.2 m): quick to render on a CPU driver.
    #[value(name = "small")]
    Small,
    /// At least 1,000,000 quads, like a real Replica scene (for benchmarks).
    #[value(name = "replica")]
    Replica,
}

impl From<ScaleArg> for Scale {
    fn from(scale: ScaleArg) -> Self {
        match scale {
            ScaleArg::Small => Self::Small,
            ScaleArg::Replica => Self::Replica,
        }
    }
}

/// Default of `--out`.
pub const DEFAULT_OUT: &str = "out";
/// Default of `--scene`.
pub const DEFAULT_SCENE: &str = "synth_0";
/// Default of `--seed`.
pub const DEFAULT_SEED: u64 = 0;

/// Arguments of `replica-ssg synth`.
#[derive(Clone, Debug, clap::Args)]
pub struct SynthArgs {
    /// Dataset root: the scene goes to `ROOT/data/NAME/`, its annotations to `ROOT/ReplicaSSG/`.
    #[arg(long, visible_alias = "dataset", default_value = DEFAULT_OUT)]
    pub out: PathBuf,
    /// Scene name.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: String,
    /// Random seed: the same seed gives the same bytes.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Tessellation: `small` (a few thousand quads) or `replica` (at least 1,000,000 quads).
    #[arg(long, value_enum, default_value_t = ScaleArg::Small)]
    pub scale: ScaleArg,
    /// Split file that lists the scene, unless a split already lists it.
    #[arg(long, value_enum, default_value_t = SplitArg::Test)]
    pub split: SplitArg,
    /// File format: `replica` (a Replica scene with ReplicaSSG annotations) or `3rscan` (a
    /// 3RScan scan with 3DSSG annotations; needs a GPU for its raw frames).
    #[arg(long, value_enum, default_value_t = SynthFormat::Replica)]
    pub format: SynthFormat,
    /// Frames of the sequence (`--format 3rscan` only).
    #[arg(long, default_value_t = DEFAULT_FRAMES)]
    pub frames: usize,
}

/// What `replica-ssg synth` generates and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SynthConfig {
    /// Dataset root: the scene goes to `ROOT/data/NAME/`, its annotations to `ROOT/ReplicaSSG/`.
    pub out: PathBuf,
    /// Scene name (a folder name).
    pub scene: String,
    /// Random seed: the same seed gives the same bytes.
    pub seed: u64,
    /// Tessellation.
    pub scale: Scale,
    /// Split file that lists the scene, unless a split already lists it.
    pub split: Split,
    /// File format.
    pub format: SynthFormat,
    /// Frames of the sequence (`SynthFormat::Rscan` only).
    pub frames: usize,
}

/// The file format `synth` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SynthFormat {
    /// Replica's scene folder and ReplicaSSG's annotations.
    #[value(name = "replica")]
    Replica,
    /// A 3RScan scan folder and 3DSSG's annotations (docs/3rscan.md).
    #[value(name = "3rscan")]
    Rscan,
}

impl SynthConfig {
    /// A small scene `scene` from `seed` into `out`, listed in the test split.
    #[must_use]
    pub fn new(out: impl Into<PathBuf>, scene: &str, seed: u64) -> Self {
        Self {
            out: out.into(),
            scene: scene.to_owned(),
            seed,
            scale: Scale::Small,
            split: Split::Test,
            format: SynthFormat::Replica,
            frames: DEFAULT_FRAMES,
        }
    }
}

impl From<SynthConfig> for RscanSynthConfig {
    fn from(args: SynthConfig) -> Self {
        Self {
            out: args.out,
            scan: args.scene,
            seed: args.seed,
            frames: args.frames,
            split: args.split,
        }
    }
}

impl TryFrom<SynthArgs> for SynthConfig {
    type Error = SynthError;

    fn try_from(args: SynthArgs) -> Result<Self, SynthError> {
        check_scene_name(&args.scene)?;
        Ok(Self {
            out: args.out,
            scene: args.scene,
            seed: args.seed,
            scale: args.scale.into(),
            split: args.split.into(),
            format: args.format,
            frames: args.frames,
        })
    }
}

fn check_scene_name(name: &str) -> Result<(), SynthError> {
    schema::layout::check_scene_name(name).map_err(|rule| SynthError::SceneName {
        name: name.to_owned(),
        rule,
    })
}

/// How long a temporary `.*.partial` file must have been left untouched before a run counts it
/// as the orphan of an interrupted run and removes it.
pub const STALE_PARTIAL_AGE: std::time::Duration = std::time::Duration::from_mins(1);

/// Removes the temporary files an interrupted `synth` left in the folders it writes (the scene
/// folder, `habitat/`, `textures/` and `ReplicaSSG/`).
fn remove_stale_partials(root: &Path, scene: &str) {
    let layout = schema::DatasetLayout::new(root);
    let removed: usize = [
        layout.scene_dir(scene),
        layout.habitat_dir(scene),
        layout.textures_dir(scene),
        layout.annotations_dir().to_path_buf(),
    ]
    .iter()
    .map(|dir| schema::io::remove_stale_partials_in(dir, STALE_PARTIAL_AGE))
    .sum();
    if removed > 0 {
        tracing::info!("removed {removed} temporary files left by an interrupted run");
    }
}

/// Writes a generated scene into the dataset root `root` (scene folder and annotations).
///
/// # Errors
/// [`SynthError`] naming the file that could not be written.
pub fn write(root: &Path, scene: &SynthScene, split: Split) -> Result<WrittenFiles, SynthError> {
    check_scene_name(&scene.name)?;
    remove_stale_partials(root, &scene.name);
    // Existing annotation files are read first: a malformed one leaves the root untouched.
    let existing = write::ExistingAnnotations::read(root)?;
    let mut files = WrittenFiles::default();
    write::write_scene_folder(root, scene, &mut files)?;
    write::merge_annotations(existing, scene, split, &mut files)?;
    Ok(files)
}

/// Generates and writes the scene `args` describe; returns the scene and the files written.
///
/// # Errors
/// [`SynthError`] naming the file that could not be written or read.
pub fn synthesize(args: &SynthConfig) -> Result<(SynthScene, WrittenFiles), SynthError> {
    check_scene_name(&args.scene)?;
    let mapping_path = args
        .out
        .join("ReplicaSSG")
        .join("replica_to_visual_genome.json");
    let mapping = if mapping_path.exists() {
        ClassMapping::read(&mapping_path)?
    } else {
        published_mapping()
    };
    let scene = generate_with_mapping(&args.scene, args.seed, args.scale, &mapping);
    let files = write(&args.out, &scene, args.split)?;
    Ok((scene, files))
}

/// Runs the command: generates, writes and logs what was written.
///
/// # Errors
/// Any failure of [`synthesize`], with the scene named.
pub fn run(args: &SynthConfig) -> anyhow::Result<()> {
    use anyhow::Context as _;
    if args.format == SynthFormat::Rscan {
        return crate::commands::rscan::synth::run(&args.clone().into());
    }
    let (scene, files) = synthesize(args)
        .with_context(|| format!("synthesize scene {:?} into {:?}", args.scene, args.out))?;
    let total_bytes: u64 = files
        .paths
        .iter()
        .filter_map(|p| std::fs::metadata(p).ok())
        .map(|m| m.len())
        .sum();
    tracing::info!(
        scene = %scene.name,
        seed = scene.seed,
        objects = scene.layout.objects.len(),
        relationships = scene.relationships.len(),
        keyframes = scene.keyframes.len(),
        vertices = scene.mesh.positions.len(),
        faces = scene.mesh.quads.len(),
        sub_meshes = scene.ptex_blocks.len(),
        bytes = total_bytes,
        "wrote {}",
        args.out.join("data").join(&scene.name).display()
    );
    Ok(())
}
