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
pub mod write;

use std::path::{Path, PathBuf};

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;

pub use geometry::QuadMesh;
pub use layout::{Layout, SynthObject};
pub use relations::SynthRelationship;
pub use write::{WrittenFiles, published_mapping};

use schema::mapping::ClassMapping;
use schema::splits::Split;

use crate::config::SplitArg;

/// How finely the scene is tessellated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// A few thousand quads (cells of 0.2 m): quick to render on a CPU driver.
    Small,
    /// At least 1,000,000 quads, like a real Replica scene (for benchmarks).
    Replica,
}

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
    #[arg(long, default_value_t = crate::commands::rscan::synth::DEFAULT_FRAMES)]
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
            frames: crate::commands::rscan::synth::DEFAULT_FRAMES,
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

/// Errors of scene generation and writing.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A file or folder could not be written or read.
    #[error("cannot write or read {path:?}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// A JSON file could not be read or written.
    #[error(transparent)]
    Schema(#[from] schema::error::SchemaError),
    /// A mesh could not be written.
    #[error(transparent)]
    Mesh(#[from] renderer::mesh::MeshError),
    /// The mapping in use lacks something synth needs.
    #[error("{message} in {path:?}")]
    Mapping {
        /// What is wrong.
        message: String,
        /// The mapping file.
        path: PathBuf,
    },
    /// An existing annotation file has an unexpected shape.
    #[error("at {place}: {message} in {path:?}")]
    Existing {
        /// JSON path.
        place: String,
        /// What was expected.
        message: String,
        /// The file.
        path: PathBuf,
    },
    /// The scene name breaks the scene name rule ([`schema::layout::check_scene_name`]), so
    /// the split files and every reader would refuse it.
    #[error("--scene {name:?}: expected a valid scene name ({rule})")]
    SceneName {
        /// The name given.
        name: String,
        /// The rule it breaks.
        rule: String,
    },
}

/// A generated scene, in memory.
#[derive(Clone, Debug)]
pub struct SynthScene {
    /// Scene name (folder name under `data/`).
    pub name: String,
    /// The seed it was generated from.
    pub seed: u64,
    /// The room and its objects (ids `1..=K` in order).
    pub layout: Layout,
    /// The tessellated quad mesh (both `mesh.ply` and `mesh_semantic.ply` hold this geometry).
    pub mesh: QuadMesh,
    /// Relationships (with the annotator's inverses), true of the geometry.
    pub relationships: Vec<SynthRelationship>,
    /// Camera keyframes, habitat world frame.
    pub keyframes: Vec<schema::Keyframe>,
    /// PTex sub-meshes: face indices of each `sorted_faces.bin` block.
    pub ptex_blocks: Vec<Vec<u32>>,
    /// `splitSize` of `textures/parameters.json`, metres.
    pub split_size_m: f64,
    /// `tileSize` of `textures/parameters.json`, texels per quad edge.
    pub tile_size: u32,
    /// Tessellation cell size used, metres.
    pub cell_m: f64,
}

/// Cell size of the small scale, metres.
const SMALL_CELL_M: f64 = 0.2;
/// Face count the replica scale reaches at least.
pub const REPLICA_MIN_FACES: u64 = 1_000_000;

fn cell_size(layout: &Layout, scale: Scale) -> f64 {
    match scale {
        Scale::Small => SMALL_CELL_M,
        Scale::Replica => {
            let mut cell = 0.05;
            while geometry::count_quads(layout, cell) < REPLICA_MIN_FACES {
                cell *= 0.95;
            }
            cell
        }
    }
}

/// Generates a scene in memory with the published mapping (see [`generate_with_mapping`]).
#[must_use]
pub fn generate(name: &str, seed: u64, scale: Scale) -> SynthScene {
    generate_with_mapping(name, seed, scale, &published_mapping())
}

/// Generates a scene in memory: layout from `seed`, tessellation at `scale`, relationships
/// between objects whose class `mapping` maps to Visual Genome, keyframes, PTex blocks.
#[must_use]
pub fn generate_with_mapping(
    name: &str,
    seed: u64,
    scale: Scale,
    mapping: &ClassMapping,
) -> SynthScene {
    let annotatable = |class: &str| mapping.vg_class_of(class).is_some();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let layout = layout::generate_layout(&mut rng);
    let cell_m = cell_size(&layout, scale);
    let mesh = geometry::tessellate(&layout, cell_m);
    let relationships = relations::derive_relationships(&layout, annotatable);
    let targets: Vec<path::Target> = layout
        .objects
        .iter()
        .map(|o| path::Target::from_box(o.id, &o.oriented_box(), annotatable(o.class_name)))
        .collect();
    let keyframes = path::plan_keyframes(&layout, &targets, &mut rng);
    let split_size_m = ptex::choose_split_size(&mesh);
    let ptex_blocks = ptex::split_faces(&mesh, split_size_m);
    let tile_size = match scale {
        Scale::Small => 8,
        Scale::Replica => 4,
    };
    SynthScene {
        name: name.to_owned(),
        seed,
        layout,
        mesh,
        relationships,
        keyframes,
        ptex_blocks,
        split_size_m,
        tile_size,
        cell_m,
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
