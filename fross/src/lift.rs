//! Lifting one frame's 2D scene graph to 3D Gaussians (paper eqs. 1-7, docs/fross-spec.md section 2).
//!
//! Pixel coordinates `(u, v)` have `u` to the right and `v` down; camera axes are OpenCV's (x
//! right, y down, z forward); the pose maps camera to world (`P_world = R P_cam + t`).

use glam::{DMat3, DVec3};
use schema::{Intrinsics, Pose};

use crate::gaussian::Gaussian;

/// Spacing of the sample points kept with each object, in pixels (the published value).
pub const SAMPLE_STRIDE_PIXELS: i64 = 50;

/// One object of a 2D scene graph: a class and an integer box given by centre and size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameObject {
    /// Class index (into `VisualGenome_list` for ReplicaSSG).
    pub class: u32,
    /// Box centre column, in pixels.
    pub center_u: i64,
    /// Box centre row, in pixels.
    pub center_v: i64,
    /// Box width, in pixels.
    pub width: i64,
    /// Box height, in pixels.
    pub height: i64,
}

impl FrameObject {
    /// An object from a COCO box `[x, y, w, h]` (integers) and a COCO `category_id`:
    /// centre `(x + w / 2, y + h / 2)` with integer division, class `category_id - 1`.
    /// `None` when `category_id` is 0 or the box has a negative size.
    #[must_use]
    pub fn from_coco(category_id: u32, x: i64, y: i64, w: i64, h: i64) -> Option<Self> {
        if category_id == 0 || w < 0 || h < 0 {
            return None;
        }
        Some(Self {
            class: category_id - 1,
            center_u: x + w / 2,
            center_v: y + h / 2,
            width: w,
            height: h,
        })
    }
}

/// A ground-truth 2D scene graph frame (`schema::frames::GtFrame`: COCO boxes
/// `(category_id, [x, y, w, h])` and `[subject, object, predicate]` indexing them) as FROSS takes
/// it: boxes [`FrameObject::from_coco`] refuses are dropped, with the relationships naming them.
#[must_use]
pub fn gt_frame_input(
    frame: &schema::frames::GtFrame,
) -> (Vec<FrameObject>, Vec<FrameRelationship>) {
    let mut index = Vec::with_capacity(frame.boxes.len());
    let mut objects = Vec::with_capacity(frame.boxes.len());
    for &(category, [x, y, w, h]) in &frame.boxes {
        match FrameObject::from_coco(category, x, y, w, h) {
            Some(o) => {
                index.push(Some(objects.len() as u32));
                objects.push(o);
            }
            None => index.push(None),
        }
    }
    let relationships = frame
        .relationships
        .iter()
        .filter_map(|&[s, o, p]| {
            Some(FrameRelationship {
                subject: (*index.get(s as usize)?)?,
                object: (*index.get(o as usize)?)?,
                predicate: p,
            })
        })
        .collect();
    (objects, relationships)
}

/// The largest distance of a box corner from the image origin that [`FrameObject::from_corners`]
/// keeps, in pixels: far outside any image (16384 pixels at most), small enough that the integer
/// centres and sizes can never overflow. Boxes are clipped to the image before lifting anyway.
pub const MAX_CORNER_PIXELS: f64 = 1e9;

impl FrameObject {
    /// An object from a predicted box `[x1, y1, x2, y2]` (pixels, `x1 <= x2`, `y1 <= y2`) as
    /// the published code converts it: `x = trunc(x1)`, `w = trunc(x2 - x1)`, centre
    /// `x + w / 2` (integer division), the same for `y`. Corners are first clamped to
    /// `[-MAX_CORNER_PIXELS, MAX_CORNER_PIXELS]` (a NaN counts as 0), so any input gives an
    /// object with bounded coordinates.
    #[must_use]
    pub fn from_corners(class: u32, corners: [f64; 4]) -> Self {
        let [x1, y1, x2, y2] = corners.map(|v| {
            if v.is_nan() {
                0.0
            } else {
                v.clamp(-MAX_CORNER_PIXELS, MAX_CORNER_PIXELS)
            }
        });
        // In range: every value is at most 2e9 in magnitude.
        let (x, y) = (x1.trunc() as i64, y1.trunc() as i64);
        let (w, h) = ((x2 - x1).trunc() as i64, (y2 - y1).trunc() as i64);
        Self {
            class,
            center_u: x + w / 2,
            center_v: y + h / 2,
            width: w,
            height: h,
        }
    }

    /// The box clipped to an image of `width` x `height` pixels: its corners `x = centre -
    /// size / 2` and `x + size` (the exact inverse of the centre rule) are clamped to
    /// `[0, width]` and `[0, height]`, and the centre recomputed by the same rule. A box inside
    /// the image is returned unchanged (ground-truth boxes always are); `None` for a box with a
    /// negative size, or with a positive size but nothing inside the image. This bounds the
    /// sample points of any box by the image size (docs/fross-spec.md section 5.6).
    #[must_use]
    pub fn clipped_to(&self, width: u32, height: u32) -> Option<Self> {
        fn axis(center: i64, size: i64, limit: u32) -> Option<(i64, i64)> {
            if size < 0 {
                return None;
            }
            let limit = i64::from(limit);
            let low = center.saturating_sub(size / 2);
            let high = low.saturating_add(size);
            let (clipped_low, clipped_high) = (low.clamp(0, limit), high.clamp(0, limit));
            let clipped = clipped_high - clipped_low;
            if size > 0 && clipped == 0 {
                return None;
            }
            Some((clipped_low + clipped / 2, clipped))
        }
        let (center_u, width) = axis(self.center_u, self.width, width)?;
        let (center_v, height) = axis(self.center_v, self.height, height)?;
        Some(Self {
            class: self.class,
            center_u,
            center_v,
            width,
            height,
        })
    }
}

/// One relationship of a 2D scene graph: indices into the frame's objects and a predicate index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameRelationship {
    /// Subject: index into the frame's objects.
    pub subject: u32,
    /// Object: index into the frame's objects.
    pub object: u32,
    /// Predicate index (into `VisualGenome_rel` for ReplicaSSG).
    pub predicate: u32,
}

/// A depth image in metres, row-major, 0 where there is no depth.
#[derive(Clone, Copy, Debug)]
pub struct DepthImage<'a> {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` depths in metres, row by row.
    pub depth_meters: &'a [f64],
}

impl DepthImage<'_> {
    /// The depth at column `u`, row `v`, in metres; 0 outside the image.
    #[must_use]
    pub fn at(&self, u: i64, v: i64) -> f64 {
        if u < 0 || v < 0 || u >= i64::from(self.width) || v >= i64::from(self.height) {
            return 0.0;
        }
        // In range: both are non-negative and below the image size.
        let index = v as usize * self.width as usize + u as usize;
        self.depth_meters.get(index).copied().unwrap_or(0.0)
    }
}

/// Everything FROSS needs of one frame.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// The frame's objects, in order.
    pub objects: &'a [FrameObject],
    /// The frame's relationships (indices into `objects`).
    pub relationships: &'a [FrameRelationship],
    /// The depth image.
    pub depth: DepthImage<'a>,
    /// Camera-to-world pose.
    pub pose: Pose,
    /// Camera intrinsics.
    pub intrinsics: Intrinsics,
}

/// Which Jacobian of the projection the covariance lifting uses (docs/fross-spec.md section 2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum JacobianMode {
    /// The published implementation: `j13 = -x fx / z^2`, `j23 = -y fy / z^2` with `x, y` the
    /// normalised image coordinates (the default).
    #[default]
    Published,
    /// The exact derivative of the projection: `j13 = -x fx / z`, `j23 = -y fy / z`.
    Exact,
}

impl JacobianMode {
    /// The option's name on the command line and in `predictions.json`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Published => "published",
            Self::Exact => "exact",
        }
    }
}

/// How the sample points of a frame are shared out among its objects (docs/fross-spec.md section 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SampleCountMode {
    /// Each object keeps the points it produced (the default).
    #[default]
    Real,
    /// Reproduces a known bug of the published code: the frame's points (all objects' points in
    /// object order) are cut at the predicted counts `(floor(dx/50)+1) * (floor(dy/50)+1)`, which
    /// are too large when `dx` or `dy` is a multiple of 50, so points shift onto later objects.
    Published,
}

impl SampleCountMode {
    /// The option's name on the command line and in `predictions.json`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Real => "real",
            Self::Published => "published",
        }
    }
}

/// A lifted object: a class, a Gaussian and sample points, in world coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct LiftedObject {
    /// Class index.
    pub class: u32,
    /// The 3D Gaussian.
    pub gaussian: Gaussian,
    /// The sample points (metres, world frame), in order.
    pub points: Vec<DVec3>,
}

/// A lifted frame: the objects with depth at their centre, and the relationships between them
/// re-indexed into `objects`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LiftedFrame {
    /// The surviving objects, in frame order.
    pub objects: Vec<LiftedObject>,
    /// The surviving relationships, indices into `objects`.
    pub relationships: Vec<FrameRelationship>,
}

/// The camera-frame covariance `S'` of a box (steps 3-6 of docs/fross-spec.md section 2) at
/// normalised image coordinates `(x, y)` and depth `z`: `J+ diag(w^2, h^2)/12 J+^T` plus the
/// mean of its first two diagonal entries added to the depth variance.
#[must_use]
pub fn camera_covariance(
    intrinsics: &Intrinsics,
    x: f64,
    y: f64,
    z: f64,
    width: f64,
    height: f64,
    jacobian: JacobianMode,
) -> DMat3 {
    let pseudo_inverse = jacobian_pseudo_inverse(intrinsics, x, y, z, jacobian);
    let var_u = width * width / 12.0;
    let var_v = height * height / 12.0;
    // S''[r][c] = sum_k J+[r][k] var_k J+[c][k]; `pseudo_inverse[r] = (J+[r][0], J+[r][1])`.
    let mut s = [[0.0; 3]; 3];
    for (r, row) in s.iter_mut().enumerate() {
        for (c, value) in row.iter_mut().enumerate() {
            *value = pseudo_inverse[r][0] * var_u * pseudo_inverse[c][0]
                + pseudo_inverse[r][1] * var_v * pseudo_inverse[c][1];
        }
    }
    s[2][2] += f64::midpoint(s[0][0], s[1][1]);
    crate::gaussian::from_rows(&s)
}

/// The Jacobian `J = [[fx/z, 0, j13], [0, fy/z, j23]]` as two rows.
#[must_use]
pub fn jacobian(
    intrinsics: &Intrinsics,
    x: f64,
    y: f64,
    z: f64,
    mode: JacobianMode,
) -> [[f64; 3]; 2] {
    let (fx, fy) = (intrinsics.fx, intrinsics.fy);
    let (j13, j23) = match mode {
        JacobianMode::Published => (-x * fx / (z * z), -y * fy / (z * z)),
        JacobianMode::Exact => (-x * fx / z, -y * fy / z),
    };
    [[fx / z, 0.0, j13], [0.0, fy / z, j23]]
}

/// The Moore-Penrose pseudo-inverse `J+ = J^T (J J^T)^-1` (3 x 2, as three rows) of the
/// Jacobian at normalised coordinates `(x, y)` and depth `z`.
#[must_use]
pub fn jacobian_pseudo_inverse(
    intrinsics: &Intrinsics,
    x: f64,
    y: f64,
    z: f64,
    mode: JacobianMode,
) -> [[f64; 2]; 3] {
    pseudo_inverse_2x3(&jacobian(intrinsics, x, y, z, mode))
}

/// The pseudo-inverse `A^T (A A^T)^-1` of a full-row-rank 2 x 3 matrix (three rows of two).
#[must_use]
pub fn pseudo_inverse_2x3(a: &[[f64; 3]; 2]) -> [[f64; 2]; 3] {
    let dot = |p: &[f64; 3], q: &[f64; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
    let m00 = dot(&a[0], &a[0]);
    let m01 = dot(&a[0], &a[1]);
    let m11 = dot(&a[1], &a[1]);
    let det = m00 * m11 - m01 * m01;
    // (A A^T)^-1 = [[m11, -m01], [-m01, m00]] / det
    let inv = [[m11 / det, -m01 / det], [-m01 / det, m00 / det]];
    let mut out = [[0.0; 2]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, value) in row.iter_mut().enumerate() {
            *value = a[0][r] * inv[0][c] + a[1][r] * inv[1][c];
        }
    }
    out
}

/// Back-projects pixel `(u, v)` at depth `z` metres to the world:
/// `R ((u - cx)/fx z, (v - cy)/fy z, z) + t`.
#[must_use]
pub fn back_project(intrinsics: &Intrinsics, pose: &Pose, u: f64, v: f64, z: f64) -> DVec3 {
    pose.transform_point(intrinsics.unproject(u, v, z))
}

/// Lifts one object with depth `z > 0` at its centre: mean and covariance (no points).
#[must_use]
pub fn lift_gaussian(
    object: &FrameObject,
    z: f64,
    intrinsics: &Intrinsics,
    pose: &Pose,
    jacobian: JacobianMode,
) -> Gaussian {
    let u = object.center_u as f64;
    let v = object.center_v as f64;
    let glam::DVec2 { x, y } = intrinsics.normalized(u, v);
    let mean = pose.transform_point(intrinsics.unproject(u, v, z));
    let camera = camera_covariance(
        intrinsics,
        x,
        y,
        z,
        object.width as f64,
        object.height as f64,
        jacobian,
    );
    let covariance = pose.rotation * camera * pose.rotation.transpose();
    Gaussian { mean, covariance }
}

/// Below this magnitude, `c` and `s / 4` and their sum are exact in `f64` (53-bit mantissa).
const EXACT_HALF_LIMIT: u64 = 1 << 50;

/// The integer pixel range of the central half of a box along one axis: from `trunc(c - s/4)`
/// to `trunc(c + s/4)` (end excluded), with `c - s/4` a real number (docs/fross-spec.md
/// section 2). Where `f64` holds both terms and the sum exactly (every clipped box), this is
/// the integer division `(4c -+ s) / 4`, which truncates toward zero as `trunc` does.
fn central_half(center: i64, size: i64) -> (i64, i64) {
    if center.unsigned_abs() < EXACT_HALF_LIMIT && size.unsigned_abs() < EXACT_HALF_LIMIT {
        // In range: |4c| + |s| < 2^53.
        return ((4 * center - size) / 4, (4 * center + size) / 4);
    }
    let quarter = size as f64 / 4.0;
    let low = (center as f64 - quarter).trunc() as i64;
    let high = (center as f64 + quarter).trunc() as i64;
    (low, high)
}

/// The sampled pixel grid of a box: the columns `u_low, u_low + 50, ... < u_high` and the
/// rows likewise.
#[derive(Clone, Copy, Debug)]
struct SampleGrid {
    u_low: i64,
    u_high: i64,
    v_low: i64,
    v_high: i64,
}

impl SampleGrid {
    fn of(object: &FrameObject) -> Self {
        let (u_low, u_high) = central_half(object.center_u, object.width);
        let (v_low, v_high) = central_half(object.center_v, object.height);
        Self {
            u_low,
            u_high,
            v_low,
            v_high,
        }
    }

    /// The number of points the grid yields.
    fn real_count(&self) -> usize {
        real_count(self.u_low, self.u_high) * real_count(self.v_low, self.v_high)
    }

    /// The published code's prediction of that count.
    fn published_count(&self) -> usize {
        published_count(self.u_low, self.u_high) * published_count(self.v_low, self.v_high)
    }

    /// Appends the grid's points (outer loop over columns, inner over rows) to `points`.
    fn sample(
        &self,
        depth: &DepthImage<'_>,
        intrinsics: &Intrinsics,
        pose: &Pose,
        points: &mut Vec<DVec3>,
    ) {
        let mut pu = self.u_low;
        while pu < self.u_high {
            let mut pv = self.v_low;
            while pv < self.v_high {
                let z = depth.at(pu, pv);
                points.push(back_project(intrinsics, pose, pu as f64, pv as f64, z));
                pv += SAMPLE_STRIDE_PIXELS;
            }
            pu += SAMPLE_STRIDE_PIXELS;
        }
    }
}

/// The number of sample points `range(low, high, 50)` yields.
fn real_count(low: i64, high: i64) -> usize {
    if high <= low {
        0
    } else {
        usize::try_from((high - low + SAMPLE_STRIDE_PIXELS - 1) / SAMPLE_STRIDE_PIXELS).unwrap_or(0)
    }
}

/// The published code's prediction of that count, `floor((high - low) / 50) + 1`.
fn published_count(low: i64, high: i64) -> usize {
    usize::try_from((high - low).div_euclid(SAMPLE_STRIDE_PIXELS) + 1).unwrap_or(0)
}

/// Appends the sample points of an object's box to `points`: every 50th pixel of the box's
/// central half (outer loop over columns, inner over rows), each back-projected with its own
/// depth (depth 0 included: such a point lands on the camera centre). Returns
/// `(points produced, points the published code predicts)`.
pub fn sample_points(
    object: &FrameObject,
    depth: &DepthImage<'_>,
    intrinsics: &Intrinsics,
    pose: &Pose,
    points: &mut Vec<DVec3>,
) -> (usize, usize) {
    let grid = SampleGrid::of(object);
    let before = points.len();
    grid.sample(depth, intrinsics, pose, points);
    debug_assert_eq!(points.len() - before, grid.real_count());
    (points.len() - before, grid.published_count())
}

/// Frames with up to this many objects re-index their relationships without allocating.
const INLINE_OBJECTS: usize = 64;

/// Lifts a frame (docs/fross-spec.md section 2): clips every box to the depth image
/// ([`FrameObject::clipped_to`], dropping boxes entirely outside), drops the objects without
/// depth at their centre and
/// the relationships touching them (re-indexing the rest), lifts the others to Gaussians and
/// samples their points. Relationships whose indices are outside the frame's objects are dropped
/// too (they cannot name an object).
#[must_use]
pub fn lift_frame(
    frame: &Frame<'_>,
    jacobian: JacobianMode,
    sample_count: SampleCountMode,
) -> LiftedFrame {
    // The new index of each object (`DROPPED` if dropped), on the stack for a usual frame.
    const DROPPED: u32 = u32::MAX;
    let mut inline = [DROPPED; INLINE_OBJECTS];
    let mut spilled = Vec::new();
    let new_index: &mut [u32] = if frame.objects.len() <= INLINE_OBJECTS {
        &mut inline[..frame.objects.len()]
    } else {
        spilled.resize(frame.objects.len(), DROPPED);
        &mut spilled
    };
    let mut objects = Vec::with_capacity(frame.objects.len());
    let mut all_points = Vec::new();
    let mut predicted_counts = Vec::new();
    for (index, object) in frame.objects.iter().enumerate() {
        let Some(clipped) = object.clipped_to(frame.depth.width, frame.depth.height) else {
            continue;
        };
        let object = &clipped;
        let z = frame.depth.at(object.center_u, object.center_v);
        if z == 0.0 || !z.is_finite() {
            continue;
        }
        // In range: at most one object per input object, and `u32` indexes the relationships.
        new_index[index] = objects.len() as u32;
        let gaussian = lift_gaussian(object, z, &frame.intrinsics, &frame.pose, jacobian);
        let grid = SampleGrid::of(object);
        let mut points = Vec::new();
        match sample_count {
            SampleCountMode::Real => {
                // The exact count, so that the node's point list is allocated once.
                points.reserve_exact(grid.real_count());
                grid.sample(&frame.depth, &frame.intrinsics, &frame.pose, &mut points);
            }
            SampleCountMode::Published => {
                grid.sample(
                    &frame.depth,
                    &frame.intrinsics,
                    &frame.pose,
                    &mut all_points,
                );
                predicted_counts.push(grid.published_count());
            }
        }
        objects.push(LiftedObject {
            class: object.class,
            gaussian,
            points,
        });
    }
    if sample_count == SampleCountMode::Published {
        let mut start = 0usize;
        for (object, &count) in objects.iter_mut().zip(&predicted_counts) {
            let begin = start.min(all_points.len());
            let end = (start + count).min(all_points.len());
            object.points.extend_from_slice(&all_points[begin..end]);
            start += count;
        }
    }
    let relationships = frame
        .relationships
        .iter()
        .filter_map(|r| {
            let subject = *new_index
                .get(r.subject as usize)
                .filter(|&&i| i != DROPPED)?;
            let object = *new_index
                .get(r.object as usize)
                .filter(|&&i| i != DROPPED)?;
            Some(FrameRelationship {
                subject,
                object,
                predicate: r.predicate,
            })
        })
        .collect();
    LiftedFrame {
        objects,
        relationships,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// A frame at the identity pose with [`intrinsics`] and a 192 x 144 depth image.
    fn frame<'a>(
        objects: &'a [FrameObject],
        relationships: &'a [FrameRelationship],
        depth: &'a [f64],
    ) -> Frame<'a> {
        Frame {
            objects,
            relationships,
            depth: DepthImage {
                width: 192,
                height: 144,
                depth_meters: depth,
            },
            pose: Pose::IDENTITY,
            intrinsics: intrinsics(),
        }
    }

    #[test]
    fn the_integer_central_half_is_the_real_number_rule() {
        // The rule of docs/fross-spec.md section 2, in f64: trunc(c -+ s/4).
        let by_floats = |c: i64, s: i64| {
            let q = s as f64 / 4.0;
            ((c as f64 - q).trunc() as i64, (c as f64 + q).trunc() as i64)
        };
        for c in -130..130 {
            for s in -130..130 {
                assert_eq!(central_half(c, s), by_floats(c, s), "c {c} s {s}");
            }
        }
        for (c, s) in [
            (1 << 49, 7),
            (-(1 << 49), (1 << 50) - 1),
            (1 << 50, 3),
            (i64::MAX, 5),
        ] {
            assert_eq!(central_half(c, s), by_floats(c, s), "c {c} s {s}");
        }
    }

    #[test]
    fn relationships_are_reindexed_past_the_inline_object_count() {
        // Depth 1 except column 10; every third object (j % 3 == 0) is centred there and dropped.
        // Kept object j becomes j - (j / 3 + 1) (the dropped ones are 0, 3, ..., up to j), and
        // of the chain j -> j + 1 only the pairs with j % 3 == 1 keep both ends.
        let mut depth = vec![1.0; 192 * 144];
        for v in 0..144 {
            depth[v * 192 + 10] = 0.0;
        }
        for count in [INLINE_OBJECTS - 4, INLINE_OBJECTS + 6] {
            let objects: Vec<FrameObject> = (0..count as i64)
                .map(|j| FrameObject {
                    class: 1,
                    center_u: if j % 3 == 0 { 10 } else { 20 + j },
                    center_v: 70,
                    width: 4,
                    height: 4,
                })
                .collect();
            let relationships: Vec<FrameRelationship> = (0..count as u32 - 1)
                .map(|j| FrameRelationship {
                    subject: j,
                    object: j + 1,
                    predicate: j,
                })
                .collect();
            let frame = frame(&objects, &relationships, &depth);
            let lifted = lift_frame(&frame, JacobianMode::Published, SampleCountMode::Real);
            assert_eq!(lifted.objects.len(), count - count.div_ceil(3), "{count}");
            let expected: Vec<FrameRelationship> = (0..count as u32 - 1)
                .filter(|j| j % 3 == 1)
                .map(|j| FrameRelationship {
                    subject: j - (j / 3 + 1),
                    object: j + 1 - (j / 3 + 1),
                    predicate: j,
                })
                .collect();
            assert_eq!(lifted.relationships, expected, "{count}");
        }
    }

    #[test]
    fn boxes_inside_the_image_are_not_changed_by_clipping() {
        // Hand values: x = 10, w = 31 gives centre 10 + 15 = 25; the inverse 25 - 15 = 10.
        for (x, y, w, h) in [
            (10, 20, 31, 40),
            (0, 0, 192, 144),
            (191, 143, 0, 0),
            (5, 5, 1, 1),
        ] {
            let object = FrameObject::from_coco(1, x, y, w, h).expect("object");
            assert_eq!(object.clipped_to(192, 144), Some(object), "{x} {y} {w} {h}");
        }
    }

    #[test]
    fn boxes_are_clipped_to_the_image_and_boxes_outside_dropped() {
        // [-1e9, 1e9] on both axes becomes the whole image: centre (96, 72), size 192 x 144.
        let huge = FrameObject::from_corners(3, [-1e9, -1e9, 1e9, 1e9]);
        let clipped = huge.clipped_to(192, 144).expect("inside");
        assert_eq!(
            clipped,
            FrameObject {
                class: 3,
                center_u: 96,
                center_v: 72,
                width: 192,
                height: 144
            }
        );
        // Corners beyond the clamp and NaN give bounded objects, never an overflow.
        for corners in [
            [-1e300, -1e300, 1e300, 1e300],
            [f64::NAN, 0.0, f64::INFINITY, 5.0],
        ] {
            let o = FrameObject::from_corners(0, corners);
            assert!(o.width.abs() <= 2_000_000_000, "{o:?}");
            let _ = o.clipped_to(192, 144);
        }
        // Entirely left of, or below, the image: dropped.
        let left = FrameObject::from_corners(0, [-500.0, 10.0, -100.0, 50.0]);
        assert_eq!(left.clipped_to(192, 144), None);
        let below = FrameObject::from_corners(0, [10.0, 400.0, 50.0, 600.0]);
        assert_eq!(below.clipped_to(192, 144), None);
        // Half outside on the right: [150, 300) becomes [150, 192), centre 150 + 21 = 171.
        let right = FrameObject::from_corners(0, [150.0, 10.0, 300.0, 50.0]);
        let clipped = right.clipped_to(192, 144).expect("inside");
        assert_eq!((clipped.center_u, clipped.width), (171, 42));
    }

    #[test]
    fn a_huge_box_samples_at_most_the_image() {
        // Before clipping, a 2e9 x 2e9 box sampled (1e9 / 50)^2 = 4e14 points.
        let depth = vec![1.0; 192 * 144];
        let object = FrameObject::from_corners(0, [-1e9, -1e9, 1e9, 1e9]);
        let objects = [object];
        let frame = frame(&objects, &[], &depth);
        for mode in [SampleCountMode::Real, SampleCountMode::Published] {
            let lifted = lift_frame(&frame, JacobianMode::Published, mode);
            assert_eq!(lifted.objects.len(), 1);
            // Central half 96 x 72 from (48, 36): columns 48, 98 and rows 36, 86.
            assert_eq!(lifted.objects[0].points.len(), 4, "{mode:?}");
        }
    }
}
