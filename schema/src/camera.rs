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
}
