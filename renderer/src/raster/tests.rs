//! Analytic checks of the CPU rasteriser that need no GPU (the comparisons with the GPU path and
//! the golden images are in `renderer/tests/gpu_render.rs`).

use glam::{DVec3, Vec3};
use schema::{Intrinsics, Pose};

use super::{CpuRenderer, CpuScene};
use crate::{CameraView, ColorSource, CpuMesh, Outputs, RenderError};

/// Intrinsics of 90 degrees horizontal field of view: f = W / 2, principal point at the centre.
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

/// Appends the quad `corners` (camera = world coordinates) as triangles (0,1,2), (0,2,3).
fn quad(mesh: &mut CpuMesh, corners: [DVec3; 4], color: [u8; 3], id: u32) {
    let base = mesh.positions.len() as u32;
    for c in corners {
        mesh.positions.push(c.as_vec3());
        mesh.normals.push(Vec3::Z);
        mesh.colors.push(color);
    }
    mesh.triangles.push([base, base + 1, base + 2]);
    mesh.triangles.push([base, base + 2, base + 3]);
    mesh.triangle_instance_ids.extend([id, id]);
    let face = mesh.num_source_faces;
    mesh.triangle_source_faces.extend([face, face]);
    mesh.num_source_faces += 1;
}

/// A fronto-parallel rectangle at depth `z` over continuous pixels `u0..u1` x `v0..v1`.
fn rect(mesh: &mut CpuMesh, k: &Intrinsics, u: (f64, f64), v: (f64, f64), z: f64, id: u32) {
    let x = |u: f64| (u - k.cx) / k.fx * z;
    let y = |v: f64| (v - k.cy) / k.fy * z;
    let corners = [
        DVec3::new(x(u.0), y(v.0), z),
        DVec3::new(x(u.1), y(v.0), z),
        DVec3::new(x(u.1), y(v.1), z),
        DVec3::new(x(u.0), y(v.1), z),
    ];
    quad(mesh, corners, [id as u8 * 40, 100, 200], id);
}

fn render(mesh: &CpuMesh, k: Intrinsics, outputs: Outputs) -> crate::RenderedFrame {
    let scene = CpuScene::new(mesh, ColorSource::VertexColors(mesh)).expect("valid mesh");
    let mut renderer = CpuRenderer::new(k.width, k.height).expect("valid size");
    let view = CameraView::with_habitat_clip(k, Pose::IDENTITY);
    renderer
        .render(&scene, &view, outputs)
        .expect("renderable view")
}

/// The xorshift64 sequence (shifts 13, 7, 17) from `seed`: the fixed pseudo-random input of
/// the raster tests.
pub(super) fn xorshift(seed: u64) -> impl FnMut() -> u64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    }
}

/// The image's 1 / w bits and winners, band after band, after rasterising `bins` alone (one
/// `Single` mesh) over a first phase that left 1 / w `first(i)` at pixel `i` (`u32::MAX` its
/// winner, 0 where `first(i)` is 0): the band rasteriser as a frame runs it, for the tests of
/// the setup paths.
pub(super) fn rasterize_image(
    bins: &super::bins::JobBins,
    width: usize,
    height: usize,
    first: impl Fn(usize) -> f32,
) -> Vec<(u32, u32)> {
    use super::bins::BAND_ROWS;
    use super::rasterize::{BandArea, Single, rasterize_band};
    let mut out = Vec::with_capacity(width * height);
    for band in 0..height.div_ceil(BAND_ROWS) {
        let rows = BAND_ROWS.min(height - band * BAND_ROWS);
        let start = band * BAND_ROWS * width;
        let mut inv_w: Vec<f32> = (start..start + rows * width).map(&first).collect();
        let mut ids: Vec<u32> = inv_w
            .iter()
            .map(|&z| if z > 0.0 { u32::MAX } else { 0 })
            .collect();
        let area = BandArea {
            band,
            first_row: band * BAND_ROWS,
            width,
            rows,
            inv_far: 0.01,
        };
        let mut pixels = Single {
            inv_w: &mut inv_w,
            ids: &mut ids,
        };
        rasterize_band(std::slice::from_ref(bins), area, &mut pixels);
        out.extend(inv_w.iter().map(|v| v.to_bits()).zip(ids));
    }
    out
}

#[test]
fn plane_and_box_have_exact_depth_ids_and_pixel_bounds() {
    let k = hfov_90(64, 48);
    let mut mesh = CpuMesh::default();
    // A plane behind everything at z = 2.5 (id 1) and a box at z = 1.25 (id 2) over pixels
    // 10.25..20.75 x 5.25..30.75: it covers the pixel centres 10.5..=20.5, 5.5..=30.5.
    rect(&mut mesh, &k, (-10.0, 80.0), (-10.0, 60.0), 2.5, 1);
    rect(&mut mesh, &k, (10.25, 20.75), (5.25, 30.75), 1.25, 2);
    let frame = render(&mesh, k, Outputs::ALL);
    for j in 0..48 {
        for i in 0..64 {
            let n = j * 64 + i;
            let inside = (10..=20).contains(&i) && (5..=30).contains(&j);
            let (id, z) = if inside { (2, 1.25) } else { (1, 2.5) };
            assert_eq!(frame.instance_ids[n], id, "pixel ({i}, {j})");
            assert!(
                (frame.depth_meters[n] - z).abs() < 1e-6,
                "{}",
                frame.depth_meters[n]
            );
            // Flat colours interpolate to themselves.
            assert_eq!(&frame.rgb[3 * n..3 * n + 3], &[id as u8 * 40, 100, 200]);
        }
    }
}

#[test]
fn shared_edges_through_pixel_centres_follow_the_top_left_rule() {
    // Rectangles meeting at u = 16.5 (the centres of column 16) and v = 8.5 (row 8): a centre on
    // an edge belongs to the rectangle whose left or top edge it is (Vulkan's top-left rule), so
    // column 16 is the right rectangle's and row 8 the lower one's; no pixel is lost or doubled.
    let k = hfov_90(32, 16);
    let mut mesh = CpuMesh::default();
    rect(&mut mesh, &k, (0.0, 16.5), (0.0, 8.5), 2.0, 1);
    rect(&mut mesh, &k, (16.5, 32.0), (0.0, 8.5), 2.0, 2);
    rect(&mut mesh, &k, (0.0, 16.5), (8.5, 16.0), 2.0, 3);
    rect(&mut mesh, &k, (16.5, 32.0), (8.5, 16.0), 2.0, 4);
    let frame = render(&mesh, k, Outputs::DEPTH_INSTANCE);
    assert!(frame.rgb.is_empty());
    for j in 0..16 {
        for i in 0..32 {
            let want = 1 + u32::from(i >= 16) + 2 * u32::from(j >= 8);
            assert_eq!(frame.instance_ids[j * 32 + i], want, "pixel ({i}, {j})");
        }
    }
}

#[test]
fn floor_reaching_behind_the_camera_is_clipped_at_the_near_plane() {
    // The floor y = 1 (1 m below the optical axis, y down) from z = -10 to z = 10: a pixel row
    // v (centre v + 1/2 > cy) sees it at z = fy / (v + 1/2 - cy) when that is <= 10.
    let k = hfov_90(64, 48);
    let mut mesh = CpuMesh::default();
    let c = |x: f64, z: f64| DVec3::new(x, 1.0, z);
    quad(
        &mut mesh,
        [
            c(-50.0, -10.0),
            c(50.0, -10.0),
            c(50.0, 10.0),
            c(-50.0, 10.0),
        ],
        [9, 9, 9],
        7,
    );
    let frame = render(&mesh, k, Outputs::DEPTH_INSTANCE);
    let mut hits = 0;
    for j in 0..48 {
        let dv = f64::from(j) + 0.5 - k.cy;
        for i in 0..64 {
            let n = (j * 64 + i) as usize;
            let z = if dv > 0.0 { k.fy / dv } else { f64::INFINITY };
            if z <= 9.9 {
                hits += 1;
                assert_eq!(frame.instance_ids[n], 7, "pixel ({i}, {j})");
                let got = f64::from(frame.depth_meters[n]);
                assert!(
                    (got - z).abs() <= 1e-5 * z,
                    "pixel ({i}, {j}): {got} vs {z}"
                );
            } else if z > 10.1 {
                assert_eq!(frame.depth_meters[n], 0.0, "pixel ({i}, {j})");
            }
        }
    }
    // z <= 9.9 from dv >= 32 / 9.9, i.e. rows 27..=47: 21 rows of 64 pixels.
    assert_eq!(hits, 64 * 21, "{hits}");
}

#[test]
fn errors_for_bad_requests() {
    let k = hfov_90(16, 8);
    let mut mesh = CpuMesh::default();
    rect(&mut mesh, &k, (0.0, 8.0), (0.0, 8.0), 1.0, 1);
    let scene = CpuScene::new(&mesh, ColorSource::None).expect("valid mesh");
    let mut renderer = CpuRenderer::new(16, 8).expect("valid size");
    let view = CameraView::with_habitat_clip(k, Pose::IDENTITY);
    assert!(matches!(
        renderer.render(&scene, &view, Outputs::ALL),
        Err(RenderError::NoColorSource)
    ));
    let other = CameraView::with_habitat_clip(hfov_90(17, 8), Pose::IDENTITY);
    assert!(matches!(
        renderer.render(&scene, &other, Outputs::DEPTH_INSTANCE),
        Err(RenderError::SizeMismatch { .. })
    ));
    assert!(matches!(
        CpuRenderer::new(0, 8),
        Err(RenderError::ImageSize { .. })
    ));
    let mut bad = mesh.clone();
    bad.triangles[1][2] = 999;
    let err = CpuScene::new(&bad, ColorSource::None).expect_err("bad index");
    assert!(err.to_string().contains("triangle 1"), "{err}");
}

/// A deterministic jumble of tilted, overlapping quads in front of the camera (z from 1 to 3),
/// every third one repeated with its corners rotated and another id (the same surface: ties in
/// depth), for comparing rendering paths pixel for pixel.
fn jumble(num_quads: usize) -> CpuMesh {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut mesh = CpuMesh::default();
    for q in 0..num_quads {
        let centre = DVec3::new(next() * 3.0 - 1.5, next() * 2.0 - 1.0, 1.0 + 2.0 * next());
        let du = DVec3::new(next() * 0.8, next() * 0.3, next() * 0.6 - 0.3);
        let dv = DVec3::new(next() * 0.3, next() * 0.8, next() * 0.6 - 0.3);
        let corners = [
            centre - du - dv,
            centre + du - dv,
            centre + du + dv,
            centre - du + dv,
        ];
        let color = [(q * 37 % 256) as u8, (q * 91 % 256) as u8, 128];
        quad(&mut mesh, corners, color, 1 + q as u32);
        if q % 3 == 0 {
            let [a, b, c, d] = corners;
            quad(
                &mut mesh,
                [b, c, d, a],
                [color[1], color[0], 7],
                1000 + q as u32,
            );
        }
    }
    mesh
}

fn assert_same_frames(a: &crate::RenderedFrame, b: &crate::RenderedFrame, what: &str) {
    let bits = |f: &crate::RenderedFrame| {
        f.depth_meters
            .iter()
            .map(|d| d.to_bits())
            .collect::<Vec<_>>()
    };
    assert!(bits(a) == bits(b), "{what}: depth differs");
    assert!(a.instance_ids == b.instance_ids, "{what}: ids differ");
    assert!(a.rgb == b.rgb, "{what}: rgb differs");
}

/// PTex for the quads of `mesh` (made of quads): `tile x tile` texels per quad, numbered apart,
/// in two sub-meshes of interleaved faces in reverse order (so that the PTex drawing order is
/// not the semantic mesh's).
fn ptex_of(mesh: &CpuMesh, tile: u32) -> crate::ptex::PtexScene {
    let quads = crate::ptex::quads_from_mesh(mesh).expect("quads");
    let blocks: Vec<Vec<u32>> = (0..2)
        .map(|b| {
            (0..quads.len() as u32)
                .rev()
                .filter(|q| q % 2 == b)
                .collect()
        })
        .collect();
    let atlases = blocks
        .iter()
        .map(|block| {
            let dim = tile * (block.len() as f64).sqrt().ceil() as u32;
            let halves = (0..3 * dim * dim)
                .map(|i| half::f16::from_f32(f32::from((i * 7919 % 97) as u8) / 50.0).to_bits())
                .collect();
            crate::ptex::PtexAtlas::from_halves(dim, halves).expect("atlas")
        })
        .collect();
    crate::ptex::PtexScene::new(mesh.positions.clone(), quads, tile, blocks, atlases)
        .expect("ptex scene")
}

#[test]
fn twin_meshes_render_in_one_pass_as_in_two() {
    // The one-pass path for a colour mesh made of the semantic mesh's triangles must give the
    // two-pass result pixel for pixel, with the PTex quads drawn in another order (two
    // sub-meshes of interleaved faces) so that ties between the overlapping surfaces break
    // differently in the two meshes.
    let mesh = jumble(120);
    let ptex = ptex_of(&mesh, 2);
    let k = hfov_90(96, 64);
    let mut renderer = CpuRenderer::new(k.width, k.height).expect("valid size");
    for color in [ColorSource::VertexColors(&mesh), ColorSource::Ptex(&ptex)] {
        let twins = CpuScene::new(&mesh, color).expect("valid mesh");
        assert!(twins.has_twin_meshes());
        let two_pass = CpuScene::new(&mesh, color)
            .expect("valid mesh")
            .without_twins();
        for step in 0..4 {
            let pose = Pose {
                rotation: glam::DMat3::from_rotation_y(0.15 * f64::from(step)),
                translation: DVec3::new(0.2 * f64::from(step), 0.0, -0.5 * f64::from(step)),
            };
            let view = CameraView::with_habitat_clip(k, pose);
            let a = renderer
                .render(&twins, &view, Outputs::ALL)
                .expect("render");
            let b = renderer
                .render(&two_pass, &view, Outputs::ALL)
                .expect("render");
            assert!(a.depth_meters.iter().filter(|&&d| d > 0.0).count() > 1000);
            assert_same_frames(&a, &b, &format!("step {step}"));
        }
    }
}

/// A fronto-parallel rectangle at depth `z` over pixels `u` x `v`, cut into `n` x `n` quads.
fn grid(mesh: &mut CpuMesh, k: &Intrinsics, u: (f64, f64), v: (f64, f64), z: f64, n: usize) {
    let x = |u: f64| (u - k.cx) / k.fx * z;
    let y = |v: f64| (v - k.cy) / k.fy * z;
    let at = |i: usize, j: usize| {
        let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
        DVec3::new(x(u.0 + s * (u.1 - u.0)), y(v.0 + t * (v.1 - v.0)), z)
    };
    for j in 0..n {
        for i in 0..n {
            let id = 5000 + (j * n + i) as u32;
            let corners = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            quad(mesh, corners, [(i * 5) as u8, (j * 5) as u8, 60], id);
        }
    }
}

#[test]
fn occlusion_culling_between_frames_leaves_every_frame_unchanged() {
    // A finely cut back wall (z = 3, 2 x 48 x 48 triangles: nine clusters), a near occluder over
    // the left 60 of 96 columns (z = 1.2) and the jumble of overlapping quads (ties in depth):
    // rendering a path with one renderer (each frame's first phase is the last frame's winning
    // meshlets, the rest tested against its depth tiles) must give what a fresh renderer (no
    // history: everything drawn) gives, bit for bit, while some meshlets are left out.
    let k = hfov_90(96, 64);
    let mut mesh = jumble(200);
    grid(&mut mesh, &k, (-20.0, 116.0), (-20.0, 84.0), 3.0, 48);
    grid(&mut mesh, &k, (-30.0, 60.0), (-30.0, 94.0), 1.2, 32);
    let twins = CpuScene::new(&mesh, ColorSource::VertexColors(&mesh)).expect("valid mesh");
    let two_pass = CpuScene::new(&mesh, ColorSource::VertexColors(&mesh))
        .expect("valid mesh")
        .without_twins();
    let cases = [
        (&twins, Outputs::ALL, "one pass"),
        (&two_pass, Outputs::ALL, "two passes"),
        (&twins, Outputs::DEPTH_INSTANCE, "depth and ids"),
    ];
    for (scene, outputs, what) in cases {
        let mut along_path = CpuRenderer::new(k.width, k.height).expect("valid size");
        let mut hidden = 0;
        // A walk of small steps with jumps (the history of a far view), from a fixed seed.
        let mut bits = xorshift(0x9e37_79b9_7f4a_7c15_u64);
        let mut next = move || (bits() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let (mut yaw, mut position) = (0.0, DVec3::ZERO);
        for step in 0..16 {
            let size = if step % 8 == 7 { 1.0 } else { 0.05 };
            yaw += size * next();
            position += size * DVec3::new(next(), next(), next());
            let pose = Pose {
                rotation: glam::DMat3::from_rotation_y(yaw),
                translation: position,
            };
            let view = CameraView::with_habitat_clip(k, pose);
            let a = along_path.render(scene, &view, outputs).expect("render");
            hidden += along_path.hidden_meshlets();
            assert!(
                along_path.recorded_meshlets() > 0,
                "{what}, step {step}: none recorded"
            );
            let mut fresh = CpuRenderer::new(k.width, k.height).expect("valid size");
            let b = fresh.render(scene, &view, outputs).expect("render");
            assert_eq!(fresh.hidden_meshlets(), 0, "no history, nothing left out");
            assert_same_frames(&a, &b, &format!("{what}, step {step}"));
        }
        assert!(hidden > 0, "{what}: no meshlet was left out");
    }
}

#[test]
fn a_surface_revealed_between_frames_is_drawn() {
    // A back wall of two triangles (z = 3) fills the view; a finely cut patch (z = 2.5, 40 x 40
    // quads: several clusters, 100 meshlets) is hidden behind a near card (z = 1) in the first
    // view. Moving the camera 0.5 m sideways shifts the card by f t / z = 24 pixels and the patch
    // by 9.6, so a strip of the patch appears in front of the wall. The patch's meshlets won no
    // pixel in the first frame and the wall (first phase) covers their tiles, so only the depth
    // bound keeps them: the second frame must equal a fresh render (where the strip is visible).
    let k = hfov_90(96, 64);
    let mut mesh = CpuMesh::default();
    rect(&mut mesh, &k, (-200.0, 300.0), (-200.0, 300.0), 3.0, 1);
    grid(&mut mesh, &k, (40.0, 56.0), (20.0, 44.0), 2.5, 40);
    rect(&mut mesh, &k, (30.0, 66.0), (10.0, 54.0), 1.0, 2);
    let scene = CpuScene::new(&mesh, ColorSource::VertexColors(&mesh)).expect("valid mesh");
    let mut along_path = CpuRenderer::new(k.width, k.height).expect("valid size");
    let view = |x: f64| {
        let pose = Pose {
            rotation: glam::DMat3::IDENTITY,
            translation: DVec3::new(x, 0.0, 0.0),
        };
        CameraView::with_habitat_clip(k, pose)
    };
    let first = along_path
        .render(&scene, &view(0.0), Outputs::ALL)
        .expect("render");
    assert!(
        first.instance_ids.iter().all(|&id| id < 5000),
        "the patch is hidden in the first view"
    );
    let second = along_path
        .render(&scene, &view(0.5), Outputs::ALL)
        .expect("render");
    let fresh = CpuRenderer::new(k.width, k.height)
        .expect("valid size")
        .render(&scene, &view(0.5), Outputs::ALL)
        .expect("render");
    let revealed = fresh.instance_ids.iter().filter(|&&id| id >= 5000).count();
    assert!(
        revealed > 20,
        "{revealed} pixels of the patch in the second view"
    );
    assert_same_frames(&second, &fresh, "after the move");
}

#[test]
fn the_baseline_and_the_detected_instruction_set_give_the_same_frames() {
    // The triangle setup and the colour shading run in the instruction set the CPU has
    // (`isa.rs`: AVX2 on most x86-64 machines, as on CI); forced to the baseline they must give
    // the same frames bit for bit, with vertex colours and with PTex (tiles of 3 x 3 texels, so
    // that footprints reach into the neighbours). A fine grid (sub-pixel to 2-pixel triangles:
    // the lanes of `small.rs`) behind the jumble of larger overlapping quads (the per-triangle
    // path), along a short path so that both phases and the occlusion test run. On a CPU
    // without AVX2 both renderers run the baseline.
    let k = hfov_90(96, 64);
    let mut mesh = jumble(150);
    grid(&mut mesh, &k, (-20.0, 116.0), (-20.0, 84.0), 3.0, 120);
    let ptex = ptex_of(&mesh, 3);
    for color in [ColorSource::VertexColors(&mesh), ColorSource::Ptex(&ptex)] {
        let scene = CpuScene::new(&mesh, color).expect("valid mesh");
        let mut detected = CpuRenderer::new(k.width, k.height).expect("valid size");
        let mut baseline = CpuRenderer::new(k.width, k.height).expect("valid size");
        baseline.use_baseline();
        for step in 0..6 {
            let pose = Pose {
                rotation: glam::DMat3::from_rotation_y(0.07 * f64::from(step)),
                translation: DVec3::new(0.1 * f64::from(step), 0.05, -0.2 * f64::from(step)),
            };
            let view = CameraView::with_habitat_clip(k, pose);
            for outputs in [Outputs::ALL, Outputs::DEPTH_INSTANCE] {
                let a = detected.render(&scene, &view, outputs).expect("render");
                let b = baseline.render(&scene, &view, outputs).expect("render");
                assert!(a.depth_meters.iter().filter(|&&d| d > 0.0).count() > 4000);
                assert_same_frames(
                    &a,
                    &b,
                    &format!("step {step}, {}", super::instruction_set()),
                );
            }
        }
    }
}

#[test]
fn a_reused_frame_is_cleared_where_the_next_view_hits_nothing() {
    // The frame buffers are cleared band by band while rendering (`Band::clear`): a frame
    // reused from a view that filled it must come out as a fresh render of the next view, here
    // one that looks away from most of the scene (the reference is the fresh render).
    let k = hfov_90(96, 64);
    let mut mesh = jumble(150);
    grid(&mut mesh, &k, (-20.0, 116.0), (-20.0, 84.0), 3.0, 40);
    let scene = CpuScene::new(&mesh, ColorSource::VertexColors(&mesh)).expect("valid mesh");
    let mut renderer = CpuRenderer::new(k.width, k.height).expect("valid size");
    let full = CameraView::with_habitat_clip(k, Pose::IDENTITY);
    let away = CameraView::with_habitat_clip(
        k,
        Pose {
            rotation: glam::DMat3::from_rotation_y(1.2),
            translation: DVec3::ZERO,
        },
    );
    for outputs in [Outputs::ALL, Outputs::DEPTH_INSTANCE] {
        let mut reused = renderer
            .render(&scene, &full, Outputs::ALL)
            .expect("render");
        assert!(
            reused.depth_meters.iter().all(|&d| d > 0.0),
            "the first view fills the frame"
        );
        renderer
            .render_into(&scene, &away, outputs, &mut reused)
            .expect("render");
        let fresh = renderer.render(&scene, &away, outputs).expect("render");
        let empty = fresh.depth_meters.iter().filter(|&&d| d == 0.0).count();
        assert!(
            empty > 1000,
            "the second view misses the scene on {empty} pixels"
        );
        assert_same_frames(&reused, &fresh, "reused frame");
    }
}
