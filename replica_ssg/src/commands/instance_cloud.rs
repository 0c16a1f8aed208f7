//! `replica-ssg instance-cloud`: writes a scene's evaluation point cloud
//! `data/<scene>/labels.instances.annotated.v2.ply` from its `habitat/mesh_semantic.ply`, as the
//! published `extract_instance_ply.py`: one point per mesh face at the face's centroid (the mean
//! of its corners), a colour per instance id and the face's `objectId`, in an ascii PLY with
//! properties `x y z` (float), `red green blue` (uchar), `objectId` (ushort), numbers as numpy /
//! plyfile print them (`%.18g` of the float widened to double).

use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use renderer::mesh::ReplicaQuadMesh;

/// File name of the evaluation cloud inside `data/<scene>/`.
pub const INSTANCE_CLOUD_FILE_NAME: &str = "labels.instances.annotated.v2.ply";

/// Arguments of `replica-ssg instance-cloud`.
#[derive(Debug, clap::Args)]
pub struct InstanceCloudArgs {
    /// Dataset root (with `data/<scene>/habitat/mesh_semantic.ply`).
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
    /// The scene (a folder of `data/`).
    #[arg(long)]
    pub scene: String,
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

/// The ascii PLY header of a cloud of `points` points.
#[must_use]
pub fn instance_cloud_header(points: usize) -> String {
    format!(
        "ply\nformat ascii 1.0\nelement vertex {points}\nproperty float x\nproperty float y\n\
         property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
         property ushort objectId\nend_header\n"
    )
}

/// Writes `points` (position, instance id) as the ascii evaluation cloud at `path`, through a
/// temporary file in the same folder.
///
/// # Errors
/// The file cannot be written.
pub fn write_cloud_ply(path: &Path, points: &[([f32; 3], u16)]) -> anyhow::Result<()> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let write_error = || format!("cannot write {}", path.display());
    let temp = tempfile::NamedTempFile::new_in(dir).with_context(write_error)?;
    let mut writer = BufWriter::new(temp);
    writer
        .write_all(instance_cloud_header(points.len()).as_bytes())
        .with_context(write_error)?;
    for (position, id) in points {
        let [r, g, b] = instance_color(*id);
        let [x, y, z] = position.map(|value| schema::io::c_format_g(f64::from(value), 18));
        writeln!(writer, "{x} {y} {z} {r} {g} {b} {id}").with_context(write_error)?;
    }
    writer.flush().with_context(write_error)?;
    let temp = writer
        .into_inner()
        .map_err(|error| error.into_error())
        .with_context(write_error)?;
    temp.persist(path)
        .map_err(|error| error.error)
        .with_context(write_error)?;
    Ok(())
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
    let centroids = mesh.quad_centroids();
    let points: Vec<([f32; 3], u16)> = centroids
        .iter()
        .zip(&mesh.quad_object_ids)
        .map(|(centroid, &id)| (centroid.to_array(), id))
        .collect();
    let mut seen = vec![false; usize::from(u16::MAX) + 1];
    let mut instances = 0;
    for &(_, id) in &points {
        let slot = &mut seen[usize::from(id)];
        instances += usize::from(!*slot);
        *slot = true;
    }
    let path = scene_dir.join(INSTANCE_CLOUD_FILE_NAME);
    write_cloud_ply(&path, &points)?;
    Ok(InstanceCloudSummary {
        path,
        points: points.len(),
        instances,
    })
}

/// Runs the command.
///
/// # Errors
/// See [`write_instance_cloud`].
pub fn run(args: &InstanceCloudArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let summary = write_instance_cloud(&args.dataset, &args.scene)?;
    println!(
        "instance-cloud: wrote {} ({} points, {} instances) in {:.2} s",
        summary.path.display(),
        summary.points,
        summary.instances,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
