//! GPU renderer tests on lavapipe (or any adapter): analytic scenes with exactly known depth and
//! instance boxes, the pixel convention, buffer splitting, pipelining, the PTex fetch against
//! the CPU reference, and golden images computed by an independent Python ray caster.
//!
//! A missing adapter fails these tests with the install hint (`apt-get install
//! mesa-vulkan-drivers`); they never skip.
#![expect(
    clippy::unwrap_used,
    reason = "test helpers unwrap on fixtures they build themselves"
)]

use std::path::PathBuf;
use std::sync::OnceLock;

use glam::{DMat3, DVec3, Vec3};
use renderer::CpuMesh;
use renderer::gpu::{
    AdapterPreference, CameraView, ColorSource, FrameRenderer, GpuContext, Outputs, RenderError,
    SceneGpu, UploadOptions,
};
use renderer::ptex::{PtexAtlas, PtexScene, ToneMapping};
use renderer::raster::{CpuRenderer, CpuScene};
use schema::{Intrinsics, Pose};

fn ctx() -> &'static GpuContext {
    static CTX: OnceLock<GpuContext> = OnceLock::new();
    CTX.get_or_init(|| {
        GpuContext::new_headless_with(AdapterPreference::Cpu)
            .unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"))
    })
}

/// A mesh of quads given in camera coordinates, mapped to the world by `pose`.
#[derive(Default)]
struct MeshBuilder {
    mesh: CpuMesh,
}

impl MeshBuilder {
    fn quad(&mut self, pose: &Pose, corners_in_camera: [DVec3; 4], colors: [[u8; 3]; 4], id: u32) {
        let base = self.mesh.positions.len() as u32;
        for (c, color) in corners_in_camera.iter().zip(colors) {
            self.mesh.positions.push(pose.transform_point(*c).as_vec3());
            self.mesh.normals.push(Vec3::Z);
            self.mesh.colors.push(color);
        }
        let face = self.mesh.num_source_faces;
        self.mesh.triangles.push([base, base + 1, base + 2]);
        self.mesh.triangles.push([base, base + 2, base + 3]);
        self.mesh.triangle_instance_ids.extend([id, id]);
        self.mesh.triangle_source_faces.extend([face, face]);
        self.mesh.num_source_faces += 1;
    }

    /// A rectangle at camera depth `z` covering continuous pixel ranges `u0..u1`, `v0..v1`.
    fn rect_px(
        &mut self,
        pose: &Pose,
        k: &Intrinsics,
        (u0, u1): (f64, f64),
        (v0, v1): (f64, f64),
        z: f64,
        id: u32,
    ) {
        let x = |u: f64| (u - k.cx) / k.fx * z;
        let y = |v: f64| (v - k.cy) / k.fy * z;
        let c = [
            DVec3::new(x(u0), y(v0), z),
            DVec3::new(x(u1), y(v0), z),
            DVec3::new(x(u1), y(v1), z),
            DVec3::new(x(u0), y(v1), z),
        ];
        self.quad(pose, c, [[id as u8; 3]; 4], id);
    }
}

/// The Replica convention for an un-rotated habitat agent: optical axis = world +Y, image down =
/// world -Z (`docs/replica-format.md` 5.3), translated off the origin.
fn replica_pose() -> Pose {
    Pose {
        rotation: DMat3::from_cols(DVec3::X, DVec3::new(0.0, 0.0, -1.0), DVec3::Y),
        translation: DVec3::new(0.3, -1.0, 1.2),
    }
}

/// Intrinsics of a 90 degree horizontal field of view, written out exactly: f = width / 2
/// (independent of `Intrinsics::from_hfov`, which the test below checks against it).
fn hfov_90(width: u32, height: u32) -> Intrinsics {
    Intrinsics {
        width,
        height,
        fx: f64::from(width) / 2.0,
        fy: f64::from(width) / 2.0,
        cx: f64::from(width) / 2.0,
        cy: f64::from(height) / 2.0,
    }
}

/// A scene on both renderers: every `render` below renders it on the GPU and with the CPU
/// rasteriser and checks that the two agree.
struct Both {
    gpu: SceneGpu,
    cpu: CpuScene,
}

fn upload(mesh: &CpuMesh, color: ColorSource<'_>) -> Result<Both, RenderError> {
    upload_with(mesh, color, &UploadOptions::default())
}

fn upload_with(
    mesh: &CpuMesh,
    color: ColorSource<'_>,
    options: &UploadOptions,
) -> Result<Both, RenderError> {
    Ok(Both {
        gpu: SceneGpu::upload_with(ctx(), mesh, color, options)?,
        cpu: CpuScene::with_tone_mapping(mesh, color, options.tone_mapping)?,
    })
}

/// Renders on the GPU and on the CPU, asserts that they agree ([`assert_agree`]) and returns
/// the GPU frame.
fn render(scene: &Both, view: &CameraView, outputs: Outputs) -> renderer::RenderedFrame {
    let (gpu, cpu) = render_both(scene, view, outputs);
    assert_agree(&gpu, &cpu, 0);
    gpu
}

fn render_both(
    scene: &Both,
    view: &CameraView,
    outputs: Outputs,
) -> (renderer::RenderedFrame, renderer::RenderedFrame) {
    let mut frames =
        FrameRenderer::new(ctx(), view.intrinsics.width, view.intrinsics.height).unwrap();
    let gpu = frames.render(ctx(), &scene.gpu, view, outputs).unwrap();
    let mut cpu_frames = CpuRenderer::new(view.intrinsics.width, view.intrinsics.height).unwrap();
    let cpu = cpu_frames.render(&scene.cpu, view, outputs).unwrap();
    (gpu, cpu)
}

/// How far the CPU frame is from the GPU frame.
#[derive(Debug, Default)]
struct Agreement {
    num_pixels: usize,
    /// Pixels whose instance ids or hit/miss differ.
    id_mismatches: usize,
    /// Largest relative depth difference where both hit with the same id.
    max_depth_rel: f32,
    /// RGB channels differing by more than 1, and the mean absolute difference per channel.
    rgb_off_by_more_than_one: usize,
    rgb_mean_abs: [f64; 3],
}

fn agreement(gpu: &renderer::RenderedFrame, cpu: &renderer::RenderedFrame) -> Agreement {
    assert_eq!((gpu.width, gpu.height), (cpu.width, cpu.height));
    assert_eq!(gpu.rgb.len(), cpu.rgb.len());
    let mut a = Agreement {
        num_pixels: gpu.depth_meters.len(),
        ..Agreement::default()
    };
    for n in 0..a.num_pixels {
        let (dg, dc) = (gpu.depth_meters[n], cpu.depth_meters[n]);
        if gpu.instance_ids[n] != cpu.instance_ids[n] || (dg > 0.0) != (dc > 0.0) {
            a.id_mismatches += 1;
        } else if dg > 0.0 {
            a.max_depth_rel = a.max_depth_rel.max((dg - dc).abs() / dg);
        }
    }
    let mut sums = [0u64; 3];
    for (i, (g, c)) in gpu.rgb.iter().zip(&cpu.rgb).enumerate() {
        let d = g.abs_diff(*c);
        sums[i % 3] += u64::from(d);
        if d > 1 {
            a.rgb_off_by_more_than_one += 1;
        }
    }
    a.rgb_mean_abs = sums.map(|s| s as f64 / a.num_pixels as f64);
    a
}

/// The CPU rasteriser's contract against the GPU path: ids (and hit or miss) identical on all
/// but `allowed_id_mismatches` pixels, depth within 1e-5 relative (the golden test's tolerance),
/// RGB within 1/255 on all but 0.1% of the channels.
fn assert_agree(
    gpu: &renderer::RenderedFrame,
    cpu: &renderer::RenderedFrame,
    allowed_id_mismatches: usize,
) {
    let a = agreement(gpu, cpu);
    assert!(
        a.id_mismatches <= allowed_id_mismatches
            && a.max_depth_rel <= 1e-5
            && a.rgb_off_by_more_than_one * 1000 <= 3 * a.num_pixels,
        "CPU and GPU differ: {a:?}"
    );
}

#[test]
fn plane_at_known_distance_and_box_in_front_have_exact_depth_and_bounds() {
    let k = hfov_90(128, 96);
    assert_eq!((k.fx, k.fy, k.cx, k.cy), (64.0, 64.0, 64.0, 48.0));
    for pose in [Pose::IDENTITY, replica_pose()] {
        let mut b = MeshBuilder::default();
        // The plane covers the whole view at z = 2.5.
        b.rect_px(&pose, &k, (-50.0, 200.0), (-50.0, 150.0), 2.5, 7);
        // A box: front face at z = 1 over u in [30.25, 70.75], v in [20.25, 50.75], back at 1.5.
        // The optical axis goes through it, so its silhouette is the front face: pixel centres
        // i + 0.5 in [30.25, 70.75] -> columns 30..=70, rows 20..=50.
        let z0 = 1.0;
        let z1 = 1.5;
        let (x0, x1) = ((30.25 - 64.0) / 64.0, (70.75 - 64.0) / 64.0);
        let (y0, y1) = ((20.25 - 48.0) / 64.0, (50.75 - 48.0) / 64.0);
        let p = |x, y, z| DVec3::new(x, y, z);
        let faces = [
            [p(x0, y0, z0), p(x1, y0, z0), p(x1, y1, z0), p(x0, y1, z0)],
            [p(x0, y0, z1), p(x1, y0, z1), p(x1, y1, z1), p(x0, y1, z1)],
            [p(x0, y0, z0), p(x1, y0, z0), p(x1, y0, z1), p(x0, y0, z1)],
            [p(x0, y1, z0), p(x1, y1, z0), p(x1, y1, z1), p(x0, y1, z1)],
            [p(x0, y0, z0), p(x0, y1, z0), p(x0, y1, z1), p(x0, y0, z1)],
            [p(x1, y0, z0), p(x1, y1, z0), p(x1, y1, z1), p(x1, y0, z1)],
        ];
        for face in faces {
            b.quad(&pose, face, [[9; 3]; 4], 42);
        }
        let scene = upload(&b.mesh, ColorSource::None).unwrap();
        let view = CameraView::with_habitat_clip(k, pose);
        let frame = render(&scene, &view, Outputs::DEPTH_INSTANCE);
        assert_eq!((frame.width, frame.height), (128, 96));
        assert!(frame.rgb.is_empty());
        for j in 0..96usize {
            for i in 0..128usize {
                let in_box = (30..=70).contains(&i) && (20..=50).contains(&j);
                let (id, z) = if in_box { (42, 1.0) } else { (7, 2.5) };
                let n = j * 128 + i;
                assert_eq!(frame.instance_ids[n], id, "pixel ({i}, {j}), pose {pose:?}");
                let d = frame.depth_meters[n];
                assert!(
                    (d - z).abs() < 2e-6 * z,
                    "pixel ({i}, {j}): depth {d}, expected {z}"
                );
            }
        }
    }
}

#[test]
fn pixel_convention_at_960x540() {
    // fx = fy = 480, cx = 480, cy = 270: the optical axis hits the corner shared by pixels
    // (479, 269), (480, 269), (479, 270), (480, 270).
    let k = hfov_90(960, 540);
    assert_eq!((k.fx, k.fy, k.cx, k.cy), (480.0, 480.0, 480.0, 270.0));
    // schema's from_hfov gives exactly the published values (tan(pi / 4) taken as 1).
    assert_eq!(Intrinsics::from_hfov(960, 540, 90.0), k);
    let pose = replica_pose();
    let mut b = MeshBuilder::default();
    // Contains only the centre (479.5, 269.5).
    b.rect_px(&pose, &k, (479.25, 480.25), (269.25, 270.25), 1.0, 1);
    // Contains only the centre (480.5, 270.5), in front of the first where they overlap.
    b.rect_px(&pose, &k, (479.75, 480.75), (269.75, 270.75), 0.9, 2);
    // u in [480.1, 482.9] contains centres 480.5, 481.5, 482.5; v in [100.4, 101.6] contains
    // 100.5 and 101.5: columns 480..=482, rows 100..=101.
    b.rect_px(&pose, &k, (480.1, 482.9), (100.4, 101.6), 3.0, 3);
    let scene = upload(&b.mesh, ColorSource::None).unwrap();
    let frame = render(
        &scene,
        &CameraView::with_habitat_clip(k, pose),
        Outputs::DEPTH_INSTANCE,
    );
    let mut hits: Vec<(u32, usize, usize)> = Vec::new();
    for (n, &id) in frame.instance_ids.iter().enumerate() {
        if id != 0 {
            hits.push((id, n % 960, n / 960));
        }
    }
    hits.sort_unstable();
    assert_eq!(
        hits,
        vec![
            (1, 479, 269),
            (2, 480, 270),
            (3, 480, 100),
            (3, 480, 101),
            (3, 481, 100),
            (3, 481, 101),
            (3, 482, 100),
            (3, 482, 101)
        ]
    );
    assert_eq!(frame.depth_meters[269 * 960 + 479], 1.0);
    assert!((frame.depth_meters[270 * 960 + 480] - 0.9).abs() < 1e-6);
    assert_eq!(frame.depth_meters[0], 0.0);
}

#[test]
fn depth_is_z_along_the_optical_axis_not_ray_length() {
    // Plane n . p = d in camera coordinates, tilted: z at pixel centre = d / (n . r) with
    // r = ((i + 0.5 - cx) / fx, (j + 0.5 - cy) / fy, 1).
    let k = Intrinsics {
        width: 96,
        height: 64,
        fx: 70.0,
        fy: 75.0,
        cx: 47.0,
        cy: 33.5,
    };
    let n = DVec3::new(0.35, -0.2, 1.0);
    let d = 3.0;
    let pose = Pose {
        rotation: DMat3::from_rotation_z(0.7) * DMat3::from_rotation_x(-1.9),
        translation: DVec3::new(-2.0, 0.5, 0.25),
    };
    // A big quad on the plane: pick (x, y) corners and solve z.
    let corner = |x: f64, y: f64| DVec3::new(x, y, (d - n.x * x - n.y * y) / n.z);
    let mut b = MeshBuilder::default();
    b.quad(
        &pose,
        [
            corner(-6.0, -6.0),
            corner(6.0, -6.0),
            corner(6.0, 6.0),
            corner(-6.0, 6.0),
        ],
        [[0; 3]; 4],
        5,
    );
    let scene = upload(&b.mesh, ColorSource::None).unwrap();
    let frame = render(
        &scene,
        &CameraView::with_habitat_clip(k, pose),
        Outputs::DEPTH_INSTANCE,
    );
    let mut max_rel = 0.0f64;
    for j in 0..64 {
        for i in 0..96 {
            let r = DVec3::new(
                (f64::from(i) + 0.5 - k.cx) / k.fx,
                (f64::from(j) + 0.5 - k.cy) / k.fy,
                1.0,
            );
            let z = d / n.dot(r);
            let got = f64::from(frame.depth_meters[(j * 96 + i) as usize]);
            assert_eq!(frame.instance_ids[(j * 96 + i) as usize], 5);
            max_rel = max_rel.max((got - z).abs() / z);
        }
    }
    assert!(max_rel < 1e-5, "max relative depth error {max_rel}");
    // Sanity: at the corner pixel, ray length and z differ by far more than the tolerance.
    let r = DVec3::new((0.5 - k.cx) / k.fx, (0.5 - k.cy) / k.fy, 1.0);
    assert!(r.length() > 1.2);
}

#[test]
fn clipping_and_empty_pixels_are_zero() {
    let k = Intrinsics::from_hfov(64, 48, 90.0);
    let mut b = MeshBuilder::default();
    // Beyond far (10 m) and behind the camera: never drawn.
    b.rect_px(&Pose::IDENTITY, &k, (0.0, 64.0), (0.0, 48.0), 50.0, 3);
    let behind = [
        DVec3::new(-1.0, -1.0, -1.0),
        DVec3::new(1.0, -1.0, -1.0),
        DVec3::new(1.0, 1.0, -1.0),
        DVec3::new(-1.0, 1.0, -1.0),
    ];
    b.quad(&Pose::IDENTITY, behind, [[0; 3]; 4], 4);
    // Left half at 5 m: drawn.
    b.rect_px(&Pose::IDENTITY, &k, (-10.0, 32.0), (-10.0, 60.0), 5.0, 6);
    let scene = upload(&b.mesh, ColorSource::VertexColors(&b.mesh)).unwrap();
    let view = CameraView {
        intrinsics: k,
        world_from_camera: Pose::IDENTITY,
        near_meters: 0.1,
        far_meters: 10.0,
    };
    let frame = render(&scene, &view, Outputs::ALL);
    for j in 0..48usize {
        for i in 0..64usize {
            let n = j * 64 + i;
            if i < 32 {
                assert_eq!((frame.instance_ids[n], frame.depth_meters[n]), (6, 5.0));
                assert_eq!(&frame.rgb[3 * n..3 * n + 3], &[6, 6, 6]);
            } else {
                assert_eq!(
                    (frame.instance_ids[n], frame.depth_meters[n]),
                    (0, 0.0),
                    "pixel ({i}, {j})"
                );
                assert_eq!(&frame.rgb[3 * n..3 * n + 3], &[0, 0, 0]);
            }
        }
    }
}

/// A tessellated fronto-parallel grid: many small quads with varying ids and colours.
fn grid_mesh(k: &Intrinsics, cells_x: u32, cells_y: u32) -> CpuMesh {
    let mut b = MeshBuilder::default();
    let pose = replica_pose();
    let (w, h) = (f64::from(k.width), f64::from(k.height));
    for cy in 0..cells_y {
        for cx in 0..cells_x {
            let u0 = -3.3 + (w + 6.6) * f64::from(cx) / f64::from(cells_x);
            let u1 = -3.3 + (w + 6.6) * f64::from(cx + 1) / f64::from(cells_x);
            let v0 = -3.3 + (h + 6.6) * f64::from(cy) / f64::from(cells_y);
            let v1 = -3.3 + (h + 6.6) * f64::from(cy + 1) / f64::from(cells_y);
            let z = 2.0 + 0.01 * f64::from((cx * 7 + cy * 3) % 11);
            let id = 1 + (cx * 13 + cy * 29) % 200;
            let x = |u: f64| (u - k.cx) / k.fx * z;
            let y = |v: f64| (v - k.cy) / k.fy * z;
            let c = |i: u32| {
                [
                    (i * 37 % 256) as u8,
                    (i * 91 % 256) as u8,
                    (i * 53 % 256) as u8,
                ]
            };
            b.quad(
                &pose,
                [
                    DVec3::new(x(u0), y(v0), z),
                    DVec3::new(x(u1), y(v0), z),
                    DVec3::new(x(u1), y(v1), z),
                    DVec3::new(x(u0), y(v1), z),
                ],
                [c(id), c(id + 1), c(id + 2), c(id + 3)],
                id,
            );
        }
    }
    b.mesh
}

#[test]
fn split_buffers_render_the_same_as_one_buffer() {
    let k = Intrinsics::from_hfov(80, 60, 70.0);
    let mesh = grid_mesh(&k, 23, 17);
    let whole = upload(&mesh, ColorSource::VertexColors(&mesh)).unwrap();
    assert_eq!(whole.gpu.num_semantic_chunks(), 1);
    // 7 triangles (3 vertices of 16 bytes) per buffer.
    let options = UploadOptions {
        max_buffer_bytes: 7 * 48,
        ..UploadOptions::default()
    };
    let split = upload_with(&mesh, ColorSource::VertexColors(&mesh), &options).unwrap();
    assert_eq!(
        split.gpu.num_semantic_chunks(),
        (23 * 17 * 2usize).div_ceil(7)
    );
    let view = CameraView::with_habitat_clip(k, replica_pose());
    let a = render(&whole, &view, Outputs::ALL);
    let b = render(&split, &view, Outputs::ALL);
    assert_eq!(a, b);
    // Every interior cell (3.77 px wide, fully inside the image) shows up.
    for cy in 1..16 {
        for cx in 1..22 {
            let id = 1 + (cx * 13 + cy * 29) % 200;
            assert!(
                a.instance_ids.contains(&id),
                "cell ({cx}, {cy}) id {id} missing"
            );
        }
    }
    assert!(!a.instance_ids.contains(&0));
}

/// A 20 m x 20 m floor (z = 0) of 200 x 200 quads (80,000 triangles, about 20 culling ranges),
/// id = 1 + 20 (cx div 10) + (cy div 10), seen obliquely from inside: most of it is outside the
/// frustum, and every visible pixel must still hit it with the analytic depth and id.
#[test]
fn frustum_culling_keeps_every_visible_triangle() {
    let mut mesh = CpuMesh::default();
    let n = 200u32;
    for cy in 0..=n {
        for cx in 0..=n {
            mesh.positions.push(Vec3::new(
                -10.0 + 0.1 * cx as f32,
                -10.0 + 0.1 * cy as f32,
                0.0,
            ));
            mesh.normals.push(Vec3::Z);
            mesh.colors.push([0; 3]);
        }
    }
    for cy in 0..n {
        for cx in 0..n {
            let v = |a: u32, b: u32| b * (n + 1) + a;
            let (a, b, c, d) = (v(cx, cy), v(cx + 1, cy), v(cx + 1, cy + 1), v(cx, cy + 1));
            let id = 1 + 20 * (cx / 10) + cy / 10;
            let face = mesh.num_source_faces;
            mesh.triangles.extend([[a, b, c], [a, c, d]]);
            mesh.triangle_instance_ids.extend([id, id]);
            mesh.triangle_source_faces.extend([face, face]);
            mesh.num_source_faces += 1;
        }
    }
    let scene = upload(&mesh, ColorSource::None).unwrap();
    assert!(
        scene.gpu.num_semantic_ranges() >= 19,
        "{}",
        scene.gpu.num_semantic_ranges()
    );
    // Camera 1.5 m above (2.3, -4.1), looking along +Y pitched down 35 degrees and yawed 20.
    let pitch = 35f64.to_radians();
    let yaw = 20f64.to_radians();
    let forward = DVec3::new(
        yaw.sin() * pitch.cos(),
        yaw.cos() * pitch.cos(),
        -pitch.sin(),
    );
    let right = DVec3::new(yaw.cos(), -yaw.sin(), 0.0);
    let down = forward.cross(right);
    let pose = Pose {
        rotation: DMat3::from_cols(right, down, forward),
        translation: DVec3::new(2.3, -4.1, 1.5),
    };
    let k = hfov_90(96, 64);
    let frame = render(
        &scene,
        &CameraView::with_habitat_clip(k, pose),
        Outputs::DEPTH_INSTANCE,
    );
    let mut num_checked = 0;
    for j in 0..64u32 {
        for i in 0..96u32 {
            let n_px = (j * 96 + i) as usize;
            let ray_cam = DVec3::new(
                (f64::from(i) + 0.5 - k.cx) / k.fx,
                (f64::from(j) + 0.5 - k.cy) / k.fy,
                1.0,
            );
            let ray = pose.rotation * ray_cam;
            // Floor hit: t along the ray (camera z = t since ray_cam.z = 1).
            let t = -pose.translation.z / ray.z;
            let hit = pose.translation + ray * t;
            let on_floor = ray.z < 0.0 && hit.x.abs() < 9.99 && hit.y.abs() < 9.99;
            if !on_floor {
                if ray.z >= 0.0 {
                    assert_eq!(frame.instance_ids[n_px], 0, "sky pixel ({i}, {j})");
                }
                continue;
            }
            let d = f64::from(frame.depth_meters[n_px]);
            assert!(
                (d - t).abs() < 1e-4 * t,
                "pixel ({i}, {j}): depth {d}, expected {t}"
            );
            let gx = (hit.x + 10.0) / 1.0;
            let gy = (hit.y + 10.0) / 1.0;
            if (gx - gx.round()).abs() < 0.01 || (gy - gy.round()).abs() < 0.01 {
                continue;
            }
            let id = 1 + 20 * gx.floor() as u32 + gy.floor() as u32;
            assert_eq!(frame.instance_ids[n_px], id, "pixel ({i}, {j})");
            num_checked += 1;
        }
    }
    assert!(num_checked > 2000, "{num_checked}");
}

#[test]
fn vertex_colours_interpolate_across_a_fronto_parallel_quad() {
    // Red ramps from 0 at u = 10.0 to 255 at u = 60.0; green is constant 200; blue ramps in v.
    let k = Intrinsics::from_hfov(64, 48, 90.0);
    let mut b = MeshBuilder::default();
    let z = 2.0;
    let x = |u: f64| (u - k.cx) / k.fx * z;
    let y = |v: f64| (v - k.cy) / k.fy * z;
    b.quad(
        &Pose::IDENTITY,
        [
            DVec3::new(x(10.0), y(5.0), z),
            DVec3::new(x(60.0), y(5.0), z),
            DVec3::new(x(60.0), y(45.0), z),
            DVec3::new(x(10.0), y(45.0), z),
        ],
        [[0, 200, 0], [255, 200, 0], [255, 200, 255], [0, 200, 255]],
        1,
    );
    let scene = upload(&b.mesh, ColorSource::VertexColors(&b.mesh)).unwrap();
    let frame = render(
        &scene,
        &CameraView::with_habitat_clip(k, Pose::IDENTITY),
        Outputs::ALL,
    );
    for j in 5..45usize {
        for i in 10..60usize {
            let n = 3 * (j * 64 + i);
            let r = 255.0 * ((i as f64 + 0.5) - 10.0) / 50.0;
            let bl = 255.0 * ((j as f64 + 0.5) - 5.0) / 40.0;
            let got = &frame.rgb[n..n + 3];
            assert!(
                (f64::from(got[0]) - r).abs() <= 1.0,
                "({i}, {j}) r {} vs {r}",
                got[0]
            );
            assert_eq!(got[1], 200);
            assert!(
                (f64::from(got[2]) - bl).abs() <= 1.0,
                "({i}, {j}) b {} vs {bl}",
                got[2]
            );
        }
    }
}

#[test]
fn pipelined_submit_and_finish_match_single_renders() {
    let k = Intrinsics::from_hfov(48, 32, 80.0);
    let mesh = grid_mesh(&k, 9, 7);
    let scene = SceneGpu::upload(ctx(), &mesh, ColorSource::VertexColors(&mesh)).unwrap();
    let views: Vec<CameraView> = (0..4)
        .map(|f| {
            let mut pose = replica_pose();
            pose.translation.x += 0.05 * f64::from(f);
            CameraView::with_habitat_clip(k, pose)
        })
        .collect();
    let mut frames = FrameRenderer::with_slots(ctx(), 48, 32, 2).unwrap();
    let expected: Vec<_> = views
        .iter()
        .map(|v| frames.render(ctx(), &scene, v, Outputs::ALL).unwrap())
        .collect();
    assert_ne!(expected[0], expected[3]);
    let t0 = frames
        .submit(ctx(), &scene, &views[0], Outputs::ALL)
        .unwrap();
    let t1 = frames
        .submit(ctx(), &scene, &views[1], Outputs::ALL)
        .unwrap();
    assert!(matches!(
        frames.submit(ctx(), &scene, &views[2], Outputs::ALL),
        Err(RenderError::RingFull { num_slots: 2 })
    ));
    assert_eq!(frames.finish(ctx(), t0).unwrap(), expected[0]);
    let t2 = frames
        .submit(ctx(), &scene, &views[2], Outputs::ALL)
        .unwrap();
    let mut reused = renderer::RenderedFrame::default();
    frames.finish_into(ctx(), t1, &mut reused).unwrap();
    assert_eq!(reused, expected[1]);
    let t3 = frames
        .submit(ctx(), &scene, &views[3], Outputs::ALL)
        .unwrap();
    assert_eq!(frames.finish(ctx(), t2).unwrap(), expected[2]);
    assert_eq!(frames.finish(ctx(), t3).unwrap(), expected[3]);
    // read_pixel sees the last frame.
    let last = &expected[3];
    let sample = frames.read_pixel(ctx(), 17, 9).unwrap();
    assert_eq!(sample.instance_id, last.instance_ids[9 * 48 + 17]);
    assert_eq!(sample.depth_meters, last.depth_meters[9 * 48 + 17]);
}

#[test]
fn errors_for_bad_requests() {
    let k = Intrinsics::from_hfov(32, 24, 90.0);
    let mesh = grid_mesh(&k, 2, 2);
    let scene = SceneGpu::upload(ctx(), &mesh, ColorSource::None).unwrap();
    let mut frames = FrameRenderer::new(ctx(), 32, 24).unwrap();
    let view = CameraView::with_habitat_clip(k, Pose::IDENTITY);
    assert!(matches!(
        frames.render(ctx(), &scene, &view, Outputs::ALL),
        Err(RenderError::NoColorSource)
    ));
    let other = CameraView::with_habitat_clip(Intrinsics::from_hfov(33, 24, 90.0), Pose::IDENTITY);
    assert!(matches!(
        frames.render(ctx(), &scene, &other, Outputs::DEPTH_INSTANCE),
        Err(RenderError::SizeMismatch { .. })
    ));
    assert!(matches!(
        FrameRenderer::new(ctx(), 0, 24),
        Err(RenderError::ImageSize { .. })
    ));
    let mut bad = mesh.clone();
    bad.triangles[1][2] = 999;
    let err = SceneGpu::upload(ctx(), &bad, ColorSource::None).unwrap_err();
    assert!(err.to_string().contains("triangle 1"), "{err}");
}

// ---------------------------------------------------------------------------------------------
// PTex: GPU against the CPU reference.

/// Deterministic pseudo-random texel value in [0, 150) (SplitMix64-style hash).
fn texel_value(seed: u64) -> f32 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z % 15_000) as f32 / 100.0
}

struct PtexFixture {
    ptex: PtexScene,
    semantic: CpuMesh,
    /// For grid cell (a, b): (sub-mesh, face id j, rotation of its corner order).
    cells: Vec<(usize, u32, usize)>,
    k: Intrinsics,
    z: f64,
    u0: f64,
    v0: f64,
    cell_px: f64,
    cols: usize,
    rows: usize,
}

/// A 6 x 4 grid of fronto-parallel quads (16 px each) at z = 2, sharing vertices so adjacency
/// exists; each quad lists its corners starting at a different corner (rotations 0..3), faces
/// are split over two sub-meshes in a shuffled order. Tile size 4, atlases 16 x 16.
fn ptex_fixture() -> PtexFixture {
    let k = hfov_90(128, 96);
    let (cols, rows) = (6usize, 4usize);
    let z = 2.0;
    let cell_px = 16.0;
    let (u0, v0) = (16.25, 16.25);
    let x = |u: f64| (u - k.cx) / k.fx * z;
    let y = |v: f64| (v - k.cy) / k.fy * z;
    let mut positions = Vec::new();
    for b in 0..=rows {
        for a in 0..=cols {
            let p = DVec3::new(x(u0 + cell_px * a as f64), y(v0 + cell_px * b as f64), z);
            positions.push(p.as_vec3());
        }
    }
    let vid = |a: usize, b: usize| (b * (cols + 1) + a) as u32;
    let mut quads = Vec::new();
    let mut rotations = Vec::new();
    for b in 0..rows {
        for a in 0..cols {
            // Base order (s, t): (0,0), (1,0), (1,1), (0,1) = +x then +y (image right, down).
            let base = [vid(a, b), vid(a + 1, b), vid(a + 1, b + 1), vid(a, b + 1)];
            let r = (a * b + a + b * b) % 4;
            quads.push([
                base[r],
                base[(r + 1) % 4],
                base[(r + 2) % 4],
                base[(r + 3) % 4],
            ]);
            rotations.push(r);
        }
    }
    // Sub-mesh 0: the left half of the grid, sub-mesh 1: the right half; shuffled orders.
    let mut blocks = vec![Vec::new(), Vec::new()];
    for (q, _) in quads.iter().enumerate() {
        let a = q % cols;
        blocks[usize::from(a >= 3)].push(q as u32);
    }
    for block in &mut blocks {
        let n = block.len();
        // Deterministic shuffle: multiply by 5 modulo n (n = 12, gcd(5, 12) = 1).
        let shuffled: Vec<u32> = (0..n).map(|i| block[(i * 5 + 2) % n]).collect();
        *block = shuffled;
    }
    let mut cells = vec![(0, 0, 0); quads.len()];
    for (s, block) in blocks.iter().enumerate() {
        for (j, &q) in block.iter().enumerate() {
            cells[q as usize] = (s, j as u32, rotations[q as usize]);
        }
    }
    let atlases = (0..2u64)
        .map(|s| {
            let halves = (0..16 * 16 * 3u64)
                .map(|i| half::f16::from_f32(texel_value(s * 100_000 + i)).to_bits())
                .collect();
            PtexAtlas::from_halves(16, halves).unwrap()
        })
        .collect();
    let mut semantic = CpuMesh {
        positions: positions.clone(),
        normals: vec![Vec3::NEG_Z; positions.len()],
        colors: vec![[0; 3]; positions.len()],
        ..CpuMesh::default()
    };
    for (q, quad) in quads.iter().enumerate() {
        semantic.triangles.push([quad[0], quad[1], quad[2]]);
        semantic.triangles.push([quad[0], quad[2], quad[3]]);
        semantic.triangle_instance_ids.extend([q as u32 + 1; 2]);
        semantic.triangle_source_faces.extend([q as u32; 2]);
    }
    semantic.num_source_faces = quads.len() as u32;
    let quads_again = renderer::ptex::quads_from_mesh(&semantic).unwrap();
    assert_eq!(quads_again, quads);
    let ptex = PtexScene::new(positions, quads, 4, blocks, atlases).unwrap();
    PtexFixture {
        ptex,
        semantic,
        cells,
        k,
        z,
        u0,
        v0,
        cell_px,
        cols,
        rows,
    }
}

impl PtexFixture {
    /// CPU reference colour of pixel (i, j).
    fn expected(&self, i: u32, j: u32, tone: &ToneMapping) -> [u8; 3] {
        let gu = (f64::from(i) + 0.5 - self.u0) / self.cell_px;
        let gv = (f64::from(j) + 0.5 - self.v0) / self.cell_px;
        if gu < 0.0 || gv < 0.0 || gu >= self.cols as f64 || gv >= self.rows as f64 {
            return [0; 3];
        }
        let (a, b) = (gu.floor() as usize, gv.floor() as usize);
        let (s, t) = (gu - a as f64, gv - b as f64);
        let (sub, face, r) = self.cells[b * self.cols + a];
        // Corner k of the quad sits at base corner (k + r) mod 4; uv of corner k is UV[k].
        let base = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        let o = base[r];
        let ex = (base[(r + 1) % 4].0 - o.0, base[(r + 1) % 4].1 - o.1);
        let ey = (base[(r + 3) % 4].0 - o.0, base[(r + 3) % 4].1 - o.1);
        let d = (s - o.0, t - o.1);
        let uv = [
            (d.0 * ex.0 + d.1 * ex.1) as f32,
            (d.0 * ey.0 + d.1 * ey.1) as f32,
        ];
        self.ptex.shade(sub, face, uv, tone)
    }
}

#[test]
fn ptex_colour_matches_the_cpu_reference() {
    let fx = ptex_fixture();
    assert_eq!(fx.z, 2.0);
    // Rotations exercise every case of the adjacency table.
    let rots: std::collections::BTreeSet<u32> = fx.ptex.sub_meshes[0]
        .adjacency
        .iter()
        .filter(|&&e| e & renderer::ptex::ADJACENCY_INVALID != renderer::ptex::ADJACENCY_INVALID)
        .map(|e| e >> 30)
        .collect();
    assert_eq!(rots.len(), 4, "rotations present: {rots:?}");
    let tone = ToneMapping::HABITAT;
    let view = CameraView::with_habitat_clip(fx.k, Pose::IDENTITY);
    // Default layout (one layer) and a forced multi-layer re-pack (max side 8: 2 tiles per row,
    // 2 rows per layer, 3 layers).
    for max_texture_dimension in [u32::MAX, 8] {
        let options = UploadOptions {
            max_texture_dimension,
            // Also split the PTex vertex buffers: 5 quads per chunk.
            max_buffer_bytes: if max_texture_dimension == 8 {
                5 * 48
            } else {
                128 << 20
            },
            ..UploadOptions::default()
        };
        let scene = upload_with(&fx.semantic, ColorSource::Ptex(&fx.ptex), &options).unwrap();
        let (gpu_frame, cpu_frame) = render_both(&scene, &view, Outputs::ALL);
        assert_agree(&gpu_frame, &cpu_frame, 0);
        for frame in [&gpu_frame, &cpu_frame] {
            let mut max_diff = 0i32;
            let mut num_off_by_more_than_one = 0;
            for j in 0..96 {
                for i in 0..128 {
                    let n = 3 * (j * 128 + i) as usize;
                    let want = fx.expected(i, j, &tone);
                    for (c, &want_c) in want.iter().enumerate() {
                        let diff = (i32::from(frame.rgb[n + c]) - i32::from(want_c)).abs();
                        max_diff = max_diff.max(diff);
                        if diff > 1 {
                            num_off_by_more_than_one += 1;
                        }
                    }
                }
            }
            assert!(
                max_diff <= 1 && num_off_by_more_than_one == 0,
                "max texture side {max_texture_dimension}: max diff {max_diff}, {num_off_by_more_than_one} channels off by > 1"
            );
            // Instance ids come from the semantic mesh, whose quads share corner vertices across
            // different ids: id of cell (a, b) = b * cols + a + 1 (cell borders are at .25 px).
            for j in 0..96u32 {
                for i in 0..128u32 {
                    let gu = (f64::from(i) + 0.5 - fx.u0) / fx.cell_px;
                    let gv = (f64::from(j) + 0.5 - fx.v0) / fx.cell_px;
                    let inside =
                        (0.0..fx.cols as f64).contains(&gu) && (0.0..fx.rows as f64).contains(&gv);
                    let want = if inside {
                        gv.floor() as u32 * fx.cols as u32 + gu.floor() as u32 + 1
                    } else {
                        0
                    };
                    assert_eq!(
                        frame.instance_ids[(j * 128 + i) as usize],
                        want,
                        "pixel ({i}, {j})"
                    );
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Golden images of a small generated scene (computed by tests/golden/make_golden.py).

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn load_golden_scene() -> (CpuMesh, CameraView) {
    let text = std::fs::read_to_string(golden_dir().join("small_scene.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let f = |key: &str| v[key].as_f64().unwrap();
    let vec3 = |x: &serde_json::Value| {
        let a: Vec<f64> = x
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_f64().unwrap())
            .collect();
        DVec3::new(a[0], a[1], a[2])
    };
    let mut mesh = CpuMesh::default();
    for p in v["positions"].as_array().unwrap() {
        mesh.positions.push(vec3(p).as_vec3());
        mesh.normals.push(Vec3::Z);
    }
    for c in v["colors"].as_array().unwrap() {
        let c: Vec<u8> = c
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap() as u8)
            .collect();
        mesh.colors.push([c[0], c[1], c[2]]);
    }
    for (t, tri) in v["triangles"].as_array().unwrap().iter().enumerate() {
        let t3: Vec<u32> = tri
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap() as u32)
            .collect();
        mesh.triangles.push([t3[0], t3[1], t3[2]]);
        mesh.triangle_source_faces.push(t as u32 / 2);
    }
    mesh.triangle_instance_ids = v["instance_ids"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as u32)
        .collect();
    mesh.num_source_faces = mesh.triangles.len() as u32 / 2;
    let rows: Vec<DVec3> = v["rotation"].as_array().unwrap().iter().map(vec3).collect();
    let rotation = DMat3::from_cols(
        DVec3::new(rows[0].x, rows[1].x, rows[2].x),
        DVec3::new(rows[0].y, rows[1].y, rows[2].y),
        DVec3::new(rows[0].z, rows[1].z, rows[2].z),
    );
    let view = CameraView {
        intrinsics: Intrinsics {
            width: v["width"].as_u64().unwrap() as u32,
            height: v["height"].as_u64().unwrap() as u32,
            fx: f("fx"),
            fy: f("fy"),
            cx: f("cx"),
            cy: f("cy"),
        },
        world_from_camera: Pose {
            rotation,
            translation: vec3(&v["translation"]),
        },
        near_meters: f("near") as f32,
        far_meters: f("far") as f32,
    };
    (mesh, view)
}

fn save_failure_images(
    name: &str,
    width: u32,
    height: u32,
    new_rgb: &[u8],
    golden_rgb: &[u8],
) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("golden");
    std::fs::create_dir_all(&dir).unwrap();
    let diff: Vec<u8> = new_rgb
        .iter()
        .zip(golden_rgb)
        .map(|(a, b)| {
            (i32::from(*a) - i32::from(*b))
                .unsigned_abs()
                .saturating_mul(16)
                .min(255) as u8
        })
        .collect();
    image::save_buffer(
        dir.join(format!("{name}.new.png")),
        new_rgb,
        width,
        height,
        image::ColorType::Rgb8,
    )
    .unwrap();
    image::save_buffer(
        dir.join(format!("{name}.diff.png")),
        &diff,
        width,
        height,
        image::ColorType::Rgb8,
    )
    .unwrap();
    dir
}

#[test]
fn golden_small_scene_rgb_depth_instance() {
    let (mesh, view) = load_golden_scene();
    let scene = upload(&mesh, ColorSource::VertexColors(&mesh)).unwrap();
    let (gpu_frame, cpu_frame) = render_both(&scene, &view, Outputs::ALL);
    let (w, h) = (gpu_frame.width, gpu_frame.height);
    let golden_rgb = image::open(golden_dir().join("small_scene.rgb.png"))
        .unwrap()
        .to_rgb8();
    let golden_ids = image::open(golden_dir().join("small_scene.instance.png"))
        .unwrap()
        .to_luma16();
    let ambiguous = image::open(golden_dir().join("small_scene.ambiguous.png"))
        .unwrap()
        .to_luma8();
    let num_ambiguous = ambiguous.as_raw().iter().filter(|&&m| m != 0).count();
    assert!(
        num_ambiguous < 20,
        "{num_ambiguous} ambiguous pixels: regenerate a cleaner scene"
    );
    let depth_bytes = std::fs::read(golden_dir().join("small_scene.depth.f32")).unwrap();
    let golden_depth: Vec<f32> = depth_bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    assert_eq!((golden_rgb.width(), golden_rgb.height()), (w, h));
    assert_eq!(golden_depth.len(), (w * h) as usize);
    // Both renderers against the same golden images.
    for (renderer_name, frame) in [("GPU", &gpu_frame), ("CPU", &cpu_frame)] {
        let mut id_mismatches = Vec::new();
        let mut depth_mismatches = Vec::new();
        let mut rgb_max_diff = 0u8;
        let mut rgb_num_off = 0;
        for (n, &want_depth) in golden_depth.iter().enumerate() {
            if ambiguous.as_raw()[n] != 0 {
                // Centre within 0.01 px of a silhouette: either answer is right.
                continue;
            }
            let want_id = u32::from(golden_ids.as_raw()[n]);
            if frame.instance_ids[n] != want_id {
                id_mismatches.push((n as u32 % w, n as u32 / w, frame.instance_ids[n], want_id));
                continue;
            }
            let (got, want) = (frame.depth_meters[n], want_depth);
            if (got - want).abs() > 1e-5 * want.max(1.0) {
                depth_mismatches.push((n as u32 % w, n as u32 / w, got, want));
            }
            for c in 0..3 {
                let d = frame.rgb[3 * n + c].abs_diff(golden_rgb.as_raw()[3 * n + c]);
                rgb_max_diff = rgb_max_diff.max(d);
                if d > 1 {
                    rgb_num_off += 1;
                }
            }
        }
        let failed = !id_mismatches.is_empty()
            || !depth_mismatches.is_empty()
            || rgb_max_diff > 1
            || rgb_num_off > 0;
        if failed {
            let dir = save_failure_images("small_scene", w, h, &frame.rgb, golden_rgb.as_raw());
            panic!(
                "golden mismatch on {renderer_name} ({}): ids {:?}, depth {:?}, rgb max diff {rgb_max_diff} ({rgb_num_off} channels > 1); images in {dir:?}",
                ctx().adapter_name(),
                &id_mismatches[..id_mismatches.len().min(10)],
                &depth_mismatches[..depth_mismatches.len().min(10)],
            );
        }
    }
}

/// The CPU rasteriser against the GPU on the golden scene seen from 24 poses around the golden
/// camera (translations up to 0.6 m, yaw and pitch up to 25 degrees), at 160 x 120: ids identical
/// on at least 99.9% of the pixels, depth within 1e-5 relative, RGB within 1/255.
#[test]
fn cpu_rasteriser_matches_the_gpu_from_many_poses() {
    let (mesh, golden_view) = load_golden_scene();
    let scene = upload(&mesh, ColorSource::VertexColors(&mesh)).unwrap();
    let k = Intrinsics::from_hfov(160, 120, 90.0);
    let mut total = Agreement::default();
    for f in 0..24 {
        let t = f64::from(f);
        let angle = |scale: f64| (scale * t).sin() * 25f64.to_radians();
        let turn = DMat3::from_rotation_z(angle(0.7)) * DMat3::from_rotation_x(angle(1.3));
        let mut pose = golden_view.world_from_camera;
        pose.rotation = turn * pose.rotation;
        pose.translation += DVec3::new((0.9 * t).sin(), (0.5 * t).cos(), (0.3 * t).sin()) * 0.6;
        let view = CameraView::with_habitat_clip(k, pose);
        let (gpu, cpu) = render_both(&scene, &view, Outputs::ALL);
        let a = agreement(&gpu, &cpu);
        total.num_pixels += a.num_pixels;
        total.id_mismatches += a.id_mismatches;
        total.max_depth_rel = total.max_depth_rel.max(a.max_depth_rel);
        total.rgb_off_by_more_than_one += a.rgb_off_by_more_than_one;
        for c in 0..3 {
            total.rgb_mean_abs[c] += a.rgb_mean_abs[c] / 24.0;
        }
    }
    println!("CPU vs GPU over 24 poses: {total:?}");
    assert!(
        total.id_mismatches * 1000 <= total.num_pixels
            && total.max_depth_rel <= 1e-5
            && total.rgb_off_by_more_than_one * 1000 <= total.num_pixels,
        "{total:?}"
    );
}

/// The render command moves these into a render thread; the annotator shares the context.
#[test]
fn gpu_types_are_send_and_sync() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<GpuContext>();
    send_sync::<SceneGpu>();
    fn send<T: Send>() {}
    send::<FrameRenderer>();
    send::<renderer::gpu::FrameTicket>();
}
