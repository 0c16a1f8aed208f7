//! The eframe application: screens (error, scene picker, annotation), global shortcuts, the
//! camera, and the layout of the panels.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use egui::{Key, KeyboardShortcut, Modifiers};

use annotator_model::AnnotatorState;
use annotator_model::camera::FlyCamera;
use annotator_model::fross_layer::FrossLayer;

use crate::panels::{self, Preview, Tab, UiState};
use crate::viewport::{HFOV_DEG, Highlight, SourceFactory, Viewport};

/// Which screen is shown.
#[derive(Debug)]
pub enum Screen {
    /// The dataset could not be opened.
    Error(String),
    /// Choose a scene.
    Picker,
    /// Annotate the open scene.
    Annotate,
}

/// The annotator application.
pub struct AnnotatorApp {
    /// The screen shown.
    pub screen: Screen,
    /// The dataset (None when it could not be opened).
    pub state: Option<AnnotatorState>,
    /// UI state.
    pub ui: UiState,
    /// The camera.
    pub camera: FlyCamera,
    /// The 3D view.
    pub viewport: Viewport,
    factory: Option<SourceFactory>,
    last_disk_check: Option<Instant>,
    /// When the frames of the last second were drawn (for the UI frame rate).
    pub frame_times: std::collections::VecDeque<Instant>,
    /// Widest 3D render in pixels.
    pub max_render_width: u32,
    /// The FROSS layer of the open scene.
    pub fross: FrossLayer,
}

impl AnnotatorApp {
    /// Opens `root` (and `scene`, when given). Errors become the error screen.
    #[must_use]
    pub fn new(
        root: &Path,
        scene: Option<&str>,
        factory: Option<SourceFactory>,
        max_render_width: u32,
    ) -> Self {
        let mut app = Self {
            screen: Screen::Picker,
            state: None,
            ui: UiState {
                dataset_text: root.display().to_string(),
                ..UiState::default()
            },
            camera: FlyCamera::default(),
            viewport: Viewport::new(Err("no scene open".into())),
            factory,
            last_disk_check: None,
            frame_times: std::collections::VecDeque::new(),
            max_render_width,
            fross: FrossLayer::new(),
        };
        app.open_dataset(root, scene);
        app
    }

    /// Opens a dataset root.
    pub fn open_dataset(&mut self, root: &Path, scene: Option<&str>) {
        // Release the journal lock of the dataset open before, so that its unsaved edits are
        // recovered (its journal is not taken over while it is locked).
        self.state = None;
        match AnnotatorState::open(root) {
            Ok(state) => {
                self.state = Some(state);
                self.screen = Screen::Picker;
                if let Some(scene) = scene {
                    self.open_scene(scene);
                }
            }
            Err(e) => {
                self.state = None;
                self.screen = Screen::Error(annotator_model::error_chain(&e));
            }
        }
    }

    /// Opens a scene: state, renderer, camera placed to see it.
    pub fn open_scene(&mut self, scene: &str) {
        let Some(state) = self.state.as_mut() else {
            return;
        };
        if let Err(e) = state.open_scene(scene) {
            self.screen = Screen::Error(annotator_model::error_chain(&e));
            return;
        }
        self.screen = Screen::Annotate;
        let root = state.root().to_owned();
        let source = match self.factory.as_mut() {
            Some(f) => f(&root, scene),
            None => Err("no renderer in this build".into()),
        };
        if let Ok(s) = &source {
            state.add_mesh_geometry(s.instance_boxes(), s.instance_surfaces());
        }
        self.viewport = Viewport::new(source);
        self.viewport.max_render_width = self.max_render_width;
        self.ui.preview = None;
        if let Some(run) = &self.fross.run {
            run.cancel();
        }
        self.fross = FrossLayer::new();
        // Start at the first keyframe, else looking at the scene's boxes from outside.
        let first_keyframe = state
            .keyframes()
            .first()
            .and_then(renderer::trajectory::pose_from_keyframe);
        if let Some(pose) = first_keyframe {
            self.camera = FlyCamera::from_pose(&pose);
        } else if let Some(scene) = &state.scene
            && !scene.boxes.is_empty()
        {
            let mut min = glam::DVec3::splat(f64::INFINITY);
            let mut max = glam::DVec3::splat(f64::NEG_INFINITY);
            for b in scene.boxes.values() {
                let (a, c) = b.aabb();
                min = min.min(a);
                max = max.max(c);
            }
            let center = (min + max) * 0.5;
            let radius = ((max - min).length() * 0.5).max(0.5);
            self.camera = FlyCamera {
                position: center + glam::DVec3::new(-radius * 0.6, -radius * 1.2, radius * 0.8),
                ..FlyCamera::default()
            };
            self.camera.frame(center, radius, HFOV_DEG.to_radians());
        }
    }

    /// Moves the camera to look at an object (F, or the objects panel's button).
    pub fn look_at_object(&mut self, id: u32) {
        let Some(b) = self
            .state
            .as_ref()
            .and_then(|s| s.scene.as_ref())
            .and_then(|s| s.boxes.get(&id))
            .copied()
        else {
            return;
        };
        self.camera.frame(
            b.center,
            b.half_extents.length().max(0.1),
            HFOV_DEG.to_radians(),
        );
    }

    fn highlight(&self) -> Highlight {
        self.state
            .as_ref()
            .map_or_else(Highlight::default, |s| Highlight {
                selected: s.selected,
                subject: s.draft.subject,
                object: s.draft.object,
            })
    }

    /// Global shortcuts (not while a text field has focus, except the Ctrl ones).
    fn shortcuts(&mut self, ctx: &egui::Context) {
        let redo = KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
        let redo_y = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);
        let undo = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
        let (do_redo, do_undo) = ctx.input_mut(|i| {
            let r = i.consume_shortcut(&redo) || i.consume_shortcut(&redo_y);
            (r, !r && i.consume_shortcut(&undo))
        });
        if let Some(state) = self.state.as_mut() {
            if do_redo {
                state.redo();
            } else if do_undo {
                state.undo();
            }
        }
        if ctx.input(|i| i.key_pressed(Key::F1)) {
            self.ui.show_help = !self.ui.show_help;
        }
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed = |k: Key| ctx.input(|i| i.key_pressed(k) && !i.modifiers.command);
        if pressed(Key::Questionmark) || pressed(Key::H) {
            self.ui.show_help = !self.ui.show_help;
        }
        if pressed(Key::Escape) {
            if self.ui.show_help {
                self.ui.show_help = false;
            } else if let Some(s) = self.state.as_mut() {
                s.draft = annotator_model::state::Draft::default();
                s.selected = None;
            }
        }
        if !matches!(self.screen, Screen::Annotate) {
            return;
        }
        if pressed(Key::P) {
            self.viewport.mode = self.viewport.mode.next();
        }
        if pressed(Key::K)
            && let Some(s) = self.state.as_mut()
        {
            s.add_keyframe(&self.camera.pose());
        }
        if pressed(Key::F)
            && let Some(id) = self.state.as_ref().and_then(|s| s.selected)
        {
            self.look_at_object(id);
        }
        if pressed(Key::E) {
            self.ui.tab = Tab::Relationships;
            self.ui.focus_predicate = true;
        }
        if pressed(Key::Slash) {
            self.ui.focus_object_search = true;
        }
        if pressed(Key::Enter)
            && let Some(s) = self.state.as_mut()
        {
            let _refusal_shown_in_status = s.apply_draft();
        }
        if let Some(s) = self.state.as_mut() {
            let cursor = self
                .ui
                .suggestion_cursor
                .min(s.suggestions.len().saturating_sub(1));
            // Only where the highlighted suggestion is visible.
            let on_suggestions = self.ui.tab == Tab::Suggestions;
            if on_suggestions && pressed(Key::Y) && !s.suggestions.is_empty() {
                let _refusal_shown_in_status = s.accept_suggestion(cursor);
            }
            if on_suggestions && pressed(Key::N) && !s.suggestions.is_empty() {
                s.reject_suggestion(cursor);
            }
            if pressed(Key::C) {
                if let Some(sug) = s.suggestions.get(cursor).cloned()
                    && self.ui.tab == Tab::Suggestions
                {
                    s.mark_considered(sug.subject, sug.object, true);
                } else if let (Some(a), Some(b)) = (s.draft.subject, s.draft.object) {
                    s.mark_considered(a, b, true);
                }
            }
        }
        self.fly(ctx);
    }

    /// W A S D Z X and the arrow keys, held; Shift is faster.
    fn fly(&mut self, ctx: &egui::Context) {
        let (dt, fast, keys) = ctx.input(|i| {
            let k = |key| if i.key_down(key) { 1.0 } else { 0.0 };
            (
                f64::from(i.stable_dt.min(0.1)),
                i.modifiers.shift,
                [
                    k(Key::W) - k(Key::S),
                    k(Key::D) - k(Key::A),
                    k(Key::Z) - k(Key::X),
                    k(Key::ArrowLeft) - k(Key::ArrowRight),
                    k(Key::ArrowUp) - k(Key::ArrowDown),
                ],
            )
        });
        if keys.iter().all(|v| *v == 0.0) {
            return;
        }
        self.ui.preview = None;
        let speed_mps = if fast { 3.0 } else { 1.0 };
        let turn_rad_per_s = 1.5;
        self.camera.translate(
            keys[0] * speed_mps * dt,
            keys[1] * speed_mps * dt,
            keys[2] * speed_mps * dt,
        );
        self.camera
            .rotate(keys[3] * turn_rad_per_s * dt, keys[4] * turn_rad_per_s * dt);
        ctx.request_repaint();
    }

    /// Plays the path preview one step.
    fn advance_preview(&mut self, ctx: &egui::Context) {
        let Some(p) = self.ui.preview.as_mut() else {
            return;
        };
        if let Some(pose) = p.poses.get(p.index) {
            self.camera = FlyCamera::from_pose(pose);
            p.index += p.step.max(1);
            ctx.request_repaint();
        } else {
            self.ui.preview = None;
        }
    }

    /// Checks every two seconds whether another program changed the files.
    fn poll_disk(&mut self) {
        let due = self
            .last_disk_check
            .is_none_or(|t| t.elapsed() > Duration::from_secs(2));
        if due {
            self.last_disk_check = Some(Instant::now());
            if let Some(s) = self.state.as_mut() {
                s.check_disk();
                s.save_pending();
            }
        }
    }

    /// Draws the whole UI (used by `eframe::App::ui` and by the tests).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let now = Instant::now();
        self.frame_times.push_back(now);
        while self
            .frame_times
            .front()
            .is_some_and(|t| now.duration_since(*t) > Duration::from_secs(1))
        {
            self.frame_times.pop_front();
        }
        self.shortcuts(&ctx);
        self.advance_preview(&ctx);
        self.poll_disk();
        match &self.screen {
            Screen::Error(message) => {
                let message = message.clone();
                if let Some(path) =
                    panels::picker::error_ui(ui, &message, &mut self.ui.dataset_text)
                {
                    self.open_dataset(&PathBuf::from(path), None);
                }
            }
            Screen::Picker => {
                if let Some(scene) = self
                    .state
                    .as_ref()
                    .and_then(|s| panels::picker::scene_picker_ui(ui, s))
                {
                    self.open_scene(&scene);
                }
            }
            Screen::Annotate => self.annotate_ui(ui),
        }
        if self.ui.show_help {
            panels::help::help_ui(&ctx, &mut self.ui.show_help);
        }
    }

    /// Collects a finished FROSS run and re-evaluates the layer after annotation changes.
    fn update_fross(&mut self, ctx: &egui::Context) {
        if self.fross.poll() {
            ctx.request_repaint();
        }
        if let Some(state) = self.state.as_ref()
            && let Some(scene) = state.scene_name()
        {
            self.fross.refresh_evaluation(
                &state.layout,
                scene,
                &state.docs.mapping,
                state.objects.as_ref(),
                state.scene_relationships(),
            );
        }
        self.viewport
            .set_tints(crate::fross_view::truth_tints(&self.fross));
    }

    fn annotate_ui(&mut self, ui: &mut egui::Ui) {
        self.update_fross(ui.ctx());
        let Some(state) = self.state.as_mut() else {
            return;
        };
        let mut action = panels::Action::None;
        egui::Panel::top("top_bar").show(ui, |ui| {
            action = panels::status::top_bar_ui(ui, state, &mut self.viewport.mode, &mut self.ui);
        });
        egui::Panel::bottom("status_bar").show(ui, |ui| {
            panels::status::status_bar_ui(
                ui,
                state,
                &self.viewport,
                &self.camera,
                self.frame_times.len(),
            );
        });
        egui::Panel::left("objects")
            .resizable(true)
            .default_size(300.0)
            .show(ui, |ui| {
                let a = panels::objects::objects_ui(ui, state, &mut self.ui);
                if !matches!(a, panels::Action::None) {
                    action = a;
                }
            });
        egui::Panel::right("tools")
            .resizable(true)
            .default_size(380.0)
            .show(ui, |ui| {
                let a = panels::tools_ui(ui, state, &mut self.ui, &self.camera, &mut self.fross);
                if !matches!(a, panels::Action::None) {
                    action = a;
                }
            });
        egui::CentralPanel::default().show(ui, |ui| {
            self.view_ui(ui);
        });
        if let Some(state) = self.state.as_mut() {
            panels::status::conflict_ui(ui.ctx(), state);
            panels::status::recovered_ui(ui.ctx(), state);
        }
        match action {
            panels::Action::None => {}
            panels::Action::OpenScene(s) => self.open_scene(&s),
            panels::Action::ShowPicker => self.screen = Screen::Picker,
            panels::Action::LookAt(id) => self.look_at_object(id),
            panels::Action::Select(id) => {
                if let Some(state) = self.state.as_mut() {
                    state.selected = Some(id);
                }
            }
            panels::Action::JumpTo(pose) => {
                self.ui.preview = None;
                self.camera = FlyCamera::from_pose(&pose);
            }
            panels::Action::Preview(poses) => {
                let step = (poses.len() / 300).max(1);
                self.ui.preview = Some(Preview {
                    poses,
                    index: 0,
                    step,
                });
            }
        }
    }

    /// Only the 3D view with its shortcuts (for small image snapshots).
    pub fn view_only_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.shortcuts(&ctx);
        self.update_fross(&ctx);
        self.view_ui(ui);
    }

    fn view_ui(&mut self, ui: &mut egui::Ui) {
        let (rect, response) = crate::viewport::allocate_view(ui);
        let ppp = ui.ctx().pixels_per_point();
        let size = [
            (rect.width() * ppp).round() as u32,
            (rect.height() * ppp).round() as u32,
        ];
        let highlight = self.highlight();
        let pose = self.camera.pose();
        let have = self
            .viewport
            .ensure_frame(&pose, size, self.viewport.mode, highlight);
        if self.viewport.reduced {
            ui.ctx().request_repaint();
        }
        ui.painter()
            .rect_filled(rect, 0.0, egui::Color32::from_gray(20));
        if have {
            self.viewport.paint(ui, rect, highlight);
            if self.viewport.mode == crate::viewport::ViewMode::Boxes
                && let Some(state) = self.state.as_ref()
            {
                self.viewport.paint_overlays(ui, rect, state);
            }
        } else {
            let text = self
                .viewport
                .error
                .clone()
                .unwrap_or_else(|| "rendering...".into());
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                format!("3D view unavailable: {text}"),
                egui::FontId::proportional(14.0),
                egui::Color32::LIGHT_GRAY,
            );
        }
        if self.fross.graph.is_some()
            && let Some(state) = self.state.as_ref()
        {
            // The camera of the frame shown (its resolution), else the view's own.
            let (pose, intrinsics) = match self.viewport.frame_camera {
                Some(camera) if have => camera,
                _ => (
                    pose,
                    schema::Intrinsics::from_hfov(size[0].max(1), size[1].max(1), HFOV_DEG),
                ),
            };
            let view = crate::fross_view::ViewMapping {
                pose,
                intrinsics,
                rect,
            };
            crate::fross_view::paint_fross(&ui.painter_at(rect), &view, &self.fross, state);
        }
        // Camera: left drag looks around, right drag orbits the selection, wheel moves.
        let delta = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Primary) && delta != egui::Vec2::ZERO {
            self.ui.preview = None;
            self.camera
                .rotate(-f64::from(delta.x) * 0.005, -f64::from(delta.y) * 0.005);
        }
        if (response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle))
            && delta != egui::Vec2::ZERO
        {
            self.ui.preview = None;
            let target = self
                .state
                .as_ref()
                .and_then(|s| {
                    s.selected
                        .and_then(|id| s.scene.as_ref()?.boxes.get(&id).map(|b| b.center))
                })
                .unwrap_or_else(|| self.camera.position + self.camera.forward() * 2.0);
            self.camera.orbit(
                target,
                f64::from(delta.x) * 0.008,
                f64::from(delta.y) * 0.008,
            );
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.dolly(f64::from(scroll) * 0.01);
            }
        }
        if response.clicked()
            && let Some(pos) = response.interact_pointer_pos()
            && let Some(id) = self.viewport.id_at(rect, pos)
            && let Some(state) = self.state.as_mut()
        {
            state.pick(id);
            if id != 0 {
                self.ui.focus_predicate = state.draft.object.is_some();
            }
        }
        if let Some(pos) = response.hover_pos()
            && let Some(id) = self.viewport.id_at(rect, pos)
            && id != 0
            && let Some(state) = self.state.as_ref()
        {
            let text = format!(
                "id {id}\nReplica: {}\nVisual Genome: {}",
                state.replica_class(id),
                state.vg_class(id).unwrap_or("unknown")
            );
            egui::Tooltip::always_open(
                ui.ctx().clone(),
                ui.layer_id(),
                egui::Id::unique("hover_id"),
                egui::PopupAnchor::Pointer,
            )
            .show(|ui| ui.label(text));
        }
    }
}

impl eframe::App for AnnotatorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    fn on_exit(&mut self) {
        if let Some(s) = self.state.as_mut() {
            s.save_pending();
        }
    }
}
