//! CPU time of encoding one 960 x 540 rendered frame, per file type and for all six files
//! (`replica-ssg render` writes them from its encoder pool): `color.jpg`, `depth.jpg` (with the
//! min-max preview), `depth.pgm` (with the metre to millimetre conversion), `instance.png`,
//! `bb.txt`, and all five together in memory (`all_files`, no file system; `pose.txt` is a
//! fixed string). See `benches/README.md`.
//!
//! The frame is synthetic and deterministic, shaped like a rendered room: smooth shading with
//! fine texture noise (as PTex gives), depth on a few planes from 0.5 to 6 m, 30 instance
//! rectangles, a band of background (0) at the top.
#![expect(clippy::unwrap_used, reason = "benchmark setup")]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use renderer::RenderedFrame;
use replica_ssg::commands::render::encode;
use schema::sequence::{DepthImage, boxes_text};

const WIDTH: u32 = 960;
const HEIGHT: u32 = 540;
/// `m_depthShift` of the rendered sequences (units per metre).
const DEPTH_SHIFT: u32 = 1000;

/// A small deterministic hash (for texture noise).
fn hash(x: u32, y: u32) -> u32 {
    let mut h = x.wrapping_mul(0x9e37_79b1) ^ y.wrapping_mul(0x85eb_ca77);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^ (h >> 12)
}

/// The synthetic frame described in the module documentation.
pub fn synthetic_frame() -> RenderedFrame {
    let (w, h) = (WIDTH as usize, HEIGHT as usize);
    let mut frame = RenderedFrame {
        width: WIDTH,
        height: HEIGHT,
        rgb: Vec::with_capacity(w * h * 3),
        depth_meters: Vec::with_capacity(w * h),
        instance_ids: Vec::with_capacity(w * h),
    };
    for y in 0..h {
        for x in 0..w {
            let (fx, fy) = (x as f32 / w as f32, y as f32 / h as f32);
            // 6 x 5 objects of different sizes below a background band.
            let id = if y < 40 {
                0
            } else {
                let column = (x * 6 / w) as u32;
                let row = ((y - 40) * 5 / (h - 40)) as u32;
                1 + row * 6 + column
            };
            let depth = if id == 0 {
                0.0
            } else {
                0.5 + 5.5 * (0.3 * fx + 0.5 * fy + 0.02 * (id % 7) as f32)
            };
            let noise = (hash(x as u32, y as u32) % 24) as f32;
            let base = [
                60.0 + 120.0 * fx + 3.0 * (id % 5) as f32,
                80.0 + 90.0 * fy + 5.0 * (id % 3) as f32,
                100.0 + 60.0 * (fx * fy) + 7.0 * (id % 4) as f32,
            ];
            frame.rgb.extend(base.map(|c| (c + noise).min(255.0) as u8));
            frame.depth_meters.push(depth);
            frame.instance_ids.push(id);
        }
    }
    frame
}

fn bench_encode(c: &mut Criterion) {
    let frame = synthetic_frame();
    let path = Path::new("frame");
    let mut group = c.benchmark_group("encode_960x540");
    group.throughput(Throughput::Elements(1));
    group.bench_function("color_jpg", |b| {
        b.iter(|| encode::encode_jpeg(black_box(&frame.rgb), WIDTH, HEIGHT, path).unwrap());
    });
    group.bench_function("depth_jpg", |b| {
        b.iter(|| {
            let preview = encode::depth_visualisation(black_box(&frame.depth_meters));
            encode::encode_jpeg(&preview, WIDTH, HEIGHT, path).unwrap()
        });
    });
    group.bench_function("depth_pgm", |b| {
        b.iter(|| {
            DepthImage::from_meters(WIDTH, HEIGHT, black_box(&frame.depth_meters), DEPTH_SHIFT)
                .to_pgm()
        });
    });
    group.bench_function("instance_png", |b| {
        b.iter(|| {
            encode::encode_instance_png(black_box(&frame.instance_ids), WIDTH, HEIGHT, path)
                .unwrap()
        });
    });
    group.bench_function("bb_txt", |b| {
        b.iter(|| boxes_text(&black_box(&frame).instance_boxes()));
    });
    group.bench_function("all_files", |b| {
        b.iter(|| {
            let frame = black_box(&frame);
            let color = encode::encode_jpeg(&frame.rgb, WIDTH, HEIGHT, path).unwrap();
            let pgm =
                DepthImage::from_meters(WIDTH, HEIGHT, &frame.depth_meters, DEPTH_SHIFT).to_pgm();
            let preview = encode::depth_visualisation(&frame.depth_meters);
            let depth = encode::encode_jpeg(&preview, WIDTH, HEIGHT, path).unwrap();
            let instance =
                encode::encode_instance_png(&frame.instance_ids, WIDTH, HEIGHT, path).unwrap();
            let boxes = boxes_text(&frame.instance_boxes());
            color.len() + pgm.len() + depth.len() + instance.len() + boxes.len()
        });
    });
    group.finish();
}

criterion_group!(benches, bench_encode, bench_alternatives);
criterion_main!(benches);

/// The candidate encoders side by side on the same pixels (not what `render` uses, which is
/// the group above): `image`'s JPEG encoder (4:4:4, the encoder before libjpeg-turbo),
/// `jpeg-encoder` with its SIMD feature and libjpeg-turbo (`turbojpeg`, the system library),
/// both at 4:2:0 and 4:4:4, all at quality 75; and the PNG filters at `CompressionType::Fast`.
fn bench_alternatives(c: &mut Criterion) {
    use image::ImageEncoder as _;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let frame = synthetic_frame();
    let mut group = c.benchmark_group("alternatives_960x540");
    group.throughput(Throughput::Elements(1));
    group.bench_function("jpeg_image_444", |b| {
        b.iter(|| {
            let mut out = Vec::new();
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 75)
                .write_image(&frame.rgb, WIDTH, HEIGHT, image::ExtendedColorType::Rgb8)
                .unwrap();
            out
        });
    });
    for (name, sampling) in [
        ("420", jpeg_encoder::SamplingFactor::F_2_2),
        ("444", jpeg_encoder::SamplingFactor::F_1_1),
    ] {
        group.bench_function(format!("jpeg_jpeg_encoder_simd_{name}"), |b| {
            b.iter(|| {
                let mut out = Vec::new();
                let mut encoder = jpeg_encoder::Encoder::new(&mut out, 75);
                encoder.set_sampling_factor(sampling);
                encoder
                    .encode(
                        &frame.rgb,
                        WIDTH as u16,
                        HEIGHT as u16,
                        jpeg_encoder::ColorType::Rgb,
                    )
                    .unwrap();
                out
            });
        });
    }
    for (name, subsamp) in [
        ("420", turbojpeg::Subsamp::Sub2x2),
        ("444", turbojpeg::Subsamp::None),
    ] {
        let mut compressor = turbojpeg::Compressor::new().unwrap();
        compressor.set_quality(75);
        compressor.set_subsamp(subsamp);
        group.bench_function(format!("jpeg_turbojpeg_{name}"), |b| {
            b.iter(|| {
                compressor
                    .compress_to_vec(turbojpeg::Image {
                        pixels: &frame.rgb[..],
                        width: WIDTH as usize,
                        pitch: WIDTH as usize * 3,
                        height: HEIGHT as usize,
                        format: turbojpeg::PixelFormat::RGB,
                    })
                    .unwrap()
            });
        });
    }
    let samples: Vec<u8> = frame
        .instance_ids
        .iter()
        .flat_map(|&id| (id as u16).to_ne_bytes())
        .collect();
    for (name, filter) in [
        ("adaptive", FilterType::Adaptive),
        ("sub", FilterType::Sub),
        ("up", FilterType::Up),
        ("none", FilterType::NoFilter),
    ] {
        group.bench_function(format!("png16_fast_{name}"), |b| {
            b.iter(|| {
                let mut out = Vec::new();
                PngEncoder::new_with_quality(&mut out, CompressionType::Fast, filter)
                    .write_image(&samples, WIDTH, HEIGHT, image::ExtendedColorType::L16)
                    .unwrap();
                out
            });
        });
    }
    group.finish();
    // Sizes, for the README (criterion measures time only).
    let size = |filter| {
        let mut out = Vec::new();
        PngEncoder::new_with_quality(&mut out, CompressionType::Fast, filter)
            .write_image(&samples, WIDTH, HEIGHT, image::ExtendedColorType::L16)
            .unwrap();
        out.len()
    };
    eprintln!(
        "instance.png bytes: adaptive {}, sub {}, up {}, none {}",
        size(FilterType::Adaptive),
        size(FilterType::Sub),
        size(FilterType::Up),
        size(FilterType::NoFilter)
    );
}
