//! The 3D view on a real GPU adapter (lavapipe in CI: `apt-get install mesa-vulkan-drivers
//! libvulkan1`): picking by clicking reads the instance id rendered by `renderer::gpu`, hovering
//! names the object, and two small image snapshots of the view.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::path::Path;

use annotator::AnnotatorApp;
use annotator::model::camera::{FlyCamera, project};
use annotator::viewport::{ViewMode, gpu_factory};
use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use glam::DVec3;

fn tiny() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mapping = annotator::model::testing::published_mapping_json().unwrap();
    annotator::model::testing::write_tiny_dataset(dir.path(), &mapping).unwrap();
    annotator::model::testing::write_tiny_meshes(dir.path(), "tiny").unwrap();
    dir
}

/// A camera in front of the table, looking at the book from above.
fn camera() -> FlyCamera {
    let mut c = FlyCamera {
        position: DVec3::new(0.6, -1.2, 1.5),
        yaw_rad: 0.0,
        pitch_rad: 0.0,
    };
    c.look_at(DVec3::new(0.6, 0.4, 0.6));
    c
}

/// Where a world point appears on screen in the last rendered frame of the view.
fn screen_pos(h: &Harness<'_, AnnotatorApp>, point: DVec3) -> Pos2 {
    let rect = h.get_by_label("3D viewport").rect();
    let (pose, k) = h
        .state()
        .viewport
        .frame_camera
        .expect("a frame was rendered");
    let px = project(&pose, &k, point).expect("in front of the camera");
    Pos2::new(
        rect.min.x + (px.x / f64::from(k.width)) as f32 * rect.width(),
        rect.min.y + (px.y / f64::from(k.height)) as f32 * rect.height(),
    )
}

fn click_at(h: &mut Harness<'_, AnnotatorApp>, pos: Pos2) {
    h.hover_at(pos);
    h.run();
    for pressed in [true, false] {
        h.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
    }
    h.run();
}

#[test]
fn clicking_in_the_view_picks_the_object_under_the_cursor() {
    let dir = tiny();
    let root = dir.path().to_owned();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .wgpu()
        .build_eframe(|cc| {
            AnnotatorApp::new(
                &root,
                Some("tiny"),
                gpu_factory(cc.wgpu_render_state.as_ref()),
                400,
            )
        });
    assert!(
        h.state().viewport.source.is_some(),
        "renderer: {:?}",
        h.state().viewport.error
    );
    h.state_mut().camera = camera();
    h.run();
    // The book's top centre, then the table's front face centre.
    let book = screen_pos(&h, DVec3::new(0.54, 0.34, 0.86));
    let table = screen_pos(&h, DVec3::new(0.6, 0.0, 0.4));
    h.hover_at(book);
    h.run();
    assert!(
        h.get_all_by_label_contains("Replica: book")
            .next()
            .is_some(),
        "hover names the object"
    );
    click_at(&mut h, book);
    click_at(&mut h, table);
    let draft = h.state().state.as_ref().unwrap().draft.clone();
    assert_eq!(
        (draft.subject, draft.object),
        (Some(2), Some(1)),
        "picked ids"
    );
    // Then type the predicate and Enter: a relationship made with mouse and keyboard only.
    h.get_by_label("Predicate").type_text("on");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    let rels: Vec<String> = h
        .state()
        .state
        .as_ref()
        .unwrap()
        .scene_relationships()
        .iter()
        .map(schema::Relationship::text)
        .collect();
    assert_eq!(rels, vec!["2 on 1"]);
    // The background is the floor (id 0), and missing geometry reads 0 too.
    let fps = h.state().viewport.render_fps().unwrap();
    eprintln!(
        "render + readback on {}: {fps:.1} fps",
        h.state().viewport.source.as_ref().unwrap().describe()
    );
}

fn snapshot_harness(dir: &Path, mode: ViewMode) -> Harness<'static, AnnotatorApp> {
    let mut app = AnnotatorApp::new(dir, Some("tiny"), gpu_factory(None), 192);
    app.camera = camera();
    app.viewport.mode = mode;
    Harness::builder()
        .with_size(egui::vec2(192.0, 128.0))
        .with_render_cursor(false)
        .wgpu()
        .build_ui_state(|ui, app: &mut AnnotatorApp| app.view_only_ui(ui), app)
}

#[test]
fn view_instances_snapshot() {
    let dir = tiny();
    let mut h = snapshot_harness(dir.path(), ViewMode::Instances);
    h.run();
    h.snapshot("view_instances");
}

#[test]
fn view_boxes_snapshot_with_selection() {
    let dir = tiny();
    let mut h = snapshot_harness(dir.path(), ViewMode::Boxes);
    h.state_mut()
        .state
        .as_mut()
        .unwrap()
        .add_relationship(2, "on", 1)
        .unwrap();
    h.state_mut().state.as_mut().unwrap().pick(2);
    h.run();
    h.snapshot("view_boxes");
}

/// The FROSS layer drawn over the rendered view: each node's dot lands on the pixel where its
/// mean projects through the frame's camera (`camera::project`, i.e. `Pose::camera_point` and
/// `Intrinsics::project_in_front`), in the node's class colour (`renderer::overlay`).
#[test]
fn fross_nodes_are_drawn_where_their_means_project() {
    use annotator::model::fross_layer::LayerGraph;
    use schema::predictions::{PredictedNode, ScenePredictions};
    let dir = tiny();
    let mut h = snapshot_harness(dir.path(), ViewMode::Color);
    let node = |id: u64, class: u32, mean: [f64; 3]| PredictedNode {
        id,
        class,
        mean,
        covariance: [[0.004, 0.0, 0.0], [0.0, 0.004, 0.0], [0.0, 0.0, 0.002]],
        weight: 1.0,
        detections: 1,
        points: Vec::new(),
        class_scores: None,
    };
    // On the table top and beside the chair (both in view of `camera()`).
    let means = [[0.3, 0.4, 0.76], [1.0, 0.2, 0.5]];
    h.state_mut().fross.set_graph(LayerGraph {
        predictions: ScenePredictions {
            scene: "tiny".into(),
            frames: 1,
            nodes: vec![node(1, 5, means[0]), node(2, 9, means[1])],
            edges: Vec::new(),
        },
        classes: vec!["c".into(); 10],
        predicates: Vec::new(),
        source: "test".into(),
    });
    h.state_mut().fross.show_edges = false;
    h.run();
    let image = h.render().expect("renders on the adapter");
    let ppp = h.ctx.pixels_per_point();
    let rect = h.get_by_label("3D viewport").rect();
    let (pose, k) = h.state().viewport.frame_camera.expect("a frame");
    for (mean, class) in means.iter().zip([5, 9]) {
        let px = project(&pose, &k, DVec3::from_array(*mean)).expect("in front");
        let at = Pos2::new(
            rect.min.x + (px.x / f64::from(k.width)) as f32 * rect.width(),
            rect.min.y + (px.y / f64::from(k.height)) as f32 * rect.height(),
        );
        let (x, y) = ((at.x * ppp) as u32, (at.y * ppp) as u32);
        let pixel = image.get_pixel(x, y).0;
        let expected = renderer::overlay::class_color(class);
        for c in 0..3 {
            assert!(
                pixel[c].abs_diff(expected[c]) <= 12,
                "node of class {class} at {at:?}: pixel {pixel:?}, expected {expected:?}"
            );
        }
    }
}
