//! The 3D view: renders the scene through `renderer` (RGB, depth and instance ids read back from
//! the GPU into a `RenderedFrame`), shows it as an egui texture in one of the four view modes of
//! the published labeller, draws the overlays (boxes, ids, relationship arrows), and picks the
//! object under the cursor from the frame's instance ids.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use egui::{Color32, ColorImage, Pos2, Rect, Sense, Stroke, TextureHandle, TextureOptions, Vec2};
use renderer::RenderedFrame;
use schema::{Intrinsics, Pose};

use annotator_model::AnnotatorState;
use annotator_model::suggestions::MeshSurfaces;
use schema::info_semantic::WorldBox;

/// Horizontal field of view of the view, as ReplicaSSG renders (degrees).
pub const HFOV_DEG: f64 = 90.0;

/// What the 3D view shows (P cycles through them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ViewMode {
    /// Colour.
    #[default]
    Color,
    /// Depth, min-max normalised.
    Depth,
    /// One colour per instance.
    Instances,
    /// Colour with instance boxes, ids and relationship arrows.
    Boxes,
}

impl ViewMode {
    /// The next mode (P).
    #[must_use]
    pub fn next(self) -> Self {
        match self {
            Self::Color => Self::Depth,
            Self::Depth => Self::Instances,
            Self::Instances => Self::Boxes,
            Self::Boxes => Self::Color,
        }
    }
    /// Display name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Color => "Colour",
            Self::Depth => "Depth",
            Self::Instances => "Instances",
            Self::Boxes => "Colour + boxes",
        }
    }
    /// All modes.
    pub const ALL: [Self; 4] = [Self::Color, Self::Depth, Self::Instances, Self::Boxes];
}

/// Builds a renderer for a scene of a dataset (the app calls it on every scene change).
pub type SourceFactory = Box<dyn FnMut(&Path, &str) -> Result<Box<dyn FrameSource>, String>>;

/// Something that renders the open scene from a pose.
pub trait FrameSource {
    /// Renders RGB, depth and instance ids.
    ///
    /// # Errors
    /// A message when rendering fails.
    fn render(
        &mut self,
        world_from_camera: &Pose,
        intrinsics: &Intrinsics,
    ) -> Result<RenderedFrame, String>;
    /// What renders (adapter name), for the status bar.
    fn describe(&self) -> String;
    /// Per-instance boxes from the mesh extents (for objects without an oriented box).
    fn instance_boxes(&self) -> BTreeMap<u32, WorldBox> {
        BTreeMap::new()
    }
    /// Per-instance horizontal surfaces of the mesh (for the suggestions).
    fn instance_surfaces(&self) -> MeshSurfaces {
        MeshSurfaces::new()
    }
}

/// The scene rendered by `renderer::gpu` (its own headless device; frames are read back and
/// shown as an egui texture, so picking reads the same instance ids the user sees).
#[cfg(feature = "gpu")]
pub struct GpuSource {
    ctx: renderer::gpu::GpuContext,
    scene: renderer::gpu::SceneGpu,
    frames: Option<renderer::gpu::FrameRenderer>,
    boxes: BTreeMap<u32, WorldBox>,
    surfaces: MeshSurfaces,
    adapter: String,
}

/// A device to render on: egui's (shared with the window) or `None` for a headless one.
#[cfg(feature = "gpu")]
pub type SharedDevice = Option<(
    renderer::external::wgpu::Device,
    renderer::external::wgpu::Queue,
    renderer::external::wgpu::AdapterInfo,
)>;

#[cfg(feature = "gpu")]
impl GpuSource {
    /// Loads `data/<scene>/habitat/mesh_semantic.ply` (ids, depth) and the colour:
    /// PTex textures on `data/<scene>/mesh.ply` when the scene has them, else `mesh.ply`'s
    /// vertex colours, else the semantic mesh's; uploads them to `device` (or a headless one).
    ///
    /// # Errors
    /// A message naming the file or the GPU problem.
    pub fn load(root: &Path, scene: &str, device: SharedDevice) -> Result<Self, String> {
        use renderer::gpu::{ColorSource, GpuContext, SceneGpu};
        let layout = schema::DatasetLayout::new(root);
        let semantic = renderer::mesh::load_replica_ply(&layout.mesh_semantic_ply(scene))
            .map_err(|e| annotator_model::error_chain(&e))?;
        let color_path = layout.mesh_ply(scene);
        let color = if color_path.exists() {
            Some(
                renderer::mesh::load_replica_ply(&color_path)
                    .map_err(|e| annotator_model::error_chain(&e))?,
            )
        } else {
            None
        };
        let scene_dir = layout.scene_dir(scene);
        let ptex = match &color {
            Some(c) if renderer::ptex::PtexScene::is_available(&scene_dir) => Some(
                renderer::ptex::PtexScene::load(&scene_dir, c)
                    .map_err(|e| annotator_model::error_chain(&e))?,
            ),
            _ => None,
        };
        let ctx = match device {
            Some((device, queue, info)) => GpuContext::from_device(device, queue, info),
            None => GpuContext::new_headless().map_err(|e| annotator_model::error_chain(&e))?,
        };
        let source = match (&ptex, &color) {
            (Some(p), _) => ColorSource::Ptex(p),
            (None, Some(c)) => ColorSource::VertexColors(c),
            (None, None) => ColorSource::VertexColors(&semantic),
        };
        let scene_gpu = SceneGpu::upload(&ctx, &semantic, source)
            .map_err(|e| annotator_model::error_chain(&e))?;
        Ok(Self {
            adapter: ctx.adapter_name().to_owned(),
            boxes: annotator_model::suggestions::mesh_instance_boxes(&semantic),
            surfaces: annotator_model::suggestions::mesh_surfaces(&semantic),
            ctx,
            scene: scene_gpu,
            frames: None,
        })
    }
}

#[cfg(feature = "gpu")]
impl FrameSource for GpuSource {
    fn render(
        &mut self,
        world_from_camera: &Pose,
        intrinsics: &Intrinsics,
    ) -> Result<RenderedFrame, String> {
        use renderer::gpu::{CameraView, FrameRenderer, Outputs};
        let (w, h) = (intrinsics.width, intrinsics.height);
        let fits = self
            .frames
            .as_ref()
            .is_some_and(|f| f.width() == w && f.height() == h);
        if !fits {
            self.frames = Some(
                FrameRenderer::new(&self.ctx, w, h)
                    .map_err(|e| annotator_model::error_chain(&e))?,
            );
        }
        let Some(frames) = self.frames.as_mut() else {
            return Err("no frame renderer".into());
        };
        let view = CameraView::with_habitat_clip(*intrinsics, *world_from_camera);
        frames
            .render(&self.ctx, &self.scene, &view, Outputs::ALL)
            .map_err(|e| annotator_model::error_chain(&e))
    }

    fn describe(&self) -> String {
        self.adapter.clone()
    }

    fn instance_boxes(&self) -> BTreeMap<u32, WorldBox> {
        self.boxes.clone()
    }

    fn instance_surfaces(&self) -> MeshSurfaces {
        self.surfaces.clone()
    }
}

/// Measures the 3D view's frame rate headless: `num_frames` renders (render + readback) of a
/// `width` x `height` view orbiting the scene's centre, then composing each into the Boxes-mode
/// image. Returns (adapter, render fps, render + compose fps).
///
/// # Errors
/// When the scene cannot be loaded or rendered.
#[cfg(feature = "gpu")]
pub fn measure_fps(
    root: &Path,
    scene: &str,
    width: u32,
    height: u32,
    num_frames: u32,
) -> Result<(String, f64, f64), String> {
    let mut source = GpuSource::load(root, scene, None)?;
    let (mut min, mut max) = (
        glam::DVec3::splat(f64::INFINITY),
        glam::DVec3::splat(f64::NEG_INFINITY),
    );
    for b in source.boxes.values() {
        let (a, c) = b.aabb();
        min = min.min(a);
        max = max.max(c);
    }
    let center = if min.x.is_finite() {
        (min + max) * 0.5
    } else {
        glam::DVec3::ZERO
    };
    let radius = if min.x.is_finite() {
        ((max - min).length() * 0.35).max(1.0)
    } else {
        3.0
    };
    let intrinsics = Intrinsics::from_hfov(width, height, HFOV_DEG);
    let mut camera = annotator_model::camera::FlyCamera {
        position: center + glam::DVec3::new(radius, 0.0, 0.3),
        ..annotator_model::camera::FlyCamera::default()
    };
    // One warm-up frame (pipelines, targets).
    source.render(&camera.pose(), &intrinsics)?;
    let mut render_secs = 0.0;
    let mut compose_secs = 0.0;
    for _ in 0..num_frames.max(1) {
        camera.orbit(center, 0.05, 0.0);
        let t = Instant::now();
        let frame = source.render(&camera.pose(), &intrinsics)?;
        render_secs += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let image = compose(
            &frame,
            ViewMode::Boxes,
            Highlight {
                selected: Some(1),
                ..Highlight::default()
            },
        );
        let _boxes = instance_boxes(&frame);
        compose_secs += t.elapsed().as_secs_f64();
        drop(image);
    }
    let n = f64::from(num_frames.max(1));
    Ok((
        source.describe(),
        n / render_secs,
        n / (render_secs + compose_secs),
    ))
}

/// The renderer factory the app uses for each scene (`renderer::gpu`), on egui's device when
/// `render_state` is given (eframe's wgpu backend), else on a headless device.
#[cfg(feature = "gpu")]
#[must_use]
pub fn gpu_factory(render_state: Option<&eframe::egui_wgpu::RenderState>) -> Option<SourceFactory> {
    let shared: SharedDevice =
        render_state.map(|rs| (rs.device.clone(), rs.queue.clone(), rs.adapter.get_info()));
    Some(Box::new(move |root: &std::path::Path, scene: &str| {
        GpuSource::load(root, scene, shared.clone()).map(|s| Box::new(s) as Box<dyn FrameSource>)
    }))
}

/// Without the `gpu` feature there is no renderer: the view says so.
#[cfg(not(feature = "gpu"))]
#[must_use]
pub fn gpu_factory(
    _render_state: Option<&eframe::egui_wgpu::RenderState>,
) -> Option<SourceFactory> {
    None
}

/// A rendered frame's 2D box of one instance (inclusive pixel extremes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Box2d {
    /// Instance id.
    pub id: u32,
    /// Left column.
    pub x1: u32,
    /// Top row.
    pub y1: u32,
    /// Right column.
    pub x2: u32,
    /// Bottom row.
    pub y2: u32,
}

/// Per-instance 2D boxes of an instance image (id 0 left out), sorted by id
/// ([`RenderedFrame::instance_boxes`]).
#[must_use]
pub fn instance_boxes(frame: &RenderedFrame) -> Vec<Box2d> {
    frame
        .instance_boxes()
        .into_iter()
        .filter(|b| b.id.0 != 0)
        .map(|b| Box2d {
            id: b.id.0,
            x1: b.x1,
            y1: b.y1,
            x2: b.x2,
            y2: b.y2,
        })
        .collect()
}

/// A stable, well-spread colour per instance id.
#[must_use]
pub fn instance_color(id: u32) -> [u8; 3] {
    if id == 0 {
        return [0, 0, 0];
    }
    let mut h = id.wrapping_mul(0x9E37_79B9) ^ 0x85EB_CA6B;
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^= h >> 12;
    let [a, b, c, _] = h.to_le_bytes();
    [a | 0x40, b | 0x40, c | 0x40]
}

/// Highlights: selected, subject and object of the draft.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Highlight {
    /// Selected object.
    pub selected: Option<u32>,
    /// Draft subject.
    pub subject: Option<u32>,
    /// Draft object.
    pub object: Option<u32>,
}

fn blend(c: [u8; 3], with: [u8; 3], t: f32) -> [u8; 3] {
    let mix = |a: u8, b: u8| {
        (f32::from(a) * (1.0 - t) + f32::from(b) * t)
            .round()
            .clamp(0.0, 255.0) as u8
    };
    [mix(c[0], with[0]), mix(c[1], with[1]), mix(c[2], with[2])]
}

/// Turns a rendered frame into the image of a view mode, the highlighted objects tinted.
#[must_use]
pub fn compose(frame: &RenderedFrame, mode: ViewMode, highlight: Highlight) -> ColorImage {
    compose_tinted(frame, mode, highlight, &BTreeMap::new())
}

/// As [`compose`], objects in `tints` (and not highlighted) blended 40 % with their tint (the
/// FROSS layer's matched / unmatched colouring).
#[must_use]
pub fn compose_tinted(
    frame: &RenderedFrame,
    mode: ViewMode,
    highlight: Highlight,
    tints: &BTreeMap<u32, [u8; 3]>,
) -> ColorImage {
    let n = (frame.width as usize) * (frame.height as usize);
    let (mut dmin, mut dmax) = (f32::INFINITY, 0.0_f32);
    if mode == ViewMode::Depth {
        for &d in &frame.depth_meters {
            if d > 0.0 {
                dmin = dmin.min(d);
                dmax = dmax.max(d);
            }
        }
    }
    let span = (dmax - dmin).max(1e-6);
    let mut pixels = Vec::with_capacity(n);
    for i in 0..n {
        let id = frame.instance_ids.get(i).copied().unwrap_or(0);
        let rgb = || {
            frame
                .rgb
                .get(3 * i..3 * i + 3)
                .map_or([0, 0, 0], |p| [p[0], p[1], p[2]])
        };
        let mut c = match mode {
            ViewMode::Color | ViewMode::Boxes => rgb(),
            ViewMode::Depth => {
                let d = frame.depth_meters.get(i).copied().unwrap_or(0.0);
                if d > 0.0 {
                    let v = (255.0 * (d - dmin) / span).round().clamp(0.0, 255.0) as u8;
                    [v, v, v]
                } else {
                    [0, 0, 0]
                }
            }
            ViewMode::Instances => instance_color(id),
        };
        if id != 0 {
            if highlight.subject == Some(id) {
                c = blend(c, [255, 140, 0], 0.45);
            } else if highlight.object == Some(id) {
                c = blend(c, [0, 200, 255], 0.45);
            } else if highlight.selected == Some(id) {
                c = blend(c, [255, 255, 0], 0.45);
            } else if let Some(&tint) = tints.get(&id) {
                c = blend(c, tint, 0.4);
            }
        }
        pixels.push(Color32::from_rgb(c[0], c[1], c[2]));
    }
    ColorImage::new([frame.width as usize, frame.height as usize], pixels)
}

/// The 3D view's renderer, last frame and texture.
pub struct Viewport {
    /// The renderer (none: the view shows why).
    pub source: Option<Box<dyn FrameSource>>,
    /// Why there is no renderer, or the last rendering error.
    pub error: Option<String>,
    /// The last rendered frame.
    pub frame: Option<RenderedFrame>,
    /// Pose and intrinsics of the last frame.
    pub frame_camera: Option<(Pose, Intrinsics)>,
    /// 2D boxes of the last frame.
    pub boxes: Vec<Box2d>,
    /// View mode.
    pub mode: ViewMode,
    /// Widest render, in pixels (the view is scaled up beyond).
    pub max_render_width: u32,
    /// The last frame was rendered at reduced resolution (camera moving): repaint once more.
    pub reduced: bool,
    /// Milliseconds of the last renders (render + readback), newest last, at most 60.
    pub render_ms: Vec<f64>,
    /// Per-instance tints of the composed image (the FROSS layer's ground-truth colouring).
    tints: BTreeMap<u32, [u8; 3]>,
    texture: Option<TextureHandle>,
    rendered_key: Option<(Vec<u64>, ViewMode, Highlight)>,
    composed_key: Option<(ViewMode, Highlight)>,
}

impl Viewport {
    /// A view with a renderer (or the reason there is none).
    #[must_use]
    pub fn new(source: Result<Box<dyn FrameSource>, String>) -> Self {
        let (source, error) = match source {
            Ok(s) => (Some(s), None),
            Err(e) => (None, Some(e)),
        };
        Self {
            source,
            error,
            frame: None,
            frame_camera: None,
            boxes: Vec::new(),
            mode: ViewMode::default(),
            max_render_width: 640,
            render_ms: Vec::new(),
            reduced: false,
            tints: BTreeMap::new(),
            texture: None,
            rendered_key: None,
            composed_key: None,
        }
    }

    /// Average frames per second of the renders so far (render + readback only).
    #[must_use]
    pub fn render_fps(&self) -> Option<f64> {
        if self.render_ms.is_empty() {
            return None;
        }
        let avg = self.render_ms.iter().sum::<f64>() / self.render_ms.len() as f64;
        Some(1000.0 / avg.max(1e-6))
    }

    /// Sets the per-instance tints (recomposing the image when they change).
    pub fn set_tints(&mut self, tints: BTreeMap<u32, [u8; 3]>) {
        if tints != self.tints {
            self.tints = tints;
            self.composed_key = None;
        }
    }

    /// Forces a new render (after a scene change).
    pub fn invalidate(&mut self) {
        self.rendered_key = None;
        self.composed_key = None;
        self.frame = None;
    }

    /// Renders if the camera or size changed; returns whether a frame exists.
    pub fn ensure_frame(
        &mut self,
        pose: &Pose,
        size_px: [u32; 2],
        mode: ViewMode,
        highlight: Highlight,
    ) -> bool {
        let Some(source) = self.source.as_mut() else {
            return false;
        };
        // While the camera moves, render at half the width: lavapipe keeps up, and the full
        // resolution comes back on the first still frame.
        let moving = self.frame_camera.is_some_and(|(p, _)| p != *pose);
        let max_width = if moving {
            self.max_render_width / 2
        } else {
            self.max_render_width
        };
        self.reduced = moving;
        let scale = (max_width.max(8) as f32 / size_px[0].max(1) as f32).min(1.0);
        let w = ((size_px[0] as f32 * scale).round() as u32).max(8);
        let h = ((size_px[1] as f32 * scale).round() as u32).max(8);
        let mut key: Vec<u64> = pose
            .rotation
            .to_cols_array()
            .iter()
            .map(|v| v.to_bits())
            .collect();
        key.extend(pose.translation.to_array().iter().map(|v| v.to_bits()));
        key.push(u64::from(w));
        key.push(u64::from(h));
        let same_camera = self.rendered_key.as_ref().is_some_and(|k| k.0 == key);
        if !same_camera || self.frame.is_none() {
            let intrinsics = Intrinsics::from_hfov(w, h, HFOV_DEG);
            let start = Instant::now();
            match source.render(pose, &intrinsics) {
                Ok(frame) => {
                    self.render_ms.push(start.elapsed().as_secs_f64() * 1000.0);
                    if self.render_ms.len() > 60 {
                        self.render_ms.remove(0);
                    }
                    self.boxes = instance_boxes(&frame);
                    self.frame = Some(frame);
                    self.frame_camera = Some((*pose, intrinsics));
                    self.error = None;
                    self.composed_key = None;
                }
                Err(e) => {
                    self.error = Some(e);
                    return false;
                }
            }
            self.rendered_key = Some((key, mode, highlight));
        }
        true
    }

    /// The instance id at a point of the view rectangle (from the last frame).
    #[must_use]
    pub fn id_at(&self, rect: Rect, pos: Pos2) -> Option<u32> {
        let frame = self.frame.as_ref()?;
        let local = (pos - rect.min) / rect.size();
        if !(0.0..1.0).contains(&local.x) || !(0.0..1.0).contains(&local.y) {
            return None;
        }
        let x = ((local.x * frame.width as f32) as u32).min(frame.width.saturating_sub(1));
        let y = ((local.y * frame.height as f32) as u32).min(frame.height.saturating_sub(1));
        frame
            .instance_ids
            .get((y * frame.width + x) as usize)
            .copied()
    }

    /// Shows the last frame in `rect` in the current mode (updating the texture when needed).
    pub fn paint(&mut self, ui: &egui::Ui, rect: Rect, highlight: Highlight) {
        let Some(frame) = self.frame.as_ref() else {
            return;
        };
        let key = (self.mode, highlight);
        if self.composed_key != Some(key) || self.texture.is_none() {
            let image = compose_tinted(frame, self.mode, highlight, &self.tints);
            match self.texture.as_mut() {
                Some(t) => t.set(image, TextureOptions::LINEAR),
                None => {
                    self.texture = Some(ui.ctx().load_texture(
                        "3d-view",
                        image,
                        TextureOptions::LINEAR,
                    ))
                }
            }
            self.composed_key = Some(key);
        }
        if let Some(t) = &self.texture {
            ui.painter().image(
                t.id(),
                rect,
                Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                Color32::WHITE,
            );
        }
    }

    /// Draws boxes, `id: vg (replica)` labels and relationship arrows (Boxes mode), like the
    /// published labeller: an arrow from subject to object when both are visible.
    pub fn paint_overlays(&self, ui: &egui::Ui, rect: Rect, state: &AnnotatorState) {
        let Some(frame) = self.frame.as_ref() else {
            return;
        };
        let sx = rect.width() / frame.width.max(1) as f32;
        let sy = rect.height() / frame.height.max(1) as f32;
        let to_screen =
            |x: u32, y: u32| Pos2::new(rect.min.x + x as f32 * sx, rect.min.y + y as f32 * sy);
        let painter = ui.painter_at(rect);
        let find = |id: u32| self.boxes.iter().find(|b| b.id == id);
        for b in &self.boxes {
            if state.vg_class(b.id).is_none() {
                continue;
            }
            let [r, g, bl] = instance_color(b.id);
            let color = Color32::from_rgb(r, g, bl);
            let min = to_screen(b.x1, b.y1);
            let max = to_screen(b.x2 + 1, b.y2 + 1);
            painter.rect_stroke(
                Rect::from_min_max(min, max),
                0.0,
                Stroke::new(1.5, color),
                egui::StrokeKind::Inside,
            );
            painter.text(
                min + Vec2::new(2.0, 1.0),
                egui::Align2::LEFT_TOP,
                state.object_label(b.id),
                egui::FontId::proportional(11.0),
                color,
            );
        }
        // With an object selected, only its relationships (less clutter); arrows run from the
        // subject's box centre to the object's.
        let selected = state.selected;
        for t in state.scene_relationships() {
            if selected.is_some_and(|id| t.subject.0 != id && t.object.0 != id) {
                continue;
            }
            let (Some(a), Some(b)) = (find(t.subject.0), find(t.object.0)) else {
                continue;
            };
            let centre = |b: &Box2d| to_screen(b.x1 + (b.x2 - b.x1) / 2, b.y1 + (b.y2 - b.y1) / 2);
            let from = centre(a);
            let to = centre(b);
            painter.arrow(
                from,
                to - from,
                Stroke::new(1.5, Color32::from_rgb(255, 80, 80)),
            );
            painter.text(
                from + (to - from) * 0.5,
                egui::Align2::CENTER_CENTER,
                &t.predicate,
                egui::FontId::proportional(11.0),
                Color32::from_rgb(255, 200, 200),
            );
        }
    }
}

/// Allocates the 3D view's rectangle (queryable as "3D viewport" in tests).
pub fn allocate_view(ui: &mut egui::Ui) -> (Rect, egui::Response) {
    let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "3D viewport"));
    (rect, response)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> RenderedFrame {
        // 4 x 2: ids 0 0 7 7 / 0 9 9 7
        RenderedFrame {
            width: 4,
            height: 2,
            rgb: vec![10; 24],
            depth_meters: vec![0.0, 1.0, 2.0, 3.0, 0.0, 1.0, 1.0, 3.0],
            instance_ids: vec![0, 0, 7, 7, 0, 9, 9, 7],
        }
    }

    #[test]
    fn boxes_of_instances() {
        assert_eq!(
            instance_boxes(&frame()),
            vec![
                Box2d {
                    id: 7,
                    x1: 2,
                    y1: 0,
                    x2: 3,
                    y2: 1
                },
                Box2d {
                    id: 9,
                    x1: 1,
                    y1: 1,
                    x2: 2,
                    y2: 1
                }
            ]
        );
    }

    #[test]
    fn depth_is_min_max_normalised_and_highlight_tints() {
        let img = compose(&frame(), ViewMode::Depth, Highlight::default());
        // depth 1 -> 0, 2 -> 128 (127.5 rounded), 3 -> 255, 0 -> black.
        assert_eq!(img.pixels[1], Color32::from_rgb(0, 0, 0));
        assert_eq!(img.pixels[2], Color32::from_rgb(128, 128, 128));
        assert_eq!(img.pixels[3], Color32::from_rgb(255, 255, 255));
        let img = compose(
            &frame(),
            ViewMode::Color,
            Highlight {
                selected: Some(9),
                ..Highlight::default()
            },
        );
        // 10 * 0.55 + 255 * 0.45 = 120.25 -> 120 in red and green, 10 * 0.55 = 5.5 -> 6 in blue.
        assert_eq!(img.pixels[5], Color32::from_rgb(120, 120, 6));
        assert_eq!(img.pixels[2], Color32::from_rgb(10, 10, 10));
    }
}
