//! Replica PLY loading throughput: a Replica-scale `mesh_semantic.ply` (1000 x 1000 = 1 million
//! quads, about 1 million vertices, 46 MB) written with the crate's own writer to a temporary
//! file, then read through the fast path and through `ply-rs-bw`. See `benches/README.md`.

use std::hint::black_box;
use std::path::Path;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use renderer::mesh::{PlyOptions, ReplicaQuadMesh, load_ply_with};

/// An `n` x `n` grid of quads with varying heights, normals, colours and object ids.
fn grid(n: u32) -> ReplicaQuadMesh {
    let num_vertices = ((n + 1) * (n + 1)) as usize;
    let mut mesh = ReplicaQuadMesh {
        positions: Vec::with_capacity(num_vertices),
        normals: Vec::with_capacity(num_vertices),
        colors: Vec::with_capacity(num_vertices),
        quads: Vec::with_capacity((n * n) as usize),
        quad_object_ids: Vec::with_capacity((n * n) as usize),
    };
    for y in 0..=n {
        for x in 0..=n {
            let (fx, fy) = (x as f32 * 0.01, y as f32 * 0.01);
            mesh.positions.push([fx, fy, (fx * 3.0).sin() * 0.2]);
            mesh.normals.push([0.0, fy.sin(), fy.cos()]);
            mesh.colors
                .push([(x % 256) as u8, (y % 256) as u8, ((x ^ y) % 256) as u8]);
        }
    }
    for y in 0..n {
        for x in 0..n {
            let v = y * (n + 1) + x;
            mesh.quads.push([v, v + 1, v + n + 2, v + n + 1]);
            mesh.quad_object_ids.push(((x / 37 + y / 23) % 400) as u16);
        }
    }
    mesh
}

fn write_grid(dir: &Path, n: u32) -> std::path::PathBuf {
    let path = dir.join(format!("mesh_semantic_{n}.ply"));
    grid(n)
        .write_semantic_ply(&path)
        .expect("write the benchmark mesh");
    path
}

fn bench_load(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let general = PlyOptions {
        fast_path: false,
        ..PlyOptions::REPLICA
    };
    let mut group = c.benchmark_group("replica_semantic_ply");
    // Grid sides 10, 32, 100, 1000: 100, 1024, 10_000 and 1_000_000 quads.
    for n in [10_u32, 32, 100, 1000] {
        let path = write_grid(dir.path(), n);
        let num_quads = u64::from(n * n);
        group.throughput(Throughput::Elements(num_quads));
        if n >= 1000 {
            group.sample_size(10);
        }
        // The floor: reading the bytes alone.
        group.bench_with_input(BenchmarkId::new("std_fs_read", num_quads), &path, |b, p| {
            b.iter(|| black_box(std::fs::read(p).expect("read")));
        });
        group.bench_with_input(BenchmarkId::new("quads_fast", num_quads), &path, |b, p| {
            b.iter(|| black_box(ReplicaQuadMesh::read_ply(p).expect("load")));
        });
        group.bench_with_input(
            BenchmarkId::new("cpu_mesh_fast", num_quads),
            &path,
            |b, p| b.iter(|| black_box(load_ply_with(p, PlyOptions::REPLICA).expect("load"))),
        );
        group.bench_with_input(
            BenchmarkId::new("cpu_mesh_ply_rs_bw", num_quads),
            &path,
            |b, p| b.iter(|| black_box(load_ply_with(p, general).expect("load"))),
        );
    }
    group.finish();

    let mut group = c.benchmark_group("replica_semantic_ply_write");
    group.sample_size(10);
    let mesh = grid(1000);
    group.throughput(Throughput::Elements(1_000_000));
    let out = dir.path().join("written.ply");
    group.bench_function("write_semantic_1000000", |b| {
        b.iter(|| mesh.write_semantic_ply(black_box(&out)).expect("write"));
    });
    group.finish();
}

criterion_group!(benches, bench_load);
criterion_main!(benches);
