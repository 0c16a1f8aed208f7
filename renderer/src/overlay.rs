//! What a 3D scene graph looks like from a camera: the outlines of its Gaussians, its edges and
//! where their labels go, in pixels. Pure CPU geometry (no GPU, no drawing library), shared by
//! `replica-ssg figure` (which rasterises it into PNG and SVG) and the annotator's FROSS layer.
//!
//! A node's Gaussian `N(mean, cov)` is drawn as its `k`-sigma ellipsoid `{x : (x - mean)^T cov^-1
//! (x - mean) = k^2}` and projected exactly: the image of an ellipsoid under a pinhole camera is
//! the conic whose dual is `K (A - m m^T) K^T` (with `A = k^2 R^T cov R` and `m` the mean in
//! camera coordinates), an ellipse whenever the ellipsoid lies wholly in front of the camera
//! (`m_z^2 > A_zz`). Its centre is in general not the projected mean; labels sit at the
//! projected mean.

use glam::{DMat2, DMat3, DVec2, DVec3};
use schema::predictions::ScenePredictions;
use schema::{Intrinsics, Pose};

/// Sigma of the drawn ellipsoids (the paper's figures: 2).
pub const DEFAULT_SIGMA: f64 = 2.0;

/// Points nearer than this along the optical axis (metres) are not projected.
pub const MIN_DEPTH_METERS: f64 = 0.05;

/// An ellipse in pixels: `{centre + axes[0] cos t + axes[1] sin t}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipse {
    /// Centre, continuous pixel coordinates.
    pub center: DVec2,
    /// The two semi-axis vectors (orthogonal), pixels.
    pub axes: [DVec2; 2],
}

impl Ellipse {
    /// The ellipse with centre `center` and shape `shape` (symmetric positive definite):
    /// `{u : (u - c)^T shape^-1 (u - c) = 1}`; `None` if `shape` is not positive definite.
    #[must_use]
    pub fn from_shape(center: DVec2, shape: DMat2) -> Option<Self> {
        let (a, b, d) = (shape.x_axis.x, shape.y_axis.x, shape.y_axis.y);
        let mean = 0.5 * (a + d);
        let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
        let (l1, l2) = (mean + radius, mean - radius);
        if !(l2 > 0.0 && l1.is_finite()) {
            return None;
        }
        // Eigenvector of l1: (b, l1 - a), or (l1 - d, b); pick the better conditioned.
        let v = if (l1 - a).abs() + b.abs() > (l1 - d).abs() + b.abs() {
            DVec2::new(b, l1 - a)
        } else {
            DVec2::new(l1 - d, b)
        };
        let v = if v.length_squared() > 0.0 {
            v.normalize()
        } else {
            DVec2::X
        };
        Some(Self {
            center,
            axes: [v * l1.sqrt(), v.perp() * l2.sqrt()],
        })
    }

    /// `n` points around the outline, starting at `centre + axes[0]`.
    #[must_use]
    pub fn outline(&self, n: usize) -> Vec<DVec2> {
        (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                self.center + self.axes[0] * t.cos() + self.axes[1] * t.sin()
            })
            .collect()
    }

    /// Whether the ellipse's bounding box meets the image.
    #[must_use]
    pub fn meets(&self, intrinsics: &Intrinsics) -> bool {
        let half = DVec2::new(
            self.axes[0].x.hypot(self.axes[1].x),
            self.axes[0].y.hypot(self.axes[1].y),
        );
        self.center.x + half.x >= 0.0
            && self.center.y + half.y >= 0.0
            && self.center.x - half.x <= f64::from(intrinsics.width)
            && self.center.y - half.y <= f64::from(intrinsics.height)
    }
}

/// The outline of the `sigma`-sigma ellipsoid of `N(mean, covariance)` (world frame) seen by a
/// camera at `pose` (camera-to-world) with `intrinsics`; `None` when the ellipsoid is not wholly
/// in front of the camera (or degenerate).
#[must_use]
pub fn project_gaussian(
    mean: DVec3,
    covariance: DMat3,
    sigma: f64,
    pose: &Pose,
    intrinsics: &Intrinsics,
) -> Option<Ellipse> {
    let rt = pose.rotation.transpose();
    let m = pose.camera_point(mean);
    let a = rt * covariance * pose.rotation * (sigma * sigma);
    if !(m.z * m.z > a.z_axis.z && m.z > 0.0) {
        return None;
    }
    let k = DMat3::from_cols(
        DVec3::new(intrinsics.fx, 0.0, 0.0),
        DVec3::new(0.0, intrinsics.fy, 0.0),
        DVec3::new(intrinsics.cx, intrinsics.cy, 1.0),
    );
    let outer = DMat3::from_cols(m * m.x, m * m.y, m * m.z);
    let dual = k * (a - outer) * k.transpose();
    // Normalise so that dual[2][2] = -1: dual = [[B - c c^T, -c], [-c^T, -1]].
    let scale = -dual.z_axis.z;
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    let dual = dual * (1.0 / scale);
    let center = -DVec2::new(dual.z_axis.x, dual.z_axis.y);
    let shape = DMat2::from_cols(
        DVec2::new(dual.x_axis.x, dual.x_axis.y),
        DVec2::new(dual.y_axis.x, dual.y_axis.y),
    ) + DMat2::from_cols(center * center.x, center * center.y);
    Ellipse::from_shape(center, shape)
}

/// A node as seen from the camera.
#[derive(Clone, Debug, PartialEq)]
pub struct ProjectedNode {
    /// The node's id in the predictions.
    pub id: u64,
    /// Its class index.
    pub class: u32,
    /// The projected mean, when the mean is in front of the camera.
    pub mean: Option<DVec2>,
    /// The outline of its ellipsoid, when wholly in front of the camera.
    pub ellipse: Option<Ellipse>,
}

/// An edge as seen from the camera (both ends' means in front of the camera).
#[derive(Clone, Debug, PartialEq)]
pub struct ProjectedEdge {
    /// Index of the subject in [`GraphView::nodes`].
    pub subject: usize,
    /// Index of the object in [`GraphView::nodes`].
    pub object: usize,
    /// Top predicate index.
    pub predicate: u32,
    /// The subject's projected mean.
    pub from: DVec2,
    /// The object's projected mean.
    pub to: DVec2,
}

impl ProjectedEdge {
    /// Where the label goes: the midpoint of the edge.
    #[must_use]
    pub fn label_anchor(&self) -> DVec2 {
        (self.from + self.to) * 0.5
    }
}

/// A scene graph projected into one view.
#[derive(Clone, Debug, PartialEq)]
pub struct GraphView {
    /// Every node, in the predictions' order.
    pub nodes: Vec<ProjectedNode>,
    /// Edges with a top predicate whose ends are both in front of the camera.
    pub edges: Vec<ProjectedEdge>,
}

impl GraphView {
    /// Projects a scene's predicted graph (`sigma`-sigma ellipsoids).
    #[must_use]
    pub fn project(
        scene: &ScenePredictions,
        sigma: f64,
        pose: &Pose,
        intrinsics: &Intrinsics,
    ) -> Self {
        let nodes: Vec<ProjectedNode> = scene
            .nodes
            .iter()
            .map(|node| {
                let mean = DVec3::from_array(node.mean);
                let c = node.covariance;
                // Row-major in the file; symmetric anyway.
                let covariance = DMat3::from_cols_array_2d(&c).transpose();
                ProjectedNode {
                    id: node.id,
                    class: node.class,
                    mean: intrinsics.project_in_front(pose.camera_point(mean), MIN_DEPTH_METERS),
                    ellipse: project_gaussian(mean, covariance, sigma, pose, intrinsics),
                }
            })
            .collect();
        let index: std::collections::HashMap<u64, usize> =
            nodes.iter().enumerate().map(|(i, n)| (n.id, i)).collect();
        let edges = scene
            .edges
            .iter()
            .filter_map(|edge| {
                let predicate = edge.top_predicate()?;
                let subject = *index.get(&edge.subject)?;
                let object = *index.get(&edge.object)?;
                Some(ProjectedEdge {
                    subject,
                    object,
                    predicate,
                    from: nodes[subject].mean?,
                    to: nodes[object].mean?,
                })
            })
            .collect();
        Self { nodes, edges }
    }
}

/// The colour of an object class: hues spaced by the golden angle, so neighbouring indices
/// differ clearly; light enough for black labels on most.
#[must_use]
pub fn class_color(class: u32) -> [u8; 3] {
    hsv_color(f64::from(class) * 0.618_033_988_749_895, 0.55, 0.95)
}

/// The colour of a predicate (more saturated than the classes).
#[must_use]
pub fn predicate_color(predicate: u32) -> [u8; 3] {
    hsv_color(
        0.03 + f64::from(predicate) * 0.618_033_988_749_895,
        0.85,
        0.9,
    )
}

/// The 8-bit RGB of a colour given as hue (in turns: any real, taken modulo 1), saturation and
/// value (both in `[0, 1]`), each channel rounded to the nearest byte.
#[must_use]
pub fn hsv_color(hue_turns: f64, saturation: f64, value: f64) -> [u8; 3] {
    let h = hue_turns.rem_euclid(1.0) * 6.0;
    let c = value * saturation;
    let x = c * (1.0 - (h % 2.0 - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = value - c;
    let byte = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    [byte(r), byte(g), byte(b)]
}

/// Black or white, whichever reads better on `background`: black when the relative luminance
/// (gamma 2.2, Rec. 709 weights) exceeds 0.55, as the published figure scripts decide.
#[must_use]
pub fn text_color_on(background: [u8; 3]) -> [u8; 3] {
    let channel = |v: u8| (f64::from(v) / 255.0).powf(2.2);
    let luminance = 0.2126 * channel(background[0])
        + 0.7152 * channel(background[1])
        + 0.0722 * channel(background[2]);
    if luminance > 0.55 {
        [0, 0, 0]
    } else {
        [255; 3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> (Pose, Intrinsics) {
        // Looking along +x from the origin (schema's yaw/pitch camera), 960 x 540, 90 degrees.
        (
            Pose::from_yaw_pitch(DVec3::ZERO, 0.0, 0.0),
            Intrinsics::from_hfov(960, 540, 90.0),
        )
    }

    #[test]
    fn a_sphere_on_the_axis_projects_to_the_circle_of_its_tangent_cone() {
        let (pose, k) = camera();
        // A sphere of radius r = 2 sigma = 0.5 m at distance d = 4 m on the optical axis: its
        // outline is a circle at the principal point of radius f * r / sqrt(d^2 - r^2).
        let sigma_m = 0.25;
        let e = project_gaussian(
            DVec3::new(4.0, 0.0, 0.0),
            DMat3::IDENTITY * (sigma_m * sigma_m),
            2.0,
            &pose,
            &k,
        )
        .expect("in front");
        let expected = 480.0 * 0.5 / (16.0_f64 - 0.25).sqrt();
        assert!((e.center - DVec2::new(480.0, 270.0)).length() < 1e-9);
        assert!((e.axes[0].length() - expected).abs() < 1e-9, "{e:?}");
        assert!((e.axes[1].length() - expected).abs() < 1e-9, "{e:?}");
    }

    #[test]
    fn an_off_axis_ellipsoid_outline_is_tangent_to_the_true_silhouette() {
        let (pose, k) = camera();
        let mean = DVec3::new(3.0, 0.8, -0.4);
        let cov = DMat3::from_cols(
            DVec3::new(0.04, 0.01, 0.0),
            DVec3::new(0.01, 0.02, 0.005),
            DVec3::new(0.0, 0.005, 0.09),
        );
        let e = project_gaussian(mean, cov, 2.0, &pose, &k).expect("in front");
        // Every point of the 2-sigma ellipsoid surface projects inside (or on) the ellipse, and
        // the farthest ones reach it: the outline is the silhouette.
        let a = cov * 4.0;
        let (l, shape) = {
            // A = L L^T by Cholesky, to map the unit sphere onto the ellipsoid.
            let l11 = a.x_axis.x.sqrt();
            let l21 = a.x_axis.y / l11;
            let l31 = a.x_axis.z / l11;
            let l22 = (a.y_axis.y - l21 * l21).sqrt();
            let l32 = (a.y_axis.z - l31 * l21) / l22;
            let l33 = (a.z_axis.z - l31 * l31 - l32 * l32).sqrt();
            let l = DMat3::from_cols(
                DVec3::new(l11, l21, l31),
                DVec3::new(0.0, l22, l32),
                DVec3::new(0.0, 0.0, l33),
            );
            let m = DMat2::from_cols(e.axes[0], e.axes[1]);
            (l, m.inverse())
        };
        let mut max_radius: f64 = 0.0;
        for i in 0..60 {
            for j in 0..120 {
                let theta = std::f64::consts::PI * f64::from(i) / 59.0;
                let phi = std::f64::consts::TAU * f64::from(j) / 120.0;
                let unit = DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                let p = mean + l * unit;
                let pixel = k
                    .project_in_front(pose.camera_point(p), 0.01)
                    .expect("in front");
                max_radius = max_radius.max((shape * (pixel - e.center)).length());
            }
        }
        assert!(max_radius <= 1.0 + 1e-6, "{max_radius}");
        assert!(max_radius > 0.99, "{max_radius}");
    }

    #[test]
    fn ellipsoids_around_or_behind_the_camera_are_not_drawn() {
        let (pose, k) = camera();
        let cov = DMat3::IDENTITY * 0.01;
        assert!(project_gaussian(DVec3::new(-3.0, 0.0, 0.0), cov, 2.0, &pose, &k).is_none());
        // Radius 2 sigma = 0.2 m, centre 0.1 m ahead: the camera is inside.
        assert!(project_gaussian(DVec3::new(0.1, 0.0, 0.0), cov, 2.0, &pose, &k).is_none());
    }

    #[test]
    fn label_colours_follow_luminance() {
        assert_eq!(text_color_on([255, 255, 255]), [0, 0, 0]);
        assert_eq!(text_color_on([20, 20, 120]), [255, 255, 255]);
        assert_ne!(class_color(0), class_color(1));
    }
}
