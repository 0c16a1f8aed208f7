//! `replica-ssg figure`: the paper's qualitative figures, headless. A scene rendered from a chosen
//! view (`--keyframe N` of `trajectories.json`, `--camera x,y,z,yaw,pitch`, or by default from a
//! top corner of the scene) with a 3D scene graph drawn over it: FROSS's Gaussians (`--predictions`)
//! or, without predictions, the ground truth (each annotated object's Gaussian from its faces of
//! the semantic mesh, the annotated relationships). `--frame K` draws one rendered frame with its
//! 2D boxes and relationship arrows (and the predicted Gaussians when given). Writes the PNG and
//! an SVG of the same drawing (text as text, the image embedded).
//!
//! The drawing is pure code ([`layout`], [`draw`]) over `renderer::overlay`'s projections.

pub mod draw;
pub mod layout;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use anyhow::Context as _;
use base64::Engine as _;
use glam::{DMat3, DVec3};
use image::RgbImage;
use renderer::CpuMesh;
use renderer::gpu::{CameraView, FrameRenderer, Outputs};
use renderer::overlay::{DEFAULT_SIGMA, GraphView};
use renderer::trajectory::{HabitatPose, pose_from_habitat};
use schema::layout::{DatasetLayout, FrameFile};
use schema::mapping::ClassMapping;
use schema::objects::ObjectsFile;
use schema::predictions::{PredictedEdge, PredictedNode, Predictions, ScenePredictions};
use schema::relationships::RelationshipsFile;
use schema::sequence::SequenceInfo;
use schema::trajectories::Trajectories;
use schema::{Intrinsics, Pose};

use crate::commands::export_2dsg::{DEFAULT_MIN_BOX_AREA, box_area};
use crate::commands::render::pipeline::{load_semantic_mesh, upload_scene};
use crate::commands::render::{self, ColorArg, ColorMode};
use layout::{FrameBox, Style};

/// Default image width of a rendered view (the published sequences').
pub const DEFAULT_WIDTH: u32 = render::DEFAULT_WIDTH;
/// Default image height of a rendered view.
pub const DEFAULT_HEIGHT: u32 = render::DEFAULT_HEIGHT;
/// Default horizontal field of view, degrees.
pub const DEFAULT_HFOV: f64 = render::DEFAULT_HFOV;

/// A camera given on the command line: `x,y,z,yaw,pitch` (metres, Replica world; degrees, yaw
/// about z from +x towards +y, pitch up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraArg {
    /// Camera centre.
    pub position: DVec3,
    /// Heading, degrees.
    pub yaw_deg: f64,
    /// Elevation, degrees.
    pub pitch_deg: f64,
}

impl FromStr for CameraArg {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let values: Vec<f64> = text
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("expected five numbers x,y,z,yaw,pitch, found {text:?}"))?;
        let [x, y, z, yaw_deg, pitch_deg] = values[..] else {
            return Err(format!(
                "expected five numbers x,y,z,yaw,pitch, found {}",
                values.len()
            ));
        };
        if !values.iter().all(|v| v.is_finite()) || pitch_deg.abs() >= 90.0 {
            return Err(format!(
                "expected finite numbers and a pitch in (-90, 90) degrees, found {text:?}"
            ));
        }
        Ok(Self {
            position: DVec3::new(x, y, z),
            yaw_deg,
            pitch_deg,
        })
    }
}

/// Arguments of `replica-ssg figure`.
#[derive(Clone, Debug, clap::Args)]
pub struct FigureArgs {
    /// Dataset root (holding `ReplicaSSG/` and `data/<scene>/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Scene name.
    #[arg(long)]
    pub scene: String,
    /// FROSS predictions (`replica-ssg fross --out`) to draw; without it, the ground truth.
    #[arg(long)]
    pub predictions: Option<PathBuf>,
    /// Render from keyframe N of the scene's `trajectories.json`.
    #[arg(long, conflicts_with_all = ["camera", "frame"])]
    pub keyframe: Option<usize>,
    /// Render from this camera: `x,y,z,yaw,pitch` (metres, Replica world z up; degrees, yaw 0
    /// looks along +x, 90 along +y; pitch up), as the annotator's camera.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "frame")]
    pub camera: Option<CameraArg>,
    /// Draw frame K of the rendered sequence (its colour image, 2D boxes and relationships).
    #[arg(long)]
    pub frame: Option<usize>,
    /// The PNG to write; the SVG goes next to it (same name, `.svg`).
    #[arg(long)]
    pub out: PathBuf,
    /// Width of a rendered view, pixels.
    #[arg(long, default_value_t = DEFAULT_WIDTH)]
    pub width: u32,
    /// Height of a rendered view, pixels.
    #[arg(long, default_value_t = DEFAULT_HEIGHT)]
    pub height: u32,
    /// Horizontal field of view of a rendered view, degrees.
    #[arg(long, default_value_t = DEFAULT_HFOV)]
    pub hfov: f64,
    /// Ellipsoids are drawn at this many standard deviations.
    #[arg(long, default_value_t = DEFAULT_SIGMA)]
    pub sigma: f64,
    /// Colour source of a rendered view.
    #[arg(long, value_enum, default_value_t = ColorArg::Auto)]
    pub color: ColorArg,
    /// A frame figure (`--frame`) is drawn this many times larger than the frame (the image
    /// upscaled, boxes and camera scaled), so that labels stay legible on small sequences.
    #[arg(long, default_value_t = DEFAULT_FRAME_SCALE)]
    pub frame_scale: u32,
}

/// Default of `--frame-scale`.
pub const DEFAULT_FRAME_SCALE: u32 = 1;

/// Largest `--frame-scale`.
pub const MAX_FRAME_SCALE: u32 = 8;

/// Where the figure looks from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// A frame of the rendered sequence.
    Frame(usize),
    /// A keyframe of `trajectories.json`.
    Keyframe(usize),
    /// A camera pose (camera-to-world).
    Camera(Pose),
    /// From a top corner of the semantic mesh's bounding box towards its centre.
    Overview,
}

/// The validated configuration of `figure`.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureConfig {
    /// Dataset root.
    pub dataset: PathBuf,
    /// Scene.
    pub scene: String,
    /// Predictions to draw.
    pub predictions: Option<PathBuf>,
    /// The view.
    pub view: View,
    /// The PNG; the SVG is `out` with extension `svg`.
    pub out: PathBuf,
    /// Intrinsics of a rendered view.
    pub intrinsics: Intrinsics,
    /// Sigma of the ellipsoids.
    pub sigma: f64,
    /// Colour source of a rendered view.
    pub color: ColorMode,
    /// Magnification of a frame figure (1..=[`MAX_FRAME_SCALE`]).
    pub frame_scale: u32,
}

impl TryFrom<FigureArgs> for FigureConfig {
    type Error = anyhow::Error;

    fn try_from(args: FigureArgs) -> anyhow::Result<Self> {
        if args.scene.is_empty() || args.scene.contains(['/', '\\']) || args.scene.contains("..") {
            anyhow::bail!("--scene {:?}: expected a scene folder name", args.scene);
        }
        if !(1..=16384).contains(&args.width) || !(1..=16384).contains(&args.height) {
            anyhow::bail!(
                "--width {} --height {}: expected 1..=16384 pixels",
                args.width,
                args.height
            );
        }
        if !(args.hfov > 0.0 && args.hfov < 180.0) {
            anyhow::bail!("--hfov {}: expected degrees in (0, 180)", args.hfov);
        }
        if !(1..=MAX_FRAME_SCALE).contains(&args.frame_scale) {
            anyhow::bail!(
                "--frame-scale {}: expected 1..={MAX_FRAME_SCALE}",
                args.frame_scale
            );
        }
        if !(args.sigma > 0.0 && args.sigma.is_finite()) {
            anyhow::bail!("--sigma {}: expected a positive number", args.sigma);
        }
        let view = match (args.frame, args.keyframe, args.camera) {
            (Some(frame), _, _) => View::Frame(frame),
            (None, Some(keyframe), _) => View::Keyframe(keyframe),
            (None, None, Some(camera)) => View::Camera(Pose::from_yaw_pitch(
                camera.position,
                camera.yaw_deg.to_radians(),
                camera.pitch_deg.to_radians(),
            )),
            (None, None, None) => View::Overview,
        };
        Ok(Self {
            dataset: args.dataset,
            scene: args.scene,
            predictions: args.predictions,
            view,
            out: args.out,
            intrinsics: Intrinsics::from_hfov(args.width, args.height, args.hfov),
            sigma: args.sigma,
            color: args.color.into(),
            frame_scale: args.frame_scale,
        })
    }
}

/// What a figure run wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureSummary {
    /// The PNG and the SVG.
    pub written: Vec<PathBuf>,
    /// The camera (camera-to-world).
    pub pose: Pose,
    /// Nodes drawn (ellipse or label in the image).
    pub nodes: usize,
    /// Graph or frame edges drawn.
    pub edges: usize,
    /// Boxes drawn (frame figures).
    pub boxes: usize,
}

/// Annotations of the dataset the figures need.
struct Annotations {
    mapping: ClassMapping,
    objects: ObjectsFile,
    relationships: RelationshipsFile,
}

/// The scene's predicted graph from `path`.
fn scene_predictions(path: &Path, scene: &str) -> anyhow::Result<(Predictions, usize)> {
    let predictions = Predictions::read(path)?;
    let index = predictions
        .scenes
        .iter()
        .position(|s| s.scene == scene)
        .with_context(|| {
            let names: Vec<&str> = predictions
                .scenes
                .iter()
                .map(|s| s.scene.as_str())
                .collect();
            format!(
                "scene {scene:?} is not in {} (it has: {})",
                path.display(),
                names.join(", ")
            )
        })?;
    Ok((predictions, index))
}

/// The Visual Genome class of every instance id of the scene that has one.
fn instance_classes(annotations: &Annotations, scene: &str) -> HashMap<u32, u32> {
    annotations
        .objects
        .scan(scene)
        .map(|scan| {
            scan.objects
                .iter()
                .filter_map(|o| {
                    let (class, _) = annotations.mapping.vg_class_of(&o.label)?;
                    Some((o.id.0, u32::try_from(class.0).ok()?))
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The ground-truth graph of a scene as a FROSS scene graph: a node per object in a relationship
/// (mean and covariance of its semantic-mesh face centroids, weighted by face area) and an edge
/// per annotated relationship (one vote for its predicate).
fn ground_truth_graph(
    annotations: &Annotations,
    scene: &str,
    semantic: &CpuMesh,
) -> ScenePredictions {
    let classes = instance_classes(annotations, scene);
    let relationships = annotations
        .relationships
        .scan(scene)
        .map_or(&[][..], |r| r.relationships.as_slice());
    let mut wanted: Vec<u32> = relationships
        .iter()
        .flat_map(|r| [r.subject.0, r.object.0])
        .filter(|id| classes.contains_key(id))
        .collect();
    wanted.sort_unstable();
    wanted.dedup();
    // Per wanted id: total area, area-weighted sum and second moment of the centroids.
    let mut moments: HashMap<u32, (f64, DVec3, DMat3)> = wanted
        .iter()
        .map(|&id| (id, (0.0, DVec3::ZERO, DMat3::ZERO)))
        .collect();
    for (triangle, id) in semantic
        .triangles
        .iter()
        .zip(&semantic.triangle_instance_ids)
    {
        let Some(m) = moments.get_mut(id) else {
            continue;
        };
        let [a, b, c] = triangle.map(|v| {
            semantic
                .positions
                .get(v as usize)
                .map_or(DVec3::ZERO, glam::Vec3::as_dvec3)
        });
        let area = 0.5 * (b - a).cross(c - a).length();
        let centroid = (a + b + c) / 3.0;
        m.0 += area;
        m.1 += centroid * area;
        m.2 += DMat3::from_cols(
            centroid * centroid.x,
            centroid * centroid.y,
            centroid * centroid.z,
        ) * area;
    }
    let nodes: Vec<PredictedNode> = wanted
        .iter()
        .filter_map(|id| {
            let (area, sum, second) = moments.get(id)?;
            if *area <= 0.0 {
                return None;
            }
            let mean = *sum / *area;
            let cov = *second * (1.0 / *area)
                - DMat3::from_cols(mean * mean.x, mean * mean.y, mean * mean.z);
            // A flat object has a zero variance across: give it 1 cm.
            let cov = cov + DMat3::IDENTITY * 1e-4;
            Some(PredictedNode {
                id: u64::from(*id),
                class: *classes.get(id)?,
                mean: mean.to_array(),
                covariance: cov.transpose().to_cols_array_2d(),
                weight: *area,
                detections: 0,
                points: Vec::new(),
                class_scores: None,
            })
        })
        .collect();
    let predicates = annotations.mapping.vg_predicates().len();
    let edges = relationships
        .iter()
        .filter_map(|r| {
            let index = annotations.mapping.predicate_index(&r.predicate)?.0;
            let mut counts = vec![0; predicates];
            *counts.get_mut(index)? = 1;
            Some(PredictedEdge {
                subject: u64::from(r.subject.0),
                object: u64::from(r.object.0),
                counts,
            })
        })
        .collect();
    ScenePredictions {
        scene: scene.to_owned(),
        frames: 0,
        nodes,
        edges,
    }
}

/// From inside a top corner of the mesh's bounding box (10% in from the walls, 85% up) towards
/// the centre of the lower third.
fn overview_pose(semantic: &CpuMesh) -> anyhow::Result<Pose> {
    let bounds = renderer::mesh::MeshBounds::from_points(&semantic.positions)
        .context("the semantic mesh has no vertices")?;
    let (min, size) = (bounds.min.as_dvec3(), bounds.size().as_dvec3());
    let position = min + size * DVec3::new(0.1, 0.1, 0.85);
    let target = min + size * DVec3::new(0.5, 0.5, 0.3);
    let d = (target - position).normalize_or_zero();
    Ok(Pose::from_yaw_pitch(
        position,
        d.y.atan2(d.x),
        d.z.clamp(-1.0, 1.0).asin(),
    ))
}

/// The pose of keyframe `index` of the scene.
fn keyframe_pose(layout: &DatasetLayout, scene: &str, index: usize) -> anyhow::Result<Pose> {
    let path = layout.trajectories_json();
    let trajectories = Trajectories::read(&path)?;
    let keyframes = &trajectories
        .scene(scene)
        .with_context(|| format!("scene {scene:?} has no keyframes in {}", path.display()))?
        .keyframes;
    let k = keyframes.get(index).with_context(|| {
        format!(
            "--keyframe {index}: scene {scene:?} has {} keyframes in {}",
            keyframes.len(),
            path.display()
        )
    })?;
    pose_from_habitat(&HabitatPose::from(*k)).with_context(|| {
        format!(
            "keyframe {index} of {scene:?} in {}: rotation is not a unit quaternion",
            path.display()
        )
    })
}

/// Makes the figure.
///
/// # Errors
/// Missing or malformed dataset files (naming them), a scene not in the predictions, no GPU
/// adapter for a rendered view, or an output that cannot be written.
pub fn make_figure(config: &FigureConfig) -> anyhow::Result<FigureSummary> {
    let layout = DatasetLayout::detect(&config.dataset);
    let annotations = Annotations {
        mapping: ClassMapping::read(&layout.mapping_json())?,
        objects: ObjectsFile::read(&layout.objects_json())?,
        relationships: RelationshipsFile::read(&layout.relationships_json())?,
    };
    let predicted = config
        .predictions
        .as_deref()
        .map(|path| scene_predictions(path, &config.scene))
        .transpose()?;
    let (classes, predicates) = match &predicted {
        Some((p, _)) => (p.object_classes.clone(), p.predicates.clone()),
        None => (
            annotations.mapping.vg_classes().to_vec(),
            annotations.mapping.vg_predicates().to_vec(),
        ),
    };
    let (background, pose, intrinsics, mut shapes, boxes, frame_edges, graph) = match config.view {
        View::Frame(frame) => {
            let info = SequenceInfo::read(&layout.info_txt(&config.scene))?;
            let intrinsics = info.color;
            let pose = schema::sequence::read_pose_txt(&layout.frame_file(
                &config.scene,
                frame,
                FrameFile::Pose,
            ))?;
            let color_path = layout.frame_file(&config.scene, frame, FrameFile::Color);
            let color = schema::color_image::ColorImage::read_jpg(&color_path)?;
            let image = image::RgbImage::from_raw(color.width, color.height, color.rgb)
                .with_context(|| format!("{}: decoded size", color_path.display()))?;
            if image.dimensions() != (intrinsics.width, intrinsics.height) {
                anyhow::bail!(
                    "{} is {} x {}, its _info.txt says {} x {}",
                    color_path.display(),
                    image.width(),
                    image.height(),
                    intrinsics.width,
                    intrinsics.height
                );
            }
            let (mut boxes, relationships) =
                frame_graph(&layout, &annotations, &config.scene, frame)?;
            let (image, intrinsics) = if config.frame_scale > 1 {
                scale_frame(&image, &intrinsics, &mut boxes, config.frame_scale)
            } else {
                (image, intrinsics)
            };
            let style = Style::for_width(intrinsics.width);
            let shapes =
                layout::frame_shapes(&boxes, &relationships, &classes, &predicates, &style);
            let graph = predicted.as_ref().map(|(p, i)| p.scenes[*i].clone());
            (
                image,
                pose,
                intrinsics,
                shapes,
                boxes.len(),
                relationships.len(),
                graph,
            )
        }
        view => {
            let semantic = load_semantic_mesh(&layout, &config.scene)?;
            let pose = match view {
                View::Keyframe(index) => keyframe_pose(&layout, &config.scene, index)?,
                View::Camera(pose) => pose,
                View::Overview | View::Frame(_) => overview_pose(&semantic)?,
            };
            let graph = match &predicted {
                Some((p, i)) => p.scenes[*i].clone(),
                None => ground_truth_graph(&annotations, &config.scene, &semantic),
            };
            let uploaded = upload_scene(&layout, &config.scene, config.color, &semantic)?;
            drop(semantic);
            let mut renderer = FrameRenderer::new(
                &uploaded.ctx,
                config.intrinsics.width,
                config.intrinsics.height,
            )
            .map_err(Box::new)?;
            let view = CameraView::with_habitat_clip(config.intrinsics, pose);
            let frame = renderer
                .render(&uploaded.ctx, &uploaded.scene, &view, Outputs::ALL)
                .map_err(Box::new)?;
            let image = RgbImage::from_raw(frame.width, frame.height, frame.rgb)
                .context("the renderer returned an RGB image of the wrong size")?;
            (
                image,
                pose,
                config.intrinsics,
                Vec::new(),
                0,
                0,
                Some(graph),
            )
        }
    };
    let mut nodes = 0;
    let mut edges = frame_edges;
    if let Some(graph) = &graph {
        let projected = GraphView::project(graph, config.sigma, &pose, &intrinsics);
        let style = Style::for_width(intrinsics.width);
        let graph_shapes =
            layout::graph_shapes(&projected, &intrinsics, &classes, &predicates, &style);
        nodes = graph_shapes
            .iter()
            .filter(|s| matches!(s, draw::Shape::Polyline { closed: true, .. }))
            .count();
        edges += graph_shapes
            .iter()
            .filter(|s| matches!(s, draw::Shape::Arrow { .. }))
            .count();
        shapes.extend(graph_shapes);
    }
    let figure = layout::figure(&intrinsics, shapes);
    let written = write_figure(&figure, background, &config.out)?;
    Ok(FigureSummary {
        written,
        pose,
        nodes,
        edges,
        boxes,
    })
}

/// A frame magnified `scale` times: the image (bilinear), the camera (continuous pixel `u`
/// becomes `scale * u`: `fx, fy, cx, cy` and the size times `scale`) and the inclusive boxes
/// (`[x1, x2]` covers `[x1, x2 + 1]`, so it becomes `[scale x1, scale (x2 + 1) - 1]`).
fn scale_frame(
    image: &RgbImage,
    intrinsics: &Intrinsics,
    boxes: &mut [FrameBox],
    scale: u32,
) -> (RgbImage, Intrinsics) {
    let s = f64::from(scale);
    let scaled = Intrinsics {
        width: intrinsics.width * scale,
        height: intrinsics.height * scale,
        fx: intrinsics.fx * s,
        fy: intrinsics.fy * s,
        cx: intrinsics.cx * s,
        cy: intrinsics.cy * s,
    };
    for b in boxes {
        let [x1, y1, x2, y2] = b.rect;
        b.rect = [
            x1 * scale,
            y1 * scale,
            (x2 + 1) * scale - 1,
            (y2 + 1) * scale - 1,
        ];
    }
    let image = image::imageops::resize(
        image,
        scaled.width,
        scaled.height,
        image::imageops::FilterType::Triangle,
    );
    (image, scaled)
}

/// The frame's boxes (the 2D scene graph rule: a Visual Genome class, `w * h >= 1`) and the
/// scene's relationships between boxed objects `(subject box, object box, predicate index)`.
fn frame_graph(
    layout: &DatasetLayout,
    annotations: &Annotations,
    scene: &str,
    frame: usize,
) -> anyhow::Result<(Vec<FrameBox>, Vec<layout::FrameRelationship>)> {
    let classes = instance_classes(annotations, scene);
    let boxes_path = layout.frame_file(scene, frame, FrameFile::Boxes);
    let mut boxes = Vec::new();
    let mut index_of = HashMap::new();
    for bb in schema::sequence::read_boxes(&boxes_path)? {
        let Some(&class) = classes.get(&bb.id.0) else {
            continue;
        };
        if (box_area(&bb) as f64) < DEFAULT_MIN_BOX_AREA {
            continue;
        }
        index_of.insert(bb.id.0, boxes.len());
        boxes.push(FrameBox {
            id: bb.id.0,
            class,
            rect: [bb.x1, bb.y1, bb.x2, bb.y2],
        });
    }
    let relationships = annotations
        .relationships
        .scan(scene)
        .map_or(&[][..], |r| r.relationships.as_slice())
        .iter()
        .filter_map(|r| {
            let predicate = annotations.mapping.predicate_index(&r.predicate)?.0;
            Some((
                *index_of.get(&r.subject.0)?,
                *index_of.get(&r.object.0)?,
                u32::try_from(predicate).ok()?,
            ))
        })
        .collect();
    Ok((boxes, relationships))
}

/// Rasterises the figure over `background` into the PNG at `out` and writes the SVG next to it
/// (the background embedded as JPEG).
fn write_figure(
    figure: &draw::Figure,
    background: RgbImage,
    out: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let font = draw::font()?;
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
        .encode_image(&background)
        .context("encoding the SVG's background")?;
    let href = format!(
        "data:image/jpeg;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&jpeg)
    );
    let mut image = background;
    draw::rasterize(figure, &mut image, &font);
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .context("encoding the PNG")?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    schema::io::write_atomic(out, &png)?;
    let svg_path = out.with_extension("svg");
    schema::io::write_atomic(&svg_path, draw::to_svg(figure, &href, &font).as_bytes())?;
    Ok(vec![out.to_path_buf(), svg_path])
}

/// Runs the command and prints what it wrote.
///
/// # Errors
/// As [`make_figure`].
pub fn run(config: &FigureConfig) -> anyhow::Result<()> {
    let summary = make_figure(config)?;
    let p = summary.pose.translation;
    let forward = summary.pose.rotation.z_axis;
    println!(
        "{}: {} nodes, {} edges{} drawn from camera at ({:.2}, {:.2}, {:.2}) looking ({:.2}, \
         {:.2}, {:.2}); wrote {}",
        config.scene,
        summary.nodes,
        summary.edges,
        if summary.boxes > 0 {
            format!(", {} boxes", summary.boxes)
        } else {
            String::new()
        },
        p.x,
        p.y,
        p.z,
        forward.x,
        forward.y,
        forward.z,
        summary
            .written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" and ")
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scaled_frame_keeps_boxes_on_the_pixels_the_camera_projects_to() {
        // 10 x 8 at 90 degrees: fx = 5, cx = 5, cy = 4; scale 3 gives 30 x 24, fx = 15, cx = 15.
        let k = Intrinsics::from_hfov(10, 8, 90.0);
        let image = RgbImage::new(10, 8);
        let mut boxes = vec![FrameBox {
            id: 1,
            class: 0,
            rect: [2, 3, 4, 5],
        }];
        let (scaled_image, scaled) = scale_frame(&image, &k, &mut boxes, 3);
        assert_eq!(scaled_image.dimensions(), (30, 24));
        assert_eq!((scaled.fx, scaled.cx, scaled.cy), (15.0, 15.0, 12.0));
        // The box covered [2, 5] x [3, 6]; now [6, 15] x [9, 18], inclusive [6, 14] x [9, 17].
        assert_eq!(boxes[0].rect, [6, 9, 14, 17]);
        // A point projecting to pixel position (2, 3) now projects to (6, 9).
        let p = k.unproject(2.0, 3.0, 1.5);
        assert!((scaled.project(p) - glam::DVec2::new(6.0, 9.0)).length() < 1e-12);
    }
}
