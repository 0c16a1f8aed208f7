//! `replica-ssg instance-cloud`: writes a scene's evaluation point cloud
//! `data/<scene>/labels.instances.annotated.v2.ply` from its `habitat/mesh_semantic.ply`, as the
//! published `extract_instance_ply.py`: one point per mesh face at the face's centroid (the mean
//! of its corners), a colour per instance id and the face's `objectId`, in an ascii PLY with
//! properties `x y z` (float), `red green blue` (uchar), `objectId` (ushort), numbers as numpy /
//! plyfile print them (`%.18g` of the float widened to double; `schema::instance_cloud` writes it).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use renderer::mesh::ReplicaQuadMesh;
use schema::instance_cloud::{InstanceCloud, InstancePoint};

use crate::config::ConfigError;

/// Arguments of `replica-ssg instance-cloud`.
#[derive(Debug, clap::Args)]
pub struct InstanceCloudArgs {
    /// Dataset root (with `data/<scene>/habitat/mesh_semantic.ply`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// The scene (a folder of `data/`).
    #[arg(long)]
    pub scene: String,
}

/// Which scene's evaluation cloud `replica-ssg instance-cloud` writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InstanceCloudConfig {
    /// Dataset root (with `data/<scene>/habitat/mesh_semantic.ply`).
    pub dataset: PathBuf,
    /// The scene (a folder of `data/`).
    pub scene: String,
}

impl TryFrom<InstanceCloudArgs> for InstanceCloudConfig {
    type Error = ConfigError;

    fn try_from(args: InstanceCloudArgs) -> Result<Self, ConfigError> {
        Ok(Self {
            dataset: args.dataset,
            scene: args.scene,
        })
    }
}

/// What [`write_instance_cloud`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InstanceCloudSummary {
    /// The file written.
    pub path: PathBuf,
    /// Points (= faces of the semantic mesh).
    pub points: usize,
    /// Distinct instance ids among them.
    pub instances: usize,
}

/// The colour of instance `id`: a fixed hash (SplitMix64 of the id), so that every run and every
/// scene gives an instance the same colour.
#[must_use]
pub fn instance_color(id: u16) -> [u8; 3] {
    let mut z = u64::from(id).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    let [r, g, b, ..] = z.to_le_bytes();
    [r, g, b]
}

/// The evaluation cloud of a semantic mesh: one point per quad at its centroid (the mean of its
/// four corners, summed in f64 and rounded to f32), coloured by [`instance_color`], in quad
/// order.
#[must_use]
pub fn cloud_of_mesh(mesh: &ReplicaQuadMesh) -> InstanceCloud {
    let points = mesh
        .quad_centroids()
        .into_iter()
        .zip(&mesh.quad_object_ids)
        .map(|(position, &object_id)| InstancePoint {
            position,
            color: instance_color(object_id),
            object_id,
        })
        .collect();
    InstanceCloud { points }
}

/// Writes `data/<scene>/labels.instances.annotated.v2.ply` from `data/<scene>/habitat/mesh_semantic.ply`.
///
/// # Errors
/// A missing or malformed semantic mesh (naming the file and the element at fault) or a write
/// failure.
pub fn write_instance_cloud(
    dataset_root: &Path,
    scene: &str,
) -> anyhow::Result<InstanceCloudSummary> {
    let scene_dir = dataset_root.join("data").join(scene);
    let mesh_path = scene_dir.join("habitat").join("mesh_semantic.ply");
    let mesh = ReplicaQuadMesh::read_ply(&mesh_path)
        .with_context(|| format!("instance cloud of scene {scene}"))?;
    let cloud = cloud_of_mesh(&mesh);
    let mut seen = vec![false; usize::from(u16::MAX) + 1];
    let mut instances = 0;
    for point in &cloud.points {
        let slot = &mut seen[usize::from(point.object_id)];
        instances += usize::from(!*slot);
        *slot = true;
    }
    let path = scene_dir.join(InstanceCloud::FILE_NAME);
    cloud.write(&path)?;
    Ok(InstanceCloudSummary {
        path,
        points: cloud.points.len(),
        instances,
    })
}

/// Runs the command.
///
/// # Errors
/// See [`write_instance_cloud`].
pub fn run(args: &InstanceCloudConfig) -> anyhow::Result<()> {
    let start = Instant::now();
    let summary = write_instance_cloud(&args.dataset, &args.scene)?;
    let mut out = crate::config::stdout();
    writeln!(
        out,
        "instance-cloud: wrote {} ({} points, {} instances) in {:.2} s",
        summary.path.display(),
        summary.points,
        summary.instances,
        start.elapsed().as_secs_f64()
    )?;
    out.flush()?;
    Ok(())
}
