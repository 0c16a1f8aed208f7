//! Frames per second of the headless renderer at 960 x 540 (90 degree field of view):
//! depth + instance, and RGB + depth + instance (vertex colours and PTex), single frames and
//! pipelined (two readback slots); and the same outputs from the CPU rasteriser
//! (`renderer::raster`, group `raster_960x540`, all cores through rayon).
//!
//! Scene: `RENDER_BENCH_SCENE=<scene dir>` (e.g. one written by
//! `replica-ssg synth --scale replica`) loads `habitat/mesh_semantic.ply`, `mesh.ply` and its
//! PTex textures; without it a room of about 1,000,000 quads with PTex atlases is generated here.
//! Criterion reports `elem/s` = frames per second. Run on lavapipe with
//! `WGPU_BACKEND=vulkan cargo bench -p renderer --bench bench_render`.
#![expect(clippy::unwrap_used, reason = "benchmark setup")]

use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{DMat3, DVec3, Vec3};
use renderer::CpuMesh;
use renderer::gpu::{CameraView, ColorSource, FrameRenderer, GpuContext, Outputs, SceneGpu};
use renderer::ptex::{PtexAtlas, PtexScene};
use renderer::raster::{CpuRenderer, CpuScene};
use schema::{Intrinsics, Pose};

/// A tessellated room: floor, ceiling and four walls of `cell`-sized quads plus a few boxes.
fn generated_room(target_quads: usize) -> CpuMesh {
    let (sx, sy, sz) = (8.0f32, 6.0f32, 3.0f32);
    let area = 2.0 * (sx * sy + sx * sz + sy * sz);
    let cell = (area / target_quads as f32).sqrt();
    let mut mesh = CpuMesh::default();
    let mut plane = |origin: Vec3, du: Vec3, dv: Vec3, id: u32| {
        let nu = (du.length() / cell).ceil() as u32;
        let nv = (dv.length() / cell).ceil() as u32;
        let base = mesh.positions.len() as u32;
        for j in 0..=nv {
            for i in 0..=nu {
                let p = origin + du * (i as f32 / nu as f32) + dv * (j as f32 / nv as f32);
                mesh.positions.push(p);
                mesh.normals.push(du.cross(dv).normalize_or_zero());
                mesh.colors.push([
                    (i * 7 % 256) as u8,
                    (j * 5 % 256) as u8,
                    (id * 40 % 256) as u8,
                ]);
            }
        }
        for j in 0..nv {
            for i in 0..nu {
                let v = |a: u32, b: u32| base + b * (nu + 1) + a;
                let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
                let face = mesh.num_source_faces;
                mesh.triangles.push([a, b, c]);
                mesh.triangles.push([a, c, d]);
                mesh.triangle_instance_ids.extend([id, id]);
                mesh.triangle_source_faces.extend([face, face]);
                mesh.num_source_faces += 1;
            }
        }
    };
    let (x, y, z) = (Vec3::X, Vec3::Y, Vec3::Z);
    plane(Vec3::ZERO, x * sx, y * sy, 1);
    plane(z * sz, x * sx, y * sy, 2);
    plane(Vec3::ZERO, x * sx, z * sz, 3);
    plane(y * sy, x * sx, z * sz, 4);
    plane(Vec3::ZERO, y * sy, z * sz, 5);
    plane(x * sx, y * sy, z * sz, 6);
    for (k, (lo, size)) in [
        (Vec3::new(2.0, 3.0, 0.0), Vec3::new(1.2, 0.8, 0.75)),
        (Vec3::new(5.0, 4.0, 0.0), Vec3::new(0.6, 0.6, 1.8)),
        (Vec3::new(3.5, 1.0, 0.0), Vec3::new(2.0, 0.5, 0.45)),
    ]
    .into_iter()
    .enumerate()
    {
        let id = 10 + k as u32;
        let (dx, dy, dz) = (x * size.x, y * size.y, z * size.z);
        plane(lo, dx, dy, id);
        plane(lo + dz, dx, dy, id);
        plane(lo, dx, dz, id);
        plane(lo + dy, dx, dz, id);
        plane(lo, dy, dz, id);
        plane(lo + dx, dy, dz, id);
    }
    mesh
}

/// PTex for a generated mesh: one sub-mesh in file order, tile size 4, hashed texel values.
fn generated_ptex(mesh: &CpuMesh) -> PtexScene {
    let quads = renderer::ptex::quads_from_mesh(mesh).unwrap();
    let tile = 4u32;
    let per_side = (quads.len() as f64).sqrt().ceil() as u32;
    let dim = per_side * tile;
    let halves = (0..3 * u64::from(dim) * u64::from(dim))
        .map(|i| half::f16::from_f32(((i * 2_654_435_761) % 12_000) as f32 / 100.0).to_bits())
        .collect();
    let atlas = PtexAtlas::from_halves(dim, halves).unwrap();
    let blocks = vec![(0..quads.len() as u32).collect()];
    PtexScene::new(mesh.positions.clone(), quads, tile, blocks, vec![atlas]).unwrap()
}

struct BenchScene {
    name: String,
    semantic: CpuMesh,
    vertex_colors: CpuMesh,
    ptex: Option<PtexScene>,
    world_from_camera: Pose,
}

fn load_scene() -> BenchScene {
    if let Some(dir) = std::env::var_os("RENDER_BENCH_SCENE").map(PathBuf::from) {
        let semantic =
            renderer::mesh::load_replica_ply(&dir.join("habitat/mesh_semantic.ply")).unwrap();
        let color = renderer::mesh::load_replica_ply(&dir.join("mesh.ply")).unwrap();
        let ptex = PtexScene::is_available(&dir).then(|| PtexScene::load(&dir, &color).unwrap());
        let bounds = semantic.bounds().unwrap();
        let centre = bounds.center().as_dvec3();
        return BenchScene {
            name: format!("{} ({} quads)", dir.display(), semantic.num_source_faces),
            world_from_camera: look_along_y(
                centre - DVec3::new(0.0, 0.3 * f64::from(bounds.size().y), 0.0),
            ),
            semantic,
            vertex_colors: color,
            ptex,
        };
    }
    let mesh = generated_room(1_000_000);
    let ptex = generated_ptex(&mesh);
    BenchScene {
        name: format!("generated room ({} quads)", mesh.num_source_faces),
        world_from_camera: look_along_y(DVec3::new(4.0, 0.5, 1.5)),
        semantic: mesh.clone(),
        vertex_colors: mesh,
        ptex: Some(ptex),
    }
}

/// A camera at `position` looking along world +Y, image down = world -Z.
fn look_along_y(position: DVec3) -> Pose {
    Pose {
        rotation: DMat3::from_cols(DVec3::X, DVec3::NEG_Z, DVec3::Y),
        translation: position,
    }
}

fn bench_render(c: &mut Criterion) {
    let ctx = GpuContext::new_headless().unwrap_or_else(|e| panic!("{e}"));
    let scene = load_scene();
    eprintln!(
        "bench_render: adapter {:?}, scene {}",
        ctx.adapter_name(),
        scene.name
    );
    let intrinsics = Intrinsics::from_hfov(960, 540, 90.0);
    let view = CameraView::with_habitat_clip(intrinsics, scene.world_from_camera);
    let start = std::time::Instant::now();
    let vertex_scene = SceneGpu::upload(
        &ctx,
        &scene.semantic,
        ColorSource::VertexColors(&scene.vertex_colors),
    )
    .unwrap();
    eprintln!(
        "bench_render: upload semantic + vertex colours {:.2} s",
        start.elapsed().as_secs_f64()
    );
    let start = std::time::Instant::now();
    let ptex_scene = scene
        .ptex
        .as_ref()
        .map(|p| SceneGpu::upload(&ctx, &scene.semantic, ColorSource::Ptex(p)).unwrap());
    eprintln!(
        "bench_render: upload semantic + PTex {:.2} s",
        start.elapsed().as_secs_f64()
    );
    let mut frames = FrameRenderer::new(&ctx, 960, 540).unwrap();
    let hit = frames
        .render(&ctx, &vertex_scene, &view, Outputs::DEPTH_INSTANCE)
        .unwrap();
    let num_hit = hit.instance_ids.iter().filter(|&&i| i != 0).count();
    eprintln!(
        "bench_render: {num_hit} of {} pixels hit",
        hit.instance_ids.len()
    );

    let mut group = c.benchmark_group("render_960x540");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(15));
    group.throughput(Throughput::Elements(1));
    group.bench_function("depth_instance", |b| {
        b.iter(|| {
            frames
                .render(&ctx, &vertex_scene, &view, Outputs::DEPTH_INSTANCE)
                .unwrap()
        });
    });
    group.bench_function("rgb_vertex_colors_depth_instance", |b| {
        b.iter(|| {
            frames
                .render(&ctx, &vertex_scene, &view, Outputs::ALL)
                .unwrap()
        });
    });
    if let Some(ptex_scene) = &ptex_scene {
        group.bench_function("rgb_ptex_depth_instance", |b| {
            b.iter(|| {
                frames
                    .render(&ctx, ptex_scene, &view, Outputs::ALL)
                    .unwrap()
            });
        });
        // Two frames in flight: frame N+1 renders while frame N is read back.
        group.bench_function("rgb_ptex_depth_instance_pipelined", |b| {
            b.iter_custom(|iters| {
                let start = std::time::Instant::now();
                let mut pending = std::collections::VecDeque::new();
                for _ in 0..iters {
                    if pending.len() == frames.num_slots() {
                        let ticket = pending.pop_front().unwrap();
                        std::hint::black_box(frames.finish(&ctx, ticket).unwrap());
                    }
                    pending.push_back(
                        frames
                            .submit(&ctx, ptex_scene, &view, Outputs::ALL)
                            .unwrap(),
                    );
                }
                for ticket in pending {
                    std::hint::black_box(frames.finish(&ctx, ticket).unwrap());
                }
                start.elapsed()
            });
        });
    }
    group.finish();
}

fn bench_raster(c: &mut Criterion) {
    let scene = load_scene();
    eprintln!(
        "bench_raster: {} on {} threads",
        scene.name,
        rayon::current_num_threads()
    );
    let intrinsics = Intrinsics::from_hfov(960, 540, 90.0);
    let view = CameraView::with_habitat_clip(intrinsics, scene.world_from_camera);
    let start = std::time::Instant::now();
    let vertex_scene = CpuScene::new(
        &scene.semantic,
        ColorSource::VertexColors(&scene.vertex_colors),
    )
    .unwrap();
    let ptex_scene = scene
        .ptex
        .as_ref()
        .map(|p| CpuScene::new(&scene.semantic, ColorSource::Ptex(p)).unwrap());
    eprintln!(
        "bench_raster: scene preparation {:.2} s",
        start.elapsed().as_secs_f64()
    );
    let mut renderer = CpuRenderer::new(960, 540).unwrap();
    let mut frame = renderer::RenderedFrame::default();
    let mut group = c.benchmark_group("raster_960x540");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.throughput(Throughput::Elements(1));
    group.bench_function("depth_instance", |b| {
        b.iter(|| {
            renderer
                .render_into(&vertex_scene, &view, Outputs::DEPTH_INSTANCE, &mut frame)
                .unwrap();
        });
    });
    group.bench_function("rgb_vertex_colors_depth_instance", |b| {
        b.iter(|| {
            renderer
                .render_into(&vertex_scene, &view, Outputs::ALL, &mut frame)
                .unwrap();
        });
    });
    if let Some(ptex_scene) = &ptex_scene {
        group.bench_function("rgb_ptex_depth_instance", |b| {
            b.iter(|| {
                renderer
                    .render_into(ptex_scene, &view, Outputs::ALL, &mut frame)
                    .unwrap();
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench_render, bench_raster);
criterion_main!(benches);
