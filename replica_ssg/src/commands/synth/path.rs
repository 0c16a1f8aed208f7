//! The camera keyframes: a loop around the room at eye height, each keyframe turned towards the
//! annotated objects that have been seen least (and from the fewest sides) so far.
//!
//! Keyframes are in habitat-sim's world frame (y up; `p_habitat = (x, z, -y)` of the Replica
//! point), the camera looks along its local -Z with +Y up, and rotations are camera-to-world
//! quaternions stored `w, x, y, z`, as in the published `trajectories.json`.

use glam::{DQuat, DVec3};
use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use super::layout::Layout;

/// One camera keyframe in habitat-sim's world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthKeyframe {
    /// Camera centre, habitat world (y up), metres. Values are float32 widened to f64, like the
    /// published file.
    pub translation: [f64; 3],
    /// Camera-to-world rotation `w, x, y, z` (float32 widened to f64).
    pub rotation: [f64; 4],
}

impl SynthKeyframe {
    /// The camera centre as a vector (habitat world).
    #[must_use]
    pub fn position(&self) -> DVec3 {
        DVec3::from_array(self.translation)
    }

    /// The camera-to-world rotation.
    #[must_use]
    pub fn quaternion(&self) -> DQuat {
        let [w, x, y, z] = self.rotation;
        DQuat::from_xyzw(x, y, z, w)
    }
}

/// Habitat coordinates of a Replica-world point (the -90 degree turn about x).
#[must_use]
pub fn habitat_from_replica(point: DVec3) -> DVec3 {
    DVec3::new(point.x, point.z, -point.y)
}

/// Fewest keyframes that see each annotated object.
pub const MIN_VIEWS: usize = 3;
/// Keyframes placed on the loop before gaps are filled.
const LOOP_KEYFRAMES: usize = 20;
/// At most this many keyframes in all.
const MAX_KEYFRAMES: usize = 30;
/// Tangent of half the horizontal field of view (90 degrees).
const TAN_HALF_HFOV: f64 = 1.0;
/// Tangent of half the vertical field of view at 960 x 540 and 90 degrees horizontal.
const TAN_HALF_VFOV: f64 = 270.0 / 480.0;
/// Part of the image that counts as "seen" (keeps targets away from the borders).
const FRUSTUM_MARGIN: f64 = 0.85;
/// Candidate pitches (degrees; negative looks down).
const PITCHES_DEG: [f64; 7] = [-35.0, -25.0, -15.0, -5.0, 5.0, 15.0, 25.0];
/// Closest distance at which a target counts as seen, metres.
const MIN_DEPTH_M: f64 = 0.3;

/// Whether a habitat-world point is inside the (shrunk) view frustum of a camera.
#[must_use]
pub fn sees(position: DVec3, rotation: DQuat, point: DVec3) -> bool {
    let local = rotation.inverse() * (point - position);
    let depth = -local.z;
    depth > MIN_DEPTH_M
        && local.x.abs() <= FRUSTUM_MARGIN * TAN_HALF_HFOV * depth
        && local.y.abs() <= FRUSTUM_MARGIN * TAN_HALF_VFOV * depth
}

fn camera_rotation(yaw_rad: f64, pitch_rad: f64) -> DQuat {
    DQuat::from_rotation_y(yaw_rad) * DQuat::from_rotation_x(pitch_rad)
}

/// Rounds to float32 like the published file (numbers are float32 widened to double).
fn round_f32(value: f64) -> f64 {
    // Narrowing to float32 is the point here.
    #[expect(
        clippy::cast_possible_truncation,
        reason = "float32 storage, as published"
    )]
    let narrow = value as f32;
    f64::from(narrow)
}

fn make_keyframe(position: DVec3, yaw_rad: f64, pitch_rad: f64) -> SynthKeyframe {
    let q = camera_rotation(yaw_rad, pitch_rad).normalize();
    // One sign convention for every keyframe: w >= 0.
    let q = if q.w < 0.0 { -q } else { q };
    SynthKeyframe {
        translation: position.to_array().map(round_f32),
        rotation: [q.w, q.x, q.y, q.z].map(round_f32),
    }
}

/// A target to look at: habitat-world centre and whether it must be seen [`MIN_VIEWS`] times.
#[derive(Clone, Copy, Debug)]
pub struct Target {
    /// Centre in the habitat world.
    pub center: DVec3,
    /// Whether the target is an annotated object (its class maps to Visual Genome).
    pub required: bool,
}

/// Bookkeeping of which keyframes saw which target, and from which direction.
struct Coverage {
    /// Viewing directions (azimuth of camera seen from the target) per target.
    azimuths_rad: Vec<Vec<f64>>,
    /// Largest angle between two viewing directions, per target (kept up to date by `add`).
    spreads_rad: Vec<f64>,
}

impl Coverage {
    fn azimuth(target: DVec3, camera: DVec3) -> f64 {
        let d = camera - target;
        d.z.atan2(d.x)
    }

    /// How much a view from `azimuth_rad` widens the target's viewing directions towards
    /// [`MIN_SPREAD_RAD`], in `[0, 1]`.
    fn spread_gain(&self, index: usize, azimuth_rad: f64) -> f64 {
        let spread = self.spreads_rad[index];
        if spread >= MIN_SPREAD_RAD {
            return 0.0;
        }
        let widened = self.azimuths_rad[index]
            .iter()
            .map(|&seen| angle_between(seen, azimuth_rad))
            .fold(spread, f64::max);
        (widened.min(MIN_SPREAD_RAD) - spread) / MIN_SPREAD_RAD
    }

    /// Records a view of target `index` from `azimuth_rad`.
    fn add(&mut self, index: usize, azimuth_rad: f64) {
        let widened = self.azimuths_rad[index]
            .iter()
            .map(|&seen| angle_between(seen, azimuth_rad))
            .fold(self.spreads_rad[index], f64::max);
        self.spreads_rad[index] = widened;
        self.azimuths_rad[index].push(azimuth_rad);
    }

    /// Whether a target has been seen often enough and from different enough sides.
    fn satisfied(&self, index: usize) -> bool {
        self.azimuths_rad[index].len() >= MIN_VIEWS && self.spreads_rad[index] >= MIN_SPREAD_RAD
    }
}

/// Viewing directions of one target from its keyframes span at least this angle (40 degrees).
const MIN_SPREAD_RAD: f64 = 0.698_131_700_797_731_8;

/// Absolute difference of two angles, in `[0, pi]`.
fn angle_between(a: f64, b: f64) -> f64 {
    let diff = (a - b).abs() % std::f64::consts::TAU;
    if diff > std::f64::consts::PI {
        std::f64::consts::TAU - diff
    } else {
        diff
    }
}

/// How much a view helps the required targets that are not yet satisfied: one point for a
/// view short of [`MIN_VIEWS`], up to two for widening its viewing directions.
fn improvement(targets: &[Target], coverage: &Coverage, position: DVec3, rotation: DQuat) -> f64 {
    let mut total = 0.0;
    for (index, target) in targets.iter().enumerate() {
        if !target.required || coverage.satisfied(index) || !sees(position, rotation, target.center)
        {
            continue;
        }
        if coverage.azimuths_rad[index].len() < MIN_VIEWS {
            total += 1.0;
        }
        total += 2.0 * coverage.spread_gain(index, Coverage::azimuth(target.center, position));
    }
    total
}

fn score(targets: &[Target], coverage: &Coverage, position: DVec3, rotation: DQuat) -> f64 {
    let mut total = 0.0;
    for (index, target) in targets.iter().enumerate() {
        if !sees(position, rotation, target.center) {
            continue;
        }
        if !target.required {
            total += 0.05;
            continue;
        }
        let views = coverage.azimuths_rad[index].len();
        total += match views {
            0 => 4.0,
            1 => 2.5,
            2 => 1.5,
            _ => 0.1,
        };
        total += 2.0 * coverage.spread_gain(index, Coverage::azimuth(target.center, position));
    }
    total
}

/// The best view from `position`: yaw in 10 degree steps, pitch -35..25 degrees; a mild penalty
/// on pitch and on turns of more than 75 degrees from `previous_yaw`.
fn best_view(
    targets: &[Target],
    coverage: &Coverage,
    position: DVec3,
    previous_yaw: Option<f64>,
) -> (f64, f64, f64) {
    let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
    for yaw_step in 0..36 {
        let yaw = f64::from(yaw_step) * 10_f64.to_radians();
        for pitch_deg in PITCHES_DEG {
            let pitch = pitch_deg.to_radians();
            let mut value = score(targets, coverage, position, camera_rotation(yaw, pitch));
            value -= 0.002 * pitch_deg.abs();
            if let Some(previous) = previous_yaw {
                value -= 0.01 * (angle_between(yaw, previous).to_degrees() - 75.0).max(0.0);
            }
            if value > best.0 {
                best = (value, yaw, pitch);
            }
        }
    }
    best
}

/// Records what a keyframe sees.
fn record(targets: &[Target], coverage: &mut Coverage, keyframe: &SynthKeyframe) {
    for (index, target) in targets.iter().enumerate() {
        if sees(keyframe.position(), keyframe.quaternion(), target.center) {
            let azimuth = Coverage::azimuth(target.center, keyframe.position());
            coverage.add(index, azimuth);
        }
    }
}

/// Plans the keyframes for a layout. `targets` are the objects' centres (habitat frame).
///
/// Twenty keyframes go once around a squircle 0.9 m (0.85 m) inside the short (long) walls at
/// 1.25-1.55 m height, each turned to the view that sees the least-seen targets; then, while a
/// required target is seen by fewer than [`MIN_VIEWS`] keyframes or from directions less than
/// 40 degrees apart, the best of 40 further loop positions is added (at most 30 keyframes in
/// all), inserted in loop order so that the path still goes around the room.
#[must_use]
pub fn plan_keyframes(
    layout: &Layout,
    targets: &[Target],
    rng: &mut ChaCha8Rng,
) -> Vec<SynthKeyframe> {
    let centre_x = layout.length_m / 2.0;
    let centre_y = layout.width_m / 2.0;
    let radius_x = layout.length_m / 2.0 - 0.9;
    let radius_y = layout.width_m / 2.0 - 0.85;
    // A squircle (|x|^4 + |y|^4 = 1): closer to the corners than an ellipse, so that objects by
    // the walls are seen from wider angles.
    let squircle = |c: f64| c.signum() * c.abs().sqrt();
    let on_loop = |angle: f64, height_m: f64| {
        habitat_from_replica(DVec3::new(
            centre_x + radius_x * squircle(angle.cos()),
            centre_y + radius_y * squircle(angle.sin()),
            height_m,
        ))
    };
    let start = rng.random_range(0.0..std::f64::consts::TAU);
    let mut coverage = Coverage {
        azimuths_rad: vec![Vec::new(); targets.len()],
        spreads_rad: vec![0.0; targets.len()],
    };
    // (loop parameter, keyframe), in loop order.
    let mut planned: Vec<(f64, SynthKeyframe)> = Vec::new();
    let loop_step = std::f64::consts::TAU / LOOP_KEYFRAMES as f64;
    let mut previous_yaw = None;
    for k in 0..LOOP_KEYFRAMES {
        let parameter = loop_step * k as f64 + rng.random_range(-0.08..0.08);
        let position = on_loop(start + parameter, rng.random_range(1.25..1.55));
        let (_, yaw, pitch) = best_view(targets, &coverage, position, previous_yaw);
        let keyframe = make_keyframe(position, yaw, pitch);
        record(targets, &mut coverage, &keyframe);
        previous_yaw = Some(yaw);
        planned.push((parameter, keyframe));
    }
    while planned.len() < MAX_KEYFRAMES
        && targets
            .iter()
            .enumerate()
            .any(|(index, target)| target.required && !coverage.satisfied(index))
    {
        let mut best: Option<(f64, f64, SynthKeyframe)> = None;
        for k in 0..2 * LOOP_KEYFRAMES {
            let parameter = loop_step * (k as f64 + 0.25) / 2.0;
            let position = on_loop(start + parameter, 1.4);
            for yaw_step in 0..36 {
                let yaw = f64::from(yaw_step) * 10_f64.to_radians();
                for pitch_deg in PITCHES_DEG {
                    let candidate = make_keyframe(position, yaw, pitch_deg.to_radians());
                    let (at, rotation) = (candidate.position(), candidate.quaternion());
                    let value = improvement(targets, &coverage, at, rotation)
                        + 0.01 * score(targets, &coverage, at, rotation);
                    if best
                        .as_ref()
                        .is_none_or(|(best_value, _, _)| value > *best_value)
                    {
                        best = Some((value, parameter, candidate));
                    }
                }
            }
        }
        // Stop when no position helps any more.
        let Some((_, parameter, keyframe)) = best.filter(|(value, _, _)| *value >= 0.2) else {
            break;
        };
        record(targets, &mut coverage, &keyframe);
        let at = planned.partition_point(|(p, _)| *p < parameter);
        planned.insert(at, (parameter, keyframe));
    }
    planned.into_iter().map(|(_, keyframe)| keyframe).collect()
}
