//! Throughput of the schema readers and writers on their largest inputs: the ascii instance
//! cloud (one point per mesh face, about a million for a Replica scene) and the published
//! `objects.json` (332 KB, 18 scenes). See `benches/README.md`.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use schema::ObjectsFile;
use schema::instance_cloud::{InstanceCloud, InstancePoint};

/// `num_points` points on a jittered grid with 400 instance ids.
fn cloud(num_points: usize) -> InstanceCloud {
    let points = (0..num_points)
        .map(|index| {
            #[expect(clippy::cast_precision_loss, reason = "benchmark coordinates")]
            let t = index as f32;
            #[expect(clippy::cast_possible_truncation, reason = "ids wrap at 400")]
            let object_id = (index % 400) as u16;
            InstancePoint {
                position: Vec3::new(t * 0.001, (t * 0.37).sin(), (t * 0.11).cos() * 2.5),
                color: [(index % 256) as u8, (index / 256 % 256) as u8, 77],
                object_id,
            }
        })
        .collect();
    InstanceCloud { points }
}

fn bench_instance_cloud(c: &mut Criterion) {
    let mut group = c.benchmark_group("instance_cloud");
    for num_points in [1_000_usize, 10_000, 100_000] {
        let cloud = cloud(num_points);
        let text = cloud.to_text();
        group.throughput(Throughput::Elements(num_points as u64));
        group.bench_with_input(BenchmarkId::new("parse", num_points), &text, |b, text| {
            b.iter(|| InstanceCloud::parse(black_box(text), Path::new("bench.ply")));
        });
        group.bench_with_input(
            BenchmarkId::new("to_text", num_points),
            &cloud,
            |b, cloud| {
                b.iter(|| black_box(cloud).to_text());
            },
        );
    }
    group.finish();
}

fn bench_objects_json(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../replica_ssg/data/objects.json");
    let text = std::fs::read_to_string(&path).expect("published objects.json");
    let objects = ObjectsFile::from_json_str(&text, &path).expect("published objects.json parses");
    let mut group = c.benchmark_group("objects_json");
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.bench_function("parse", |b| {
        b.iter(|| ObjectsFile::from_json_str(black_box(&text), &path));
    });
    group.bench_function("to_json_string", |b| {
        b.iter(|| black_box(&objects).to_json_string());
    });
    group.finish();
}

criterion_group!(benches, bench_instance_cloud, bench_objects_json);
criterion_main!(benches);
