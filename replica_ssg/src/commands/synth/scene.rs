//! A generated scene in memory ([`SynthScene`]), how it is generated ([`generate`]) and what
//! can go wrong generating and writing it ([`SynthError`]). Used by `synth` and by `synth
//! --format 3rscan` (`rscan::synth`), which writes the same room as a 3RScan scan.

use std::path::{Path, PathBuf};

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use schema::mapping::ClassMapping;

use super::geometry::{self, QuadMesh};
use super::layout::Layout;
use super::relations::{self, SynthRelationship};
use super::{path, ptex, room};

/// How finely the scene is tessellated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// A few thousand quads (cells of 0.2 m): quick to render on a CPU driver.
    Small,
    /// At least 1,000,000 quads, like a real Replica scene (for benchmarks).
    Replica,
}
/// The published `replica_to_visual_genome.json`, byte for byte.
pub const PUBLISHED_MAPPING: &str = include_str!("../../../data/replica_to_visual_genome.json");

/// The published mapping, parsed.
///
/// # Panics
/// Never: the embedded file is the published one (parsed by the tests).
#[must_use]
pub fn published_mapping() -> ClassMapping {
    ClassMapping::from_json_str(PUBLISHED_MAPPING, Path::new(ClassMapping::FILE_NAME))
        .expect("the embedded published mapping parses")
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
    let layout = room::generate_layout(&mut rng);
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
