//! `replica-ssg synth --format 3rscan`: the room of `synth` (same layout, same seed, same
//! relationships of the geometry) written as a 3RScan scan with its 3DSSG annotations
//! (docs/3rscan.md sections 1 to 3):
//!
//! - `ROOT/data/<scan>/mesh.refined.v2.obj` + `mesh.refined.mtl` + `mesh.refined_0.png` (one
//!   texture tile per quad), `labels.instances.annotated.v2.ply` (same vertices, the object's
//!   `ply_color`, `objectId`), `semseg.v2.json` (one group per object, its oriented box);
//! - `ROOT/data/<scan>/sequence/`: `_info.txt` with 3RScan's sizes (colour 960 x 540, depth
//!   224 x 172), `frame-XXXXXX.pose.txt` (camera-to-world, rolled 90 degrees about the optical
//!   axis like 3RScan's portrait captures), `.color.jpg` (960 x 540) and `.depth.pgm` (224 x 172,
//!   millimetres) rendered on the GPU;
//! - `ROOT/3DSSG/objects.json`, `ROOT/3DSSG_subset/relationships.json`, `classes.txt`,
//!   `relationships.txt`, `3dssg_to_scannet.json` (the published entries for the labels used),
//!   and the split files; existing entries of other scans are kept.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use glam::{DMat3, DVec3, Vec3};
use renderer::gpu::{CameraView, ColorSource, FrameRenderer, GpuContext, Outputs, SceneGpu};
use renderer::mesh::{CpuMesh, TexturedObj};
use renderer::trajectory::{TrajectoryOptions, sequence_poses};
use schema::mapping::PredicateIndex;
use schema::objects::InstanceId;
use schema::relationships::{Relationship, RelationshipsFile, ScanRelationships};
use schema::rscan::{
    LabelMesh, LabelVertex, RscanLayout, SCANNET_PREDICATES, SCANNET20_CLASSES, ScanNetMapping,
    SemsegFile, SemsegGroup, SsgObject, SsgObjectsFile, SsgScanObjects,
};
use schema::sequence::{DepthImage, SequenceInfo, pose_txt};
use schema::splits::{SceneList, Split};
use schema::{Intrinsics, Pose};

use crate::commands::render::encode::{encode_jpeg, frame_file_name};
use crate::commands::synth::layout::SynthObject;
use crate::commands::synth::{self, Scale, SynthScene, relations};

/// Default number of frames of a generated sequence.
pub const DEFAULT_FRAMES: usize = 24;
/// Most frames of a generated sequence.
pub const MAX_FRAMES: usize = 100_000;

/// 3RScan's colour camera (`m_calibrationColorIntrinsic` of its Structure-sensor scans).
pub const COLOR_INTRINSICS: Intrinsics = Intrinsics {
    width: 960,
    height: 540,
    fx: 877.5,
    fy: 877.5,
    cx: 479.75,
    cy: 269.75,
};

/// 3RScan's depth camera (`m_calibrationDepthIntrinsic`): smaller than the colour image.
pub const DEPTH_INTRINSICS: Intrinsics = Intrinsics {
    width: 224,
    height: 172,
    fx: 204.75,
    fy: 279.5,
    cx: 109.75,
    cy: 85.75,
};

/// 3DSSG's predicates (`relationships.txt`); a relationship's index is its line number from 0.
pub const SSG_PREDICATES: [&str; 27] = [
    "none",
    "supported by",
    "left",
    "right",
    "front",
    "behind",
    "close by",
    "inside",
    "bigger than",
    "smaller than",
    "higher than",
    "lower than",
    "same symmetry as",
    "same as",
    "attached to",
    "standing on",
    "lying on",
    "hanging on",
    "connected to",
    "leaning against",
    "part of",
    "belonging to",
    "build in",
    "standing in",
    "cover",
    "lying in",
    "hanging in",
];

/// The 3DSSG class of a synth (Replica) class, and its `3DSSG2NYUv2` entry as published in
/// FROSS's `3dssg_to_scannet.json`.
fn ssg_label(replica_class: &str) -> (&'static str, &'static str) {
    match replica_class {
        "floor" => ("floor", "floor"),
        "ceiling" => ("ceiling", "ceiling"),
        "wall" => ("wall", "wall"),
        "window" => ("window", "window"),
        "door" => ("door", "door"),
        "sofa" => ("sofa", "sofa"),
        "cushion" => ("cushion", "pillow"),
        "table" => ("table", "table"),
        "chair" => ("chair", "chair"),
        "cup" => ("cup", "otherprop"),
        "bowl" => ("bowl", "otherprop"),
        "vase" => ("vase", "otherprop"),
        "lamp" => ("lamp", "lamp"),
        "shelf" => ("shelf", "shelves"),
        "book" => ("book", "books"),
        "indoor-plant" => ("plant", "otherprop"),
        "pot" => ("pot", "otherprop"),
        "picture" => ("picture", "picture"),
        "bin" => ("trash can", "otherprop"),
        "vent" => ("radiator", "otherfurniture"),
        "backpack" => ("backpack", "otherprop"),
        "set-of-clothing" => ("clothes", "clothes"),
        _ => ("object", "otherprop"),
    }
}

/// What to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct RscanSynthConfig {
    /// Dataset root.
    pub out: PathBuf,
    /// Scan id (folder under `data/`).
    pub scan: String,
    /// Seed of the room (as `synth --seed`).
    pub seed: u64,
    /// Frames of the sequence.
    pub frames: usize,
    /// Split file that lists the scan (`3DSSG_subset/<split>_scans.txt`).
    pub split: Split,
}

/// What was generated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RscanSynthSummary {
    /// Objects of the scan.
    pub objects: usize,
    /// 3DSSG relationships.
    pub relationships: usize,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Frames of the sequence.
    pub frames: usize,
}

/// A distinct `ply_color` per object (never the renderer's background grey 13).
fn ply_colors(count: usize) -> Vec<[u8; 3]> {
    let mut used = BTreeSet::new();
    let mut colors = Vec::with_capacity(count);
    let mut state: u32 = 0x9E37_79B9;
    while colors.len() < count {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        let [r, g, b, _] = state.to_le_bytes();
        let color = [r | 0x20, g | 0x20, b | 0x20];
        if used.insert(color) {
            colors.push(color);
        }
    }
    colors
}

/// The object of one of `classes` whose box is nearest `object`'s (the surface it sits on or
/// in): smallest gap between the world boxes, then nearest centre, then first in the layout.
fn support_of(objects: &[SynthObject], object: &SynthObject, classes: &[&str]) -> Option<u16> {
    let bounds = object.world_bounds();
    let key = |other: &SynthObject| {
        let b = other.world_bounds();
        (bounds.gap(&b), bounds.center().distance(b.center()))
    };
    objects
        .iter()
        .filter(|o| o.id != object.id && classes.contains(&o.class_name))
        .map(|o| (key(o), o.id))
        .min_by(|(a, _), (b, _)| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal))
        .map(|(_, id)| id)
}

/// The 3DSSG relationships of the room: the geometric ones of `synth` in 3DSSG's vocabulary,
/// plus what the layout builds in: each window and door in the wall it is set in, the picture
/// hanging on its wall, the vent attached to the wall or ceiling it is in, the lamp hanging from
/// the ceiling (the wall or ceiling whose box is nearest the object's, [`support_of`]). Sorted,
/// without duplicates.
fn ssg_relationships(scene: &SynthScene) -> Vec<(u16, u16, &'static str)> {
    let objects = &scene.layout.objects;
    let class_of = |id: u16| {
        objects
            .iter()
            .find(|o| o.id == id)
            .map_or("", |o| o.class_name)
    };
    let mut out = BTreeSet::new();
    for r in relations::derive_relationships(&scene.layout, |_| true) {
        let (s, o) = (r.subject, r.object);
        match r.predicate {
            "on" => {
                let lying = matches!(class_of(s), "cushion" | "book" | "set-of-clothing");
                out.insert((s, o, if lying { "lying on" } else { "standing on" }));
                out.insert((s, o, "supported by"));
            }
            "in" => {
                out.insert((s, o, "standing in"));
            }
            "near" | "with" => {
                out.insert((s, o, "close by"));
            }
            "above" => {
                out.insert((s, o, "higher than"));
            }
            "under" => {
                out.insert((s, o, "lower than"));
            }
            _ => {}
        }
    }
    for object in objects {
        let (supports, predicates): (&[&str], &[&str]) = match object.class_name {
            "window" | "door" => (&["wall"], &["attached to", "build in"]),
            "vent" => (&["wall", "ceiling"], &["attached to"]),
            "picture" => (&["wall"], &["hanging on"]),
            "lamp" => (&["ceiling"], &["hanging on"]),
            _ => continue,
        };
        if let Some(support) = support_of(objects, object, supports) {
            for &predicate in predicates {
                out.insert((object.id, support, predicate));
            }
        }
    }
    out.into_iter().collect()
}

/// The camera-to-world poses: the room's keyframe path sampled at `frames` evenly spaced
/// frames, each rolled by -90 degrees about the optical axis (3RScan's captures are portrait;
/// rio_renderer's saved images are turned back upright).
fn plan_poses(scene: &SynthScene, frames: usize) -> anyhow::Result<Vec<Pose>> {
    let keyframes = &scene.keyframes;
    let options = TrajectoryOptions {
        fps: 10.0,
        seconds: 60.0,
        jitter: false,
    };
    let sequence = sequence_poses(keyframes, &options).context("planning the camera path")?;
    let total = sequence.poses.len();
    anyhow::ensure!(total > 0, "the camera path has no frames");
    // Camera x right, y down: x' = y, y' = -x turns the image content a quarter turn.
    let roll = DMat3::from_cols(DVec3::Y, DVec3::NEG_X, DVec3::Z);
    Ok((0..frames)
        .map(|i| {
            let pose = sequence.poses[i * total / frames.max(1)];
            Pose {
                rotation: pose.rotation * roll,
                translation: pose.translation,
            }
        })
        .collect())
}

/// The OBJ (one 4 x 4 texel tile per quad, filled with the quad's colour), the label mesh and
/// the semantic triangles, all with the same vertices.
fn meshes(
    scene: &SynthScene,
    colors: &[[u8; 3]],
    objects: &[SsgObject],
) -> (TexturedObj, LabelMesh) {
    let mesh = &scene.mesh;
    let num_quads = mesh.quads.len();
    let tiles_per_row = (num_quads as f64).sqrt().ceil().max(1.0) as u32;
    let tile = 4_u32;
    let side = tiles_per_row * tile;
    let mut texture = vec![0_u8; (side * side * 3) as usize];
    let mut texcoords = Vec::with_capacity(num_quads * 4);
    let mut faces = Vec::with_capacity(num_quads * 2);
    let mut label_faces = Vec::with_capacity(num_quads * 2);
    for (q, quad) in mesh.quads.iter().enumerate() {
        let q32 = q as u32;
        let (tx, ty) = (q32 % tiles_per_row, q32 / tiles_per_row);
        let mut sum = [0_u32; 3];
        for &v in quad {
            for (s, c) in sum.iter_mut().zip(mesh.colors[v as usize]) {
                *s += u32::from(c);
            }
        }
        let color = sum.map(|s| (s / 4) as u8);
        for y in ty * tile..(ty + 1) * tile {
            for x in tx * tile..(tx + 1) * tile {
                let i = 3 * (y * side + x) as usize;
                texture[i..i + 3].copy_from_slice(&color);
            }
        }
        // Corners one texel inside the tile; rows count from the top, `v` from the bottom.
        let base = texcoords.len() as u32;
        let side_f = side as f32;
        for (dx, dy) in [(1.0, 1.0), (3.0, 1.0), (3.0, 3.0), (1.0, 3.0)] {
            let u = (tx * tile) as f32 + dx;
            let row = (ty * tile) as f32 + dy;
            texcoords.push([u / side_f, 1.0 - row / side_f]);
        }
        let [a, b, c, d] = *quad;
        faces.push([[a, base], [b, base + 1], [c, base + 2]]);
        faces.push([[a, base], [c, base + 2], [d, base + 3]]);
        label_faces.push([a, b, c]);
        label_faces.push([a, c, d]);
    }
    let mut vertex_object = vec![0_u16; mesh.positions.len()];
    for (quad, &id) in mesh.quads.iter().zip(&mesh.quad_object_ids) {
        for &v in quad {
            vertex_object[v as usize] = id;
        }
    }
    let vertices = mesh
        .positions
        .iter()
        .zip(&vertex_object)
        .map(|(p, &id)| {
            let index = objects
                .iter()
                .position(|o| o.id == InstanceId(u32::from(id)));
            LabelVertex {
                position: p.to_array(),
                color: index.map_or([0, 0, 0], |i| colors[i]),
                object_id: id,
                global_id: id,
                nyu40: 0,
                eigen13: 0,
                rio27: 0,
            }
        })
        .collect();
    (
        TexturedObj {
            positions: mesh.positions.clone(),
            texcoords,
            faces,
            texture_width: side,
            texture_height: side,
            texture_rgb: texture,
        },
        LabelMesh {
            vertices,
            faces: label_faces,
        },
    )
}

/// Renders the raw colour and depth frames (what the sensor would have captured): the OBJ's
/// colours at 960 x 540 and its depth at 224 x 172, plain pinholes from `_info.txt`.
fn capture(dir: &Path, obj: &TexturedObj, label: &LabelMesh, poses: &[Pose]) -> anyhow::Result<()> {
    let positions: Vec<Vec3> = obj.positions.clone();
    // One colour per vertex: the texel of the vertex's first corner.
    let mut colors = vec![[0_u8; 3]; positions.len()];
    for face in &obj.faces {
        for &[v, t] in face {
            let [u, w] = obj.texcoords[t as usize];
            let x = ((u * obj.texture_width as f32) as u32).min(obj.texture_width - 1);
            let y = (((1.0 - w) * obj.texture_height as f32) as u32).min(obj.texture_height - 1);
            let i = 3 * (y * obj.texture_width + x) as usize;
            colors[v as usize] = [
                obj.texture_rgb[i],
                obj.texture_rgb[i + 1],
                obj.texture_rgb[i + 2],
            ];
        }
    }
    let mut mesh = CpuMesh {
        normals: vec![Vec3::Z; positions.len()],
        colors,
        positions,
        triangle_instance_ids: vec![1; label.faces.len()],
        triangle_source_faces: (0..label.faces.len() as u32).collect(),
        num_source_faces: label.faces.len() as u32,
        triangles: label.faces.clone(),
    };
    mesh.sanity_check().context("generated mesh")?;
    mesh.normals = vec![Vec3::Z; mesh.positions.len()];
    let ctx = GpuContext::new_headless()?;
    let scene = SceneGpu::upload(&ctx, &mesh, ColorSource::VertexColors(&mesh))?;
    let mut color_renderer =
        FrameRenderer::new(&ctx, COLOR_INTRINSICS.width, COLOR_INTRINSICS.height)?;
    let mut depth_renderer =
        FrameRenderer::new(&ctx, DEPTH_INTRINSICS.width, DEPTH_INTRINSICS.height)?;
    for (frame, pose) in poses.iter().enumerate() {
        let view = CameraView::with_habitat_clip(COLOR_INTRINSICS, *pose);
        let rendered = color_renderer.render(&ctx, &scene, &view, Outputs::ALL)?;
        let path = dir.join(frame_file_name(frame, "color.jpg"));
        let jpeg = encode_jpeg(&rendered.rgb, rendered.width, rendered.height, &path)?;
        schema::io::write_atomic(&path, &jpeg)?;
        let view = CameraView::with_habitat_clip(DEPTH_INTRINSICS, *pose);
        let rendered = depth_renderer.render(&ctx, &scene, &view, Outputs::DEPTH_INSTANCE)?;
        // The sequence's `m_depthShift` (millimetres), as `_info.txt` states it.
        let depth_shift = SequenceInfo::new(DEPTH_INTRINSICS, 0).depth_shift;
        let depth = DepthImage::from_meters(
            rendered.width,
            rendered.height,
            &rendered.depth_meters,
            depth_shift,
        );
        depth.write_pgm(&dir.join(frame_file_name(frame, "depth.pgm")))?;
    }
    Ok(())
}

/// Replaces the entry of `scan` in a list of per-scan entries (appending a new one).
fn upsert<T>(entries: &mut Vec<T>, scan: &str, entry: T, scan_of: impl Fn(&T) -> &str) {
    match entries.iter().position(|e| scan_of(e) == scan) {
        Some(i) => entries[i] = entry,
        None => entries.push(entry),
    }
}

/// Generates the scan and writes every file.
///
/// # Errors
/// A file that cannot be read (a malformed existing annotation file is left untouched) or
/// written, or no GPU for the raw frames.
pub fn synthesize(config: &RscanSynthConfig) -> anyhow::Result<RscanSynthSummary> {
    let scan = config.scan.as_str();
    anyhow::ensure!(
        !scan.is_empty() && !scan.contains(['/', '\\']) && !scan.contains(".."),
        "--scene {scan:?}: expected a scan folder name"
    );
    anyhow::ensure!(
        (1..=MAX_FRAMES).contains(&config.frames),
        "--frames {}: expected 1..={MAX_FRAMES}",
        config.frames
    );
    let layout = RscanLayout::new(&config.out);
    // Existing annotation files are read first: a malformed one stops before anything is written.
    let objects_path = layout.objects_json();
    let mut objects_file = if objects_path.exists() {
        SsgObjectsFile::read(&objects_path)?
    } else {
        SsgObjectsFile::default()
    };
    let relationships_path = layout.relationships_json();
    let mut relationships_file = if relationships_path.exists() {
        RelationshipsFile::read(&relationships_path)?
    } else {
        RelationshipsFile::default()
    };
    let mapping_path = layout.scannet_mapping();
    let mut mapping = if mapping_path.exists() {
        ScanNetMapping::read(&mapping_path)?
    } else {
        ScanNetMapping {
            nyu_of_3dssg: Vec::new(),
            scannet_list: SCANNET20_CLASSES.map(str::to_owned).to_vec(),
            scannet_rel: SCANNET_PREDICATES.map(str::to_owned).to_vec(),
        }
    };
    let splits = [Split::Train, Split::Validation, Split::Test];
    let mut split_lists = Vec::new();
    for split in splits {
        let path = layout.split_file(split);
        let list = if path.exists() {
            SceneList::read(&path)?
        } else {
            SceneList::new(Vec::new())
        };
        split_lists.push((split, path, list));
    }

    let scene = synth::generate(scan, config.seed, Scale::Small);
    let colors = ply_colors(scene.layout.objects.len());
    let objects: Vec<SsgObject> = scene
        .layout
        .objects
        .iter()
        .zip(&colors)
        .map(|(object, &color)| SsgObject {
            id: InstanceId(u32::from(object.id)),
            global_id: Some(object.id.to_string()),
            label: ssg_label(object.class_name).0.to_owned(),
            ply_color: color,
            nyu40: None,
            eigen13: None,
            rio27: None,
        })
        .collect();
    for object in &scene.layout.objects {
        let (label, nyu) = ssg_label(object.class_name);
        if !mapping.nyu_of_3dssg.iter().any(|(key, _)| key == label) {
            mapping
                .nyu_of_3dssg
                .push((label.to_owned(), nyu.to_owned()));
        }
    }
    mapping.nyu_of_3dssg.sort();
    let relationships: Vec<Relationship> = ssg_relationships(&scene)
        .into_iter()
        .map(|(s, o, predicate)| Relationship {
            subject: InstanceId(u32::from(s)),
            object: InstanceId(u32::from(o)),
            predicate_index: PredicateIndex(
                SSG_PREDICATES
                    .iter()
                    .position(|p| *p == predicate)
                    .unwrap_or(0),
            ),
            predicate: predicate.to_owned(),
        })
        .collect();
    let (obj, label_mesh) = meshes(&scene, &colors, &objects);
    let poses = plan_poses(&scene, config.frames)?;

    let scan_dir = layout.scan_dir(scan);
    let sequence_dir = layout.sequence_dir(scan);
    std::fs::create_dir_all(&sequence_dir)
        .with_context(|| format!("creating {}", sequence_dir.display()))?;
    std::fs::create_dir_all(layout.subset_dir())
        .with_context(|| format!("creating {}", layout.subset_dir().display()))?;
    if let Some(parent) = objects_path.parent() {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    obj.write(
        &layout.mesh_obj(scan),
        "mesh.refined.mtl",
        "mesh.refined_0.png",
    )?;
    label_mesh.write(&layout.label_ply(scan))?;
    SemsegFile {
        scene_id: format!("tangonet.{scan}"),
        groups: scene
            .layout
            .objects
            .iter()
            .enumerate()
            .map(|(index, object)| {
                let obb = object.oriented_box();
                let axes = DMat3::from_quat(obb.rotation);
                SemsegGroup {
                    id: index as u32,
                    object_id: u32::from(object.id),
                    label: ssg_label(object.class_name).0.to_owned(),
                    segments: vec![u32::from(object.id)],
                    centroid: obb.center.to_array(),
                    axes_lengths: obb.sizes.to_array(),
                    normalized_axes: [
                        axes.x_axis.x,
                        axes.x_axis.y,
                        axes.x_axis.z,
                        axes.y_axis.x,
                        axes.y_axis.y,
                        axes.y_axis.z,
                        axes.z_axis.x,
                        axes.z_axis.y,
                        axes.z_axis.z,
                    ],
                }
            })
            .collect(),
    }
    .write(&layout.semseg_json(scan))?;
    let mut info = SequenceInfo::new(COLOR_INTRINSICS, poses.len());
    info.depth = DEPTH_INTRINSICS;
    info.write(&sequence_dir.join(SequenceInfo::FILE_NAME))?;
    for (frame, pose) in poses.iter().enumerate() {
        schema::io::write_atomic(
            &sequence_dir.join(frame_file_name(frame, "pose.txt")),
            pose_txt(pose).as_bytes(),
        )?;
    }
    capture(&sequence_dir, &obj, &label_mesh, &poses)?;

    let num_relationships = relationships.len();
    upsert(
        &mut objects_file.scans,
        scan,
        SsgScanObjects {
            scan: scan.to_owned(),
            objects: objects.clone(),
        },
        |s| s.scan.as_str(),
    );
    objects_file.write(&objects_path)?;
    upsert(
        &mut relationships_file.scans,
        scan,
        ScanRelationships {
            scan: scan.to_owned(),
            relationships,
        },
        |s| s.scan.as_str(),
    );
    schema::io::write_python_json(
        &relationships_path,
        &relationships_file.to_json(),
        schema::io::JsonStyle::Compact,
        false,
    )?;
    mapping.write(&mapping_path)?;
    // classes.txt: the 3DSSG classes of every scan in objects.json.
    let classes: BTreeSet<&str> = objects_file
        .scans
        .iter()
        .flat_map(|s| s.objects.iter().map(|o| o.label.as_str()))
        .collect();
    let mut classes_text = classes.into_iter().collect::<Vec<_>>().join("\n");
    classes_text.push('\n');
    schema::io::write_atomic(&layout.classes_txt(), classes_text.as_bytes())?;
    let mut predicates_text = SSG_PREDICATES.join("\n");
    predicates_text.push('\n');
    schema::io::write_atomic(&layout.relationships_txt(), predicates_text.as_bytes())?;
    let listed = split_lists.iter().any(|(_, _, list)| list.contains(scan));
    for (split, path, mut list) in split_lists {
        if !listed && split == config.split {
            list.scenes.push(scan.to_owned());
        }
        list.write(&path)?;
    }
    let _ = scan_dir;
    Ok(RscanSynthSummary {
        objects: objects.len(),
        relationships: num_relationships,
        triangles: label_mesh.faces.len(),
        frames: poses.len(),
    })
}

/// Runs `synth --format 3rscan` and prints what it wrote.
///
/// # Errors
/// Any failure of [`synthesize`], with the scan named.
pub fn run(config: &RscanSynthConfig) -> anyhow::Result<()> {
    let summary = synthesize(config).with_context(|| {
        format!(
            "synthesize 3RScan scan {:?} into {:?}",
            config.scan, config.out
        )
    })?;
    println!(
        "{}: {} objects, {} relationships, {} triangles, {} frames -> {}",
        config.scan,
        summary.objects,
        summary.relationships,
        summary.triangles,
        summary.frames,
        RscanLayout::new(&config.out)
            .scan_dir(&config.scan)
            .display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_objects_relate_to_the_wall_or_ceiling_they_touch() {
        // Expected from the layout (synth/layout.rs): the window is set in the front wall
        // (y = 0), the door in the right wall (x = length), the picture hangs on the back wall
        // (y = width), the vent and the lamp's cord are in the ceiling; each touches its support
        // (box gap 0), and no other wall.
        for seed in 0..4 {
            let scene = synth::generate("test", seed, Scale::Small);
            let objects = &scene.layout.objects;
            let object = |id: u16| objects.iter().find(|o| o.id == id).expect("object");
            let (lx, ly) = (scene.layout.length_m, scene.layout.width_m);
            let mut seen = BTreeSet::new();
            for (s, o, predicate) in ssg_relationships(&scene) {
                if !matches!(predicate, "attached to" | "build in" | "hanging on") {
                    continue;
                }
                let (subject, support) = (object(s), object(o));
                assert_eq!(
                    subject.world_bounds().gap(&support.world_bounds()),
                    0.0,
                    "seed {seed}: {} {predicate} {}",
                    subject.class_name,
                    support.class_name
                );
                let c = support.world_bounds().center();
                let expected = match subject.class_name {
                    "window" => support.class_name == "wall" && c.y < 0.0,
                    "door" => support.class_name == "wall" && c.x > lx,
                    "picture" => support.class_name == "wall" && c.y > ly,
                    "vent" | "lamp" => support.class_name == "ceiling",
                    other => panic!("seed {seed}: unexpected subject {other}"),
                };
                assert!(
                    expected,
                    "seed {seed}: {} {predicate} the {} at {c}",
                    subject.class_name, support.class_name
                );
                seen.insert(subject.class_name);
            }
            assert_eq!(
                seen.into_iter().collect::<Vec<_>>(),
                ["door", "lamp", "picture", "vent", "window"],
                "seed {seed}"
            );
        }
    }
}
