//! Camera intrinsics and poses shared by every crate.

use glam::{DMat3, DMat4, DVec2, DVec3};

/// Pinhole intrinsics in continuous pixel coordinates: pixel `k` spans `[k, k + 1]`, so at
/// 960 x 540 and a 90 degree horizontal field of view `fx = fy = 480`, `cx = 480`, `cy = 270`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Focal length along x, in pixels.
    pub fx: f64,
    /// Focal length along y, in pixels.
    pub fy: f64,
    /// Principal point x, in pixels.
    pub cx: f64,
    /// Principal point y, in pixels.
    pub cy: f64,
}

impl Intrinsics {
    /// Intrinsics of a square-pixel pinhole camera with the principal point at the image centre,
    /// as habitat-sim builds them from a horizontal field of view.
    #[must_use]
    pub fn from_hfov(width: u32, height: u32, hfov_deg: f64) -> Self {
        let mut tan_half = (hfov_deg.to_radians() / 2.0).tan();
        // libm gives tan(pi/4) = 0.9999999999999999 where numpy (which the published
        // pipeline used) gives exactly 1: snap so that 90 degrees yields fx = 480.0 exactly.
        if (tan_half - 1.0).abs() <= 2.0 * f64::EPSILON {
            tan_half = 1.0;
        }
        let f = (f64::from(width) / 2.0) / tan_half;
        Self {
            width,
            height,
            fx: f,
            fy: f,
            cx: f64::from(width) / 2.0,
            cy: f64::from(height) / 2.0,
        }
    }

    /// Normalised image coordinates of the continuous pixel position `(u, v)`:
    /// `((u - cx) / fx, (v - cy) / fy)`.
    #[must_use]
    pub fn normalized(&self, u: f64, v: f64) -> DVec2 {
        DVec2::new((u - self.cx) / self.fx, (v - self.cy) / self.fy)
    }

    /// The camera-frame point (OpenCV axes) seen at pixel position `(u, v)` at depth `z`:
    /// `((u - cx) / fx * z, (v - cy) / fy * z, z)`.
    #[must_use]
    pub fn unproject(&self, u: f64, v: f64, z: f64) -> DVec3 {
        let n = self.normalized(u, v);
        DVec3::new(n.x * z, n.y * z, z)
    }

    /// The continuous pixel position of a camera-frame point (OpenCV axes, `z > 0` in front):
    /// `(fx x / z + cx, fy y / z + cy)`.
    #[must_use]
    pub fn project(&self, point_in_camera: DVec3) -> DVec2 {
        let p = point_in_camera;
        DVec2::new(self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy)
    }

    /// [`Self::project`] for points in front of the camera: `None` for points at or behind
    /// `min_depth` along the optical axis.
    #[must_use]
    pub fn project_in_front(&self, point_in_camera: DVec3, min_depth: f64) -> Option<DVec2> {
        (point_in_camera.z > min_depth).then(|| self.project(point_in_camera))
    }

    /// Whether a continuous pixel coordinate lies inside the image.
    #[must_use]
    pub fn contains(&self, pixel: DVec2) -> bool {
        pixel.x >= 0.0
            && pixel.y >= 0.0
            && pixel.x < f64::from(self.width)
            && pixel.y < f64::from(self.height)
    }
}

/// A rigid camera-to-world transform in the Replica world frame (z up) with OpenCV camera axes
/// (x right, y down, z forward): `point_in_world = rotation * point_in_camera + translation`.
/// This is what `frame-XXXXXX.pose.txt` holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Camera-to-world rotation.
    pub rotation: DMat3,
    /// Camera centre in the world.
    pub translation: DVec3,
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Self = Self {
        rotation: DMat3::IDENTITY,
        translation: DVec3::ZERO,
    };

    /// The 4 x 4 `world_from_camera` matrix.
    #[must_use]
    pub fn world_from_camera(&self) -> DMat4 {
        DMat4::from_cols(
            self.rotation.x_axis.extend(0.0),
            self.rotation.y_axis.extend(0.0),
            self.rotation.z_axis.extend(0.0),
            self.translation.extend(1.0),
        )
    }

    /// Maps a point from camera to world coordinates.
    #[must_use]
    pub fn transform_point(&self, point_in_camera: DVec3) -> DVec3 {
        self.rotation * point_in_camera + self.translation
    }

    /// Maps a point from world to camera coordinates (the inverse of [`Self::transform_point`]
    /// for a rotation: `R^T (p - t)`).
    #[must_use]
    pub fn camera_point(&self, point_in_world: DVec3) -> DVec3 {
        self.rotation.transpose() * (point_in_world - self.translation)
    }

    /// A camera without roll at `position`, heading `yaw_rad` about world z (0 looks along +x,
    /// positive turns left towards +y) and pitched up by `pitch_rad`: the annotator's fly camera
    /// and `replica-ssg figure --camera x,y,z,yaw,pitch` (degrees there).
    #[must_use]
    pub fn from_yaw_pitch(position: DVec3, yaw_rad: f64, pitch_rad: f64) -> Self {
        let (sy, cy) = yaw_rad.sin_cos();
        let (sp, cp) = pitch_rad.sin_cos();
        let forward = DVec3::new(cp * cy, cp * sy, sp);
        let right = DVec3::new(sy, -cy, 0.0);
        let down = forward.cross(right);
        Self {
            rotation: DMat3::from_cols(right, down, forward),
            translation: position,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_inverts_unproject() {
        // 960 x 540 at 90 degrees: fx = fy = 480, cx = 480, cy = 270 (hand computation).
        let k = Intrinsics::from_hfov(960, 540, 90.0);
        let p = k.unproject(720.0, 30.0, 2.0);
        assert_eq!(p, DVec3::new(1.0, -1.0, 2.0));
        assert_eq!(k.project(p), DVec2::new(720.0, 30.0));
        assert_eq!(k.normalized(480.0, 270.0), DVec2::ZERO);
    }

    #[test]
    fn published_intrinsics_are_exact() {
        // docs/replica-format.md 5.4: 960 x 540 at 90 degrees gives fx = fy = 480, cx = 480, cy = 270.
        let k = Intrinsics::from_hfov(960, 540, 90.0);
        assert_eq!((k.fx, k.fy, k.cx, k.cy), (480.0, 480.0, 480.0, 270.0));
        // 60 degrees: f = 480 / tan(30 deg) = 480 * sqrt(3).
        let k = Intrinsics::from_hfov(960, 540, 60.0);
        assert!((k.fx - 480.0 * 3f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn yaw_pitch_pose_projects_as_expected() {
        // Looking along +x from the origin: a point 2 m ahead and 1 m to the left (+y) and 0.5 m
        // up lands at u = 480 - 480 * 1 / 2 = 240, v = 270 - 480 * 0.5 / 2 = 150.
        let k = Intrinsics::from_hfov(960, 540, 90.0);
        let pose = Pose::from_yaw_pitch(DVec3::ZERO, 0.0, 0.0);
        let pixel = k
            .project_in_front(pose.camera_point(DVec3::new(2.0, 1.0, 0.5)), 0.01)
            .expect("in front");
        assert!(
            (pixel - DVec2::new(240.0, 150.0)).length() < 1e-9,
            "{pixel}"
        );
        assert!(k.contains(pixel));
        // Behind the camera: no pixel.
        assert!(
            k.project_in_front(pose.camera_point(DVec3::new(-2.0, 0.0, 0.0)), 0.01)
                .is_none()
        );
        // Camera and world round trip; the rotation is proper.
        let pose = Pose::from_yaw_pitch(DVec3::new(1.0, 2.0, 3.0), 0.7, -0.3);
        let p = DVec3::new(0.3, -0.2, 5.0);
        assert!((pose.transform_point(pose.camera_point(p)) - p).length() < 1e-12);
        assert!((pose.rotation.determinant() - 1.0).abs() < 1e-12);
        // Yaw 90 degrees looks along +y.
        let pose = Pose::from_yaw_pitch(DVec3::ZERO, std::f64::consts::FRAC_PI_2, 0.0);
        assert!((pose.rotation.z_axis - DVec3::Y).length() < 1e-12);
    }
}
