//! The camera keyframes: a loop around the room at eye height, each keyframe turned towards the
//! annotated objects that have been seen least (and from the fewest sides) so far.
//!
//! Keyframes are in habitat-sim's world frame (y up; `p_habitat = (x, z, -y)` of the Replica
//! point), the camera looks along its local -Z with +Y up, and rotations are camera-to-world
//! quaternions stored `w, x, y, z`, as in the published `trajectories.json`.

use glam::{DQuat, DVec3};
use rand::Rng as _;
use rand_chacha::ChaCha8Rng;
use renderer::trajectory::{habitat_from_replica, replica_from_habitat};
use schema::Keyframe;

use super::layout::{Layout, OrientedBox};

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

fn make_keyframe(position: DVec3, yaw_rad: f64, pitch_rad: f64) -> Keyframe {
    let q = camera_rotation(yaw_rad, pitch_rad).normalize();
    // One sign convention for every keyframe: w >= 0.
    let q = if q.w < 0.0 { -q } else { q };
    Keyframe::from_arrays(
        position.to_array().map(round_f32),
        [q.w, q.x, q.y, q.z].map(round_f32),
    )
}

/// A target to look at: an object's centre (which must be inside the view frustum) and the
/// points of its surface, at least one of which must be unoccluded.
#[derive(Clone, Debug)]
pub struct Target {
    /// Centre in the habitat world.
    pub center: DVec3,
    /// Whether the target is an annotated object (its class maps to Visual Genome).
    pub required: bool,
    /// Instance id of the object (its own parts never occlude it).
    pub owner: u16,
    /// Points to test for occlusion, Replica world: the box centre and its six face centres.
    pub samples_replica: Vec<DVec3>,
}

impl Target {
    /// The target of an object with oriented box `obb` (Replica world).
    #[must_use]
    pub fn from_box(owner: u16, obb: &OrientedBox, required: bool) -> Self {
        let half = obb.sizes * 0.5;
        let mut samples_replica = vec![obb.center];
        for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
            for sign in [-1.0, 1.0] {
                samples_replica.push(obb.center + obb.rotation * (axis * half * sign));
            }
        }
        Self {
            center: habitat_from_replica(obb.center),
            required,
            owner,
            samples_replica,
        }
    }
}

/// Every part box of the scene with its owner's instance id.
pub struct Occluders {
    boxes: Vec<(u16, OrientedBox)>,
}

impl Occluders {
    /// The part boxes of every object of `layout` (cylinders as their boxes).
    #[must_use]
    pub fn new(layout: &Layout) -> Self {
        let boxes = layout
            .objects
            .iter()
            .flat_map(|object| {
                object
                    .parts
                    .iter()
                    .map(move |part| (object.id, object.part_box(part)))
            })
            .collect();
        Self { boxes }
    }

    /// Whether the segment from `from` to `to` (Replica world) crosses a part of an object other
    /// than `owner`.
    fn blocked(&self, owner: u16, from: DVec3, to: DVec3) -> bool {
        self.boxes
            .iter()
            .any(|(id, part)| *id != owner && segment_hits_box(from, to, part))
    }

    /// For each target, whether one of its sample points is in the clear from `camera_habitat`.
    /// The sight line stops 2 cm short of the sample (points lie on surfaces).
    fn visibility(&self, targets: &[Target], camera_habitat: DVec3) -> Vec<bool> {
        let camera = replica_from_habitat(camera_habitat);
        targets
            .iter()
            .map(|target| {
                target.samples_replica.iter().any(|&sample| {
                    let to_sample = sample - camera;
                    let length = to_sample.length();
                    length > 0.05
                        && !self.blocked(
                            target.owner,
                            camera,
                            camera + to_sample * ((length - 0.02) / length),
                        )
                })
            })
            .collect()
    }
}

/// Slab test of the segment `from -> to` against an oriented box.
fn segment_hits_box(from: DVec3, to: DVec3, part: &OrientedBox) -> bool {
    let inverse = part.rotation.inverse();
    let start = inverse * (from - part.center);
    let direction = inverse * (to - from);
    let half = part.sizes * 0.5;
    let (mut t_min, mut t_max) = (0.0_f64, 1.0_f64);
    for axis in 0..3 {
        let (s, d, h) = (start[axis], direction[axis], half[axis]);
        if d.abs() < 1e-12 {
            if s.abs() > h {
                return false;
            }
        } else {
            let (t0, t1) = ((-h - s) / d, (h - s) / d);
            t_min = t_min.max(t0.min(t1));
            t_max = t_max.min(t0.max(t1));
            if t_min > t_max {
                return false;
            }
        }
    }
    true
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

/// The targets a view sees, with their indices: visible from the view's position (`visible`)
/// and in its field of view ([`sees`]).
fn seen_targets<'a>(
    targets: &'a [Target],
    visible: &'a [bool],
    position: DVec3,
    rotation: DQuat,
) -> impl Iterator<Item = (usize, &'a Target)> {
    targets
        .iter()
        .enumerate()
        .filter(move |&(index, target)| visible[index] && sees(position, rotation, target.center))
}

/// How much a view helps the required targets that are not yet satisfied: one point for a
/// view short of [`MIN_VIEWS`], up to two for widening its viewing directions.
fn improvement(
    targets: &[Target],
    visible: &[bool],
    coverage: &Coverage,
    position: DVec3,
    rotation: DQuat,
) -> f64 {
    let mut total = 0.0;
    for (index, target) in seen_targets(targets, visible, position, rotation) {
        if !target.required || coverage.satisfied(index) {
            continue;
        }
        if coverage.azimuths_rad[index].len() < MIN_VIEWS {
            total += 1.0;
        }
        total += 2.0 * coverage.spread_gain(index, Coverage::azimuth(target.center, position));
    }
    total
}

fn score(
    targets: &[Target],
    visible: &[bool],
    coverage: &Coverage,
    position: DVec3,
    rotation: DQuat,
) -> f64 {
    let mut total = 0.0;
    for (index, target) in seen_targets(targets, visible, position, rotation) {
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
/// on pitch and on turns of more than 75 degrees from `previous_yaw`. Candidates are judged as
/// stored (float32), so that what is scored is what the file holds.
fn best_view(
    targets: &[Target],
    visible: &[bool],
    coverage: &Coverage,
    position: DVec3,
    previous_yaw: Option<f64>,
) -> (f64, Keyframe) {
    let mut best: Option<(f64, Keyframe)> = None;
    for yaw_step in 0..36 {
        let yaw = f64::from(yaw_step) * 10_f64.to_radians();
        for pitch_deg in PITCHES_DEG {
            let candidate = make_keyframe(position, yaw, pitch_deg.to_radians());
            let (at, rotation) = (candidate.translation, candidate.rotation);
            let mut value = score(targets, visible, coverage, at, rotation);
            value -= 0.002 * pitch_deg.abs();
            if let Some(previous) = previous_yaw {
                value -= 0.01 * (angle_between(yaw, previous).to_degrees() - 75.0).max(0.0);
            }
            if best
                .as_ref()
                .is_none_or(|(best_value, _)| value > *best_value)
            {
                best = Some((value, candidate));
            }
        }
    }
    best.expect("the candidate grid is not empty")
}

/// The yaw of a keyframe (rotation about habitat +y), radians.
fn yaw_of(keyframe: &Keyframe) -> f64 {
    let forward = keyframe.rotation * DVec3::NEG_Z;
    (-forward.x).atan2(-forward.z)
}

/// Records what a keyframe sees.
fn record(targets: &[Target], visible: &[bool], coverage: &mut Coverage, keyframe: &Keyframe) {
    for (index, target) in targets.iter().enumerate() {
        if visible[index] && sees(keyframe.translation, keyframe.rotation, target.center) {
            let azimuth = Coverage::azimuth(target.center, keyframe.translation);
            coverage.add(index, azimuth);
        }
    }
}

/// Plans the keyframes for a layout (see [`Target`] for what "seen" means: centre inside the
/// view frustum, one of the object's surface points not hidden by another object's parts).
///
/// Twenty keyframes go once around a squircle 0.9 m (0.85 m) inside the short (long) walls at
/// 1.25-1.55 m height, each turned to the view that sees the least-seen targets; then, while a
/// required target is seen by fewer than [`MIN_VIEWS`] keyframes or from directions less than
/// 40 degrees apart, the best of 40 further loop positions is added (at most 30 keyframes in
/// all), inserted in loop order so that the path still goes around the room.
#[must_use]
pub fn plan_keyframes(layout: &Layout, targets: &[Target], rng: &mut ChaCha8Rng) -> Vec<Keyframe> {
    let occluders = Occluders::new(layout);
    let centre_x = layout.length_m / 2.0;
    let centre_y = layout.width_m / 2.0;
    let radius_x = layout.length_m / 2.0 - 0.9;
    let radius_y = layout.width_m / 2.0 - 0.85;
    // A squircle (|x|^4 + |y|^4 = 1): closer to the corners than an ellipse, so that objects by
    // the walls are seen from wider angles.
    let squircle = |c: f64| c.signum() * c.abs().sqrt();
    // Camera centres as stored (float32).
    let on_loop = |angle: f64, height_m: f64| {
        let position = habitat_from_replica(DVec3::new(
            centre_x + radius_x * squircle(angle.cos()),
            centre_y + radius_y * squircle(angle.sin()),
            height_m,
        ));
        DVec3::from_array(position.to_array().map(round_f32))
    };
    let start = rng.random_range(0.0..std::f64::consts::TAU);
    let mut coverage = Coverage {
        azimuths_rad: vec![Vec::new(); targets.len()],
        spreads_rad: vec![0.0; targets.len()],
    };
    // (loop parameter, keyframe), in loop order.
    let mut planned: Vec<(f64, Keyframe)> = Vec::new();
    let loop_step = std::f64::consts::TAU / LOOP_KEYFRAMES as f64;
    let mut previous_yaw = None;
    for k in 0..LOOP_KEYFRAMES {
        let parameter = loop_step * k as f64 + rng.random_range(-0.08..0.08);
        let position = on_loop(start + parameter, rng.random_range(1.25..1.55));
        let visible = occluders.visibility(targets, position);
        let (_, keyframe) = best_view(targets, &visible, &coverage, position, previous_yaw);
        record(targets, &visible, &mut coverage, &keyframe);
        previous_yaw = Some(yaw_of(&keyframe));
        planned.push((parameter, keyframe));
    }
    // Candidate positions for filling gaps, with what is unoccluded from each.
    let fill_positions: Vec<(f64, DVec3, Vec<bool>)> = (0..2 * LOOP_KEYFRAMES)
        .map(|k| {
            let parameter = loop_step * (k as f64 + 0.25) / 2.0;
            let position = on_loop(start + parameter, 1.4);
            (parameter, position, occluders.visibility(targets, position))
        })
        .collect();
    while planned.len() < MAX_KEYFRAMES
        && targets
            .iter()
            .enumerate()
            .any(|(index, target)| target.required && !coverage.satisfied(index))
    {
        let mut best: Option<(f64, usize, Keyframe)> = None;
        for (slot, (_, position, visible)) in fill_positions.iter().enumerate() {
            for yaw_step in 0..36 {
                let yaw = f64::from(yaw_step) * 10_f64.to_radians();
                for pitch_deg in PITCHES_DEG {
                    let candidate = make_keyframe(*position, yaw, pitch_deg.to_radians());
                    let (at, rotation) = (candidate.translation, candidate.rotation);
                    let value = improvement(targets, visible, &coverage, at, rotation)
                        + 0.01 * score(targets, visible, &coverage, at, rotation);
                    if best
                        .as_ref()
                        .is_none_or(|(best_value, _, _)| value > *best_value)
                    {
                        best = Some((value, slot, candidate));
                    }
                }
            }
        }
        // Stop when no position helps any more.
        let Some((_, slot, keyframe)) = best.filter(|(value, _, _)| *value >= 0.2) else {
            break;
        };
        let (parameter, _, visible) = &fill_positions[slot];
        record(targets, visible, &mut coverage, &keyframe);
        let at = planned.partition_point(|(p, _)| p < parameter);
        planned.insert(at, (*parameter, keyframe));
    }
    planned.into_iter().map(|(_, keyframe)| keyframe).collect()
}
