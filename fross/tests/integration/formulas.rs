//! Each FROSS formula against values computed by hand or independently.
//!
//! Values marked "python" were computed with a plain-Python transcription of docs/fross-spec.md
//! (no numpy), run once while writing these tests; the others are closed forms.

#![expect(
    clippy::needless_range_loop,
    reason = "matrix entries are compared by row and column index"
)]

use fross::gaussian::{Gaussian, at, from_rows};
use fross::hellinger::{determinant, hellinger};
use fross::lift::{
    DepthImage, Frame, FrameObject, FrameRelationship, JacobianMode, SampleCountMode, back_project,
    camera_covariance, jacobian, jacobian_pseudo_inverse, lift_frame,
};
use glam::{DMat3, DVec3};
use schema::{Intrinsics, Pose};

fn intrinsics() -> Intrinsics {
    Intrinsics {
        width: 192,
        height: 144,
        fx: 96.0,
        fy: 96.0,
        cx: 96.0,
        cy: 72.0,
    }
}

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance * b.abs().max(1e-300)
}

#[test]
fn hellinger_of_identical_gaussians_is_zero() {
    let g = Gaussian::new(
        DVec3::new(1.0, -2.0, 0.5),
        from_rows(&[[0.3, 0.01, 0.0], [0.01, 0.2, 0.02], [0.0, 0.02, 0.1]]),
    );
    assert_eq!(hellinger(&g, &g), 0.0);
}

#[test]
fn hellinger_of_far_apart_gaussians_is_near_one() {
    let a = Gaussian::new(DVec3::ZERO, DMat3::IDENTITY * 0.01);
    let b = Gaussian::new(DVec3::new(5.0, 0.0, 0.0), DMat3::IDENTITY * 0.01);
    let h = hellinger(&a, &b);
    assert!(h > 1.0 - 1e-12 && h <= 1.0, "{h}");
}

#[test]
fn hellinger_closed_forms() {
    // Unit covariances, means 1 apart: B = 1/8, H = sqrt(1 - e^-1/8) (python: 0.34278724803499405).
    let a = Gaussian::new(DVec3::ZERO, DMat3::IDENTITY);
    let b = Gaussian::new(DVec3::X, DMat3::IDENTITY);
    assert!(close(hellinger(&a, &b), 0.342_787_248_034_994_05, 1e-14));
    // Same mean, I and 4I: S = 2.5 I, B = 1/2 ln(15.625 / 8) (python: 0.5333462732597531).
    let c = Gaussian::new(DVec3::ZERO, DMat3::IDENTITY * 4.0);
    assert!(close(hellinger(&a, &c), 0.533_346_273_259_753_1, 1e-14));
    // Symmetric.
    assert_eq!(hellinger(&a, &c), hellinger(&c, &a));
}

#[test]
fn merge_matches_the_moments_of_the_mixture() {
    // N(0, I) with weight 1 and N((2,0,0), 3I) with weight 3: the mixture's mean is 1.5 and its
    // x variance 0.25 (1 + 0) + 0.75 (3 + 4) - 1.5^2 = 3.25; y and z variances 0.25 + 2.25 = 2.5.
    let a = Gaussian::new(DVec3::ZERO, DMat3::IDENTITY);
    let b = Gaussian::new(DVec3::new(2.0, 0.0, 0.0), DMat3::IDENTITY * 3.0);
    let m = a.merged(1.0, &b, 3.0);
    assert_eq!(m.mean, DVec3::new(1.5, 0.0, 0.0));
    assert!(close(at(&m.covariance, 0, 0), 3.25, 1e-15));
    assert!(close(at(&m.covariance, 1, 1), 2.5, 1e-15));
    assert!(close(at(&m.covariance, 2, 2), 2.5, 1e-15));
    assert_eq!(at(&m.covariance, 0, 1), 0.0);
    // A zero weight leaves the other Gaussian unchanged.
    let n = a.merged(0.0, &b, 5.0);
    assert_eq!(n, b);
}

#[test]
fn determinant_of_a_known_matrix() {
    let m = from_rows(&[[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]]);
    // 2 (12 - 1) - 1 (4 - 0) + 0 = 18
    assert_eq!(determinant(&m), 18.0);
}

#[test]
fn both_jacobian_forms() {
    // u = 120, v = 30, z = 2.5: x = 0.25, y = -0.4375.
    let (x, y, z) = (0.25, -0.4375, 2.5);
    let published = jacobian(&intrinsics(), x, y, z, JacobianMode::Published);
    assert_eq!(published, [[38.4, 0.0, -3.84], [0.0, 38.4, 6.72]]);
    let exact = jacobian(&intrinsics(), x, y, z, JacobianMode::Exact);
    assert_eq!(exact, [[38.4, 0.0, -9.6], [0.0, 38.4, 16.8]]);
}

#[test]
fn pseudo_inverse_satisfies_moore_penrose_and_matches_python() {
    let (x, y, z) = (0.25, -0.4375, 2.5);
    for mode in [JacobianMode::Published, JacobianMode::Exact] {
        let j = jacobian(&intrinsics(), x, y, z, mode);
        let p = jacobian_pseudo_inverse(&intrinsics(), x, y, z, mode);
        // J J+ = I (2 x 2).
        for r in 0..2 {
            for c in 0..2 {
                let v: f64 = (0..3).map(|k| j[r][k] * p[k][c]).sum();
                let expected = if r == c { 1.0 } else { 0.0 };
                assert!((v - expected).abs() < 1e-14, "{mode:?} JJ+[{r}][{c}] = {v}");
            }
        }
        // J+ J is symmetric (the projector onto the row space).
        for r in 0..3 {
            for c in 0..3 {
                let a: f64 = (0..2).map(|k| p[r][k] * j[k][c]).sum();
                let b: f64 = (0..2).map(|k| p[c][k] * j[k][r]).sum();
                assert!((a - b).abs() < 1e-14);
            }
        }
    }
    // python: J+ of the published Jacobian.
    let p = jacobian_pseudo_inverse(&intrinsics(), x, y, z, JacobianMode::Published);
    let expected = [
        [0.025_791_416_416_416_416, 0.000_437_937_937_937_937_93],
        [0.000_437_937_937_937_937_93, 0.025_275_275_275_275_275],
        [-0.002_502_502_502_502_502_5, 0.004_379_379_379_379_379],
    ];
    for r in 0..3 {
        for c in 0..2 {
            assert!(close(p[r][c], expected[r][c], 1e-12), "{r} {c}");
        }
    }
}

#[test]
fn camera_covariance_at_the_principal_point_is_closed_form() {
    // x = y = 0: J = diag(fx/z, fy/z | 0), J+ = [[z/fx, 0], [0, z/fy], [0, 0]], so
    // S'' = diag(w^2 z^2 / (12 fx^2), h^2 z^2 / (12 fy^2), 0) and S'[2][2] is their mean.
    let (w, h, z) = (48.0, 24.0, 2.0);
    let s = camera_covariance(&intrinsics(), 0.0, 0.0, z, w, h, JacobianMode::Published);
    let sxx = w * w * z * z / (12.0 * 96.0 * 96.0);
    let syy = h * h * z * z / (12.0 * 96.0 * 96.0);
    assert!(close(at(&s, 0, 0), sxx, 1e-14));
    assert!(close(at(&s, 1, 1), syy, 1e-14));
    assert!(close(at(&s, 2, 2), f64::midpoint(sxx, syy), 1e-14));
    assert_eq!(at(&s, 0, 1), 0.0);
    assert_eq!(at(&s, 0, 2), 0.0);
}

#[test]
fn camera_covariance_off_centre_matches_python() {
    // python: box 40 x 20 at u = 120, v = 30, z = 2.5.
    let expected_published = [
        [
            0.088_699_347_756_582_09,
            0.001_874_972_027_416_138_3,
            -0.008_541_814_670_860_385,
        ],
        [
            0.001_874_972_027_416_138,
            0.021_320_223_293_029_433,
            0.003_543_541_873_538_536,
        ],
        [
            -0.008_541_814_670_860_383,
            0.003_543_541_873_538_535_7,
            0.056_484_086_819_761_04,
        ],
    ];
    let expected_exact = [
        [
            0.081_805_024_764_054_71,
            0.009_165_013_018_909_767,
            -0.016_441_562_995_240_654,
        ],
        [
            0.009_165_013_018_909_767,
            0.016_918_943_987_416_73,
            0.005_110_784_739_767_377,
        ],
        [
            -0.016_441_562_995_240_657,
            0.005_110_784_739_767_378,
            0.055_708_343_448_194_11,
        ],
    ];
    for (mode, expected) in [
        (JacobianMode::Published, expected_published),
        (JacobianMode::Exact, expected_exact),
    ] {
        let s = camera_covariance(&intrinsics(), 0.25, -0.4375, 2.5, 40.0, 20.0, mode);
        for r in 0..3 {
            for c in 0..3 {
                assert!(
                    close(at(&s, r, c), expected[r][c], 1e-12),
                    "{mode:?} [{r}][{c}] {} vs {}",
                    at(&s, r, c),
                    expected[r][c]
                );
            }
        }
    }
}

#[test]
fn back_projection_of_a_known_pixel() {
    // Pixel (144, 72) at 2 m: x = (144 - 96) / 96 = 0.5, y = 0: camera point (1, 0, 2).
    let p = back_project(&intrinsics(), &Pose::IDENTITY, 144.0, 72.0, 2.0);
    assert_eq!(p, DVec3::new(1.0, 0.0, 2.0));
    // A camera at (1, 2, 3) looking along world +x (camera z -> world x, camera x -> world -y,
    // camera y -> world -z): the camera point (1, 0, 2) lands at (1 + 2, 2 - 1, 3 - 0).
    let pose = Pose {
        rotation: DMat3::from_cols(
            DVec3::new(0.0, -1.0, 0.0),
            DVec3::new(0.0, 0.0, -1.0),
            DVec3::new(1.0, 0.0, 0.0),
        ),
        translation: DVec3::new(1.0, 2.0, 3.0),
    };
    let p = back_project(&intrinsics(), &pose, 144.0, 72.0, 2.0);
    assert_eq!(p, DVec3::new(3.0, 1.0, 3.0));
}

fn depth(value: f64) -> Vec<f64> {
    vec![value; 192 * 144]
}

#[test]
fn lifting_rotates_the_covariance_into_the_world() {
    let d = depth(2.0);
    let pose = Pose {
        rotation: DMat3::from_cols(
            DVec3::new(0.0, -1.0, 0.0),
            DVec3::new(0.0, 0.0, -1.0),
            DVec3::new(1.0, 0.0, 0.0),
        ),
        translation: DVec3::new(1.0, 2.0, 3.0),
    };
    // Centre (96, 72) = principal point: camera covariance diag(sxx, syy, (sxx+syy)/2).
    let objects = [FrameObject::from_coco(5, 72, 60, 48, 24).expect("valid box")];
    let frame = Frame {
        objects: &objects,
        relationships: &[],
        depth: DepthImage {
            width: 192,
            height: 144,
            depth_meters: &d,
        },
        pose,
        intrinsics: intrinsics(),
    };
    let lifted = lift_frame(&frame, JacobianMode::Published, SampleCountMode::Real);
    assert_eq!(lifted.objects.len(), 1);
    let o = &lifted.objects[0];
    assert_eq!(o.class, 4);
    assert_eq!(o.gaussian.mean, DVec3::new(3.0, 2.0, 3.0));
    let sxx = 48.0 * 48.0 * 4.0 / (12.0 * 96.0 * 96.0);
    let syy = 24.0 * 24.0 * 4.0 / (12.0 * 96.0 * 96.0);
    // world x = camera z, world y = -camera x, world z = -camera y.
    let c = &o.gaussian.covariance;
    assert!(close(at(c, 0, 0), f64::midpoint(sxx, syy), 1e-14));
    assert!(close(at(c, 1, 1), sxx, 1e-14));
    assert!(close(at(c, 2, 2), syy, 1e-14));
}

#[test]
fn coco_boxes_use_integer_division_for_the_centre() {
    let o = FrameObject::from_coco(28, 77, 83, 49, 59).expect("valid");
    assert_eq!((o.class, o.center_u, o.center_v), (27, 77 + 24, 83 + 29));
    assert!(FrameObject::from_coco(0, 0, 0, 1, 1).is_none());
}

#[test]
fn sample_points_every_50_pixels_of_the_central_half() {
    // Box 120 x 60 at (20, 30): centre (80, 60); x from trunc(80 - 30) = 50 to 110: 50, 100;
    // y from trunc(60 - 15) = 45 to 75: 45. Outer loop over columns.
    let mut d = depth(1.0);
    d[45 * 192 + 100] = 0.0; // that point lands on the camera centre
    let objects = [FrameObject::from_coco(1, 20, 30, 120, 60).expect("valid")];
    let frame = Frame {
        objects: &objects,
        relationships: &[],
        depth: DepthImage {
            width: 192,
            height: 144,
            depth_meters: &d,
        },
        pose: Pose::IDENTITY,
        intrinsics: intrinsics(),
    };
    let lifted = lift_frame(&frame, JacobianMode::Published, SampleCountMode::Real);
    let points = &lifted.objects[0].points;
    assert_eq!(points.len(), 2);
    assert_eq!(
        points[0],
        DVec3::new((50.0 - 96.0) / 96.0, (45.0 - 72.0) / 96.0, 1.0)
    );
    assert_eq!(points[1], DVec3::ZERO);
}

#[test]
fn published_sample_count_shifts_points_onto_later_objects() {
    // Object A: w = 100 -> x from trunc(u - 25) to trunc(u + 25), dx = 50: real 1 column,
    // predicted floor(50/50) + 1 = 2; h = 8 -> dy = 4: 1 row. Real 1 point, predicted 2.
    // Object B: w = 20, h = 20: dx = dy = 10, real 1, predicted 1. Object C likewise.
    let d = depth(2.0);
    let objects = [
        FrameObject::from_coco(1, 10, 10, 100, 8).expect("A"),
        FrameObject::from_coco(2, 120, 100, 20, 20).expect("B"),
        FrameObject::from_coco(3, 150, 100, 20, 20).expect("C"),
    ];
    let frame = Frame {
        objects: &objects,
        relationships: &[],
        depth: DepthImage {
            width: 192,
            height: 144,
            depth_meters: &d,
        },
        pose: Pose::IDENTITY,
        intrinsics: intrinsics(),
    };
    let real = lift_frame(&frame, JacobianMode::Published, SampleCountMode::Real);
    let counts: Vec<usize> = real.objects.iter().map(|o| o.points.len()).collect();
    assert_eq!(counts, [1, 1, 1]);
    let published = lift_frame(&frame, JacobianMode::Published, SampleCountMode::Published);
    let counts: Vec<usize> = published.objects.iter().map(|o| o.points.len()).collect();
    assert_eq!(counts, [2, 1, 0]);
    assert_eq!(published.objects[0].points[1], real.objects[1].points[0]);
    assert_eq!(published.objects[1].points[0], real.objects[2].points[0]);
}

#[test]
fn objects_without_depth_are_dropped_and_relationships_reindexed() {
    let mut d = depth(2.0);
    // Object 1's centre (60 + 5, 60 + 5) has no depth.
    d[65 * 192 + 65] = 0.0;
    let objects = [
        FrameObject::from_coco(1, 10, 10, 10, 10).expect("0"),
        FrameObject::from_coco(2, 60, 60, 10, 10).expect("1"),
        FrameObject::from_coco(3, 100, 100, 10, 10).expect("2"),
    ];
    let relationships = [
        FrameRelationship {
            subject: 0,
            object: 1,
            predicate: 7,
        },
        FrameRelationship {
            subject: 2,
            object: 0,
            predicate: 9,
        },
        FrameRelationship {
            subject: 1,
            object: 2,
            predicate: 3,
        },
        FrameRelationship {
            subject: 5,
            object: 0,
            predicate: 3,
        },
    ];
    let frame = Frame {
        objects: &objects,
        relationships: &relationships,
        depth: DepthImage {
            width: 192,
            height: 144,
            depth_meters: &d,
        },
        pose: Pose::IDENTITY,
        intrinsics: intrinsics(),
    };
    let lifted = lift_frame(&frame, JacobianMode::Published, SampleCountMode::Real);
    let classes: Vec<u32> = lifted.objects.iter().map(|o| o.class).collect();
    assert_eq!(classes, [0, 2]);
    assert_eq!(
        lifted.relationships,
        [FrameRelationship {
            subject: 1,
            object: 0,
            predicate: 9
        }]
    );
}
