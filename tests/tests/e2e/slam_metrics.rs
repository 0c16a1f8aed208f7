//! ATE and RPE (`replica_ssg::slam::metrics`) against an independent implementation: the `evo`
//! package (v1.38.1, PyPI), run once on the fixture trajectories in `tests/fixtures/slam/evo/`:
//! `ground_truth.txt` (the published `trajectory_gt.txt` of `synth_room`) and
//! `estimate_scaled.txt` (the simulated ORB-SLAM3 trajectory of `published/synth_room`, positions
//! times 0.8). The numbers below are evo's, printed with `repr` by this script (run in a venv with
//! `pip install evo`):
//!
//! ```python
//! from evo.tools import file_interface
//! from evo.core import sync, metrics
//! ref = file_interface.read_tum_trajectory_file("ground_truth.txt")
//! est = file_interface.read_tum_trajectory_file("estimate_scaled.txt")
//! ref, est = sync.associate_trajectories(ref, est, max_diff=0.01)
//! r, t, s = est.align(ref, correct_scale=SCALE)          # SCALE: False (se3), True (sim3)
//! ape = metrics.APE(metrics.PoseRelation.translation_part); ape.process_data((ref, est))
//! rpe = metrics.RPE(RELATION, delta=10, delta_unit=metrics.Unit.frames, all_pairs=True)
//! rpe.process_data((ref, est))   # RELATION: translation_part, rotation_angle_deg
//! ```

use glam::DMat3;
use replica_ssg::slam::metrics::{Alignment, Stats, ate, rpe};
use schema::Pose;
use schema::slam::TumTrajectory;
use workspace_tests::tests_dir;

fn poses(name: &str) -> (Vec<f64>, Vec<Pose>) {
    let path = tests_dir().join("fixtures/slam/evo").join(name);
    let trajectory = TumTrajectory::read(&path).expect("fixture");
    trajectory
        .poses
        .iter()
        .map(|p| {
            (
                p.timestamp,
                Pose {
                    rotation: DMat3::from_quat(p.rotation.normalize()),
                    translation: p.translation,
                },
            )
        })
        .unzip()
}

/// `(rmse, mean, median, max)` within 1e-9.
fn assert_stats(ours: &Stats, evo: [f64; 4], what: &str) {
    let got = [ours.rmse, ours.mean, ours.median, ours.max];
    for (name, (a, b)) in ["rmse", "mean", "median", "max"]
        .iter()
        .zip(got.iter().zip(evo))
    {
        assert!((a - b).abs() < 1e-9, "{what} {name}: ours {a}, evo {b}");
    }
}

fn check(
    alignment: Alignment,
    ape: [f64; 4],
    ape_std_min: [f64; 2],
    rpe_t: [f64; 4],
    rpe_r: [f64; 4],
) {
    let (t_gt, gt) = poses("ground_truth.txt");
    let (t_est, est) = poses("estimate_scaled.txt");
    assert_eq!(gt.len(), est.len());
    assert!(t_gt.iter().zip(&t_est).all(|(a, b)| (a - b).abs() < 0.01));
    let result = ate(&gt, &est, alignment).expect("alignment");
    assert_eq!(result.stats.count, 80);
    assert_stats(&result.stats, ape, &format!("{alignment:?} ATE"));
    assert!((result.stats.std - ape_std_min[0]).abs() < 1e-9);
    assert!((result.stats.min - ape_std_min[1]).abs() < 1e-9);
    let frames: Vec<usize> = (0..gt.len()).collect();
    let relative = rpe(&frames, &gt, &est, &result.alignment, 10);
    assert_eq!(relative.translation.count, 70);
    assert_stats(
        &relative.translation,
        rpe_t,
        &format!("{alignment:?} RPE translation"),
    );
    assert_stats(
        &relative.rotation_deg,
        rpe_r,
        &format!("{alignment:?} RPE rotation"),
    );
}

/// evo's rotation part of the RPE: the same for both alignments.
const EVO_RPE_ROTATION_DEG: [f64; 4] = [
    0.5406347711773996,
    0.5098393250947878,
    0.49996423041674665,
    0.8714480351979582,
];

#[test]
fn se3_matches_evo() {
    check(
        Alignment::Se3,
        [
            0.36987174652156124,
            0.3685893439127847,
            0.3775401206411715,
            0.428346912750605,
        ],
        [0.0307734370659663, 0.3097330831475127],
        [
            0.26022172773916197,
            0.2599704667673443,
            0.2610328438035995,
            0.2794164649775998,
        ],
        EVO_RPE_ROTATION_DEG,
    );
}

#[test]
fn sim3_matches_evo() {
    check(
        Alignment::Sim3,
        [
            0.011196976994520413,
            0.009976794336786535,
            0.009336018749063861,
            0.02603450050118474,
        ],
        [0.005082899622979339, 0.0019881214192649537],
        [
            0.02845794054834353,
            0.02780274781690146,
            0.02724966163534644,
            0.04198529798204213,
        ],
        EVO_RPE_ROTATION_DEG,
    );
    let (_, gt) = poses("ground_truth.txt");
    let (_, est) = poses("estimate_scaled.txt");
    let scale = ate(&gt, &est, Alignment::Sim3)
        .expect("alignment")
        .alignment
        .scale;
    assert!((scale - EVO_SIM3_SCALE).abs() < 1e-9, "{scale}");
}

/// evo's sim3 scale (`s` of `est.align(ref, correct_scale=True)`): about 1 / 0.8.
const EVO_SIM3_SCALE: f64 = 1.2509099426748171;
