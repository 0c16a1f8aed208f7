//! Lifting one frame's 2D scene graph to 3D Gaussians (paper eqs. 1-7, fross-spec.md section 2).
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

/// Which Jacobian of the projection the covariance lifting uses (fross-spec.md section 2.4).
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

/// How the sample points of a frame are shared out among its objects (fross-spec.md section 2).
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

/// The camera-frame covariance `S'` of a box (steps 3-6 of fross-spec.md section 2) at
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
    s[2][2] += (s[0][0] + s[1][1]) / 2.0;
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

/// The integer pixel range of the central half of a box along one axis: from `trunc(c - s/4)`
/// to `trunc(c + s/4)` (end excluded).
fn central_half(center: i64, size: i64) -> (i64, i64) {
    let quarter = size as f64 / 4.0;
    let low = (center as f64 - quarter).trunc() as i64;
    let high = (center as f64 + quarter).trunc() as i64;
    (low, high)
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
    let (u_low, u_high) = central_half(object.center_u, object.width);
    let (v_low, v_high) = central_half(object.center_v, object.height);
    let before = points.len();
    let mut pu = u_low;
    while pu < u_high {
        let mut pv = v_low;
        while pv < v_high {
            let z = depth.at(pu, pv);
            points.push(back_project(intrinsics, pose, pu as f64, pv as f64, z));
            pv += SAMPLE_STRIDE_PIXELS;
        }
        pu += SAMPLE_STRIDE_PIXELS;
    }
    debug_assert_eq!(
        points.len() - before,
        real_count(u_low, u_high) * real_count(v_low, v_high)
    );
    (
        points.len() - before,
        published_count(u_low, u_high) * published_count(v_low, v_high),
    )
}

/// Lifts a frame (fross-spec.md section 2): drops the objects without depth at their centre and
/// the relationships touching them (re-indexing the rest), lifts the others to Gaussians and
/// samples their points. Relationships whose indices are outside the frame's objects are dropped
/// too (they cannot name an object).
#[must_use]
pub fn lift_frame(
    frame: &Frame<'_>,
    jacobian: JacobianMode,
    sample_count: SampleCountMode,
) -> LiftedFrame {
    let mut new_index = Vec::with_capacity(frame.objects.len());
    let mut objects = Vec::with_capacity(frame.objects.len());
    let mut all_points = Vec::new();
    let mut predicted_counts = Vec::new();
    for object in frame.objects {
        let z = frame.depth.at(object.center_u, object.center_v);
        if z == 0.0 || !z.is_finite() {
            new_index.push(None);
            continue;
        }
        new_index.push(Some(objects.len() as u32));
        let gaussian = lift_gaussian(object, z, &frame.intrinsics, &frame.pose, jacobian);
        let mut points = Vec::new();
        let target = match sample_count {
            SampleCountMode::Real => &mut points,
            SampleCountMode::Published => &mut all_points,
        };
        let (_, predicted) =
            sample_points(object, &frame.depth, &frame.intrinsics, &frame.pose, target);
        predicted_counts.push(predicted);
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
            let subject = (*new_index.get(r.subject as usize)?)?;
            let object = (*new_index.get(r.object as usize)?)?;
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
