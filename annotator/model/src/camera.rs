//! The fly/orbit camera, in the Replica world frame (metres, z up), producing OpenCV-axes poses
//! (x right, y down, z forward) as `schema::Pose` and the renderer expect.

use glam::{DMat3, DVec2, DVec3};
use schema::{Intrinsics, Pose};

/// Largest pitch, just short of straight up or down (radians).
const MAX_PITCH_RAD: f64 = 89.0 * std::f64::consts::PI / 180.0;

/// A camera without roll: position, heading and pitch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlyCamera {
    /// Camera centre, Replica world.
    pub position: DVec3,
    /// Heading about world z, radians; 0 looks along +x.
    pub yaw_rad: f64,
    /// Elevation, radians; positive looks up.
    pub pitch_rad: f64,
}

impl Default for FlyCamera {
    fn default() -> Self {
        Self {
            position: DVec3::new(0.0, -3.0, 1.5),
            yaw_rad: std::f64::consts::FRAC_PI_2,
            pitch_rad: 0.0,
        }
    }
}

impl FlyCamera {
    /// Unit viewing direction.
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        self.pose().rotation.z_axis
    }

    /// Unit right vector (horizontal).
    #[must_use]
    pub fn right(&self) -> DVec3 {
        self.pose().rotation.x_axis
    }

    /// The camera pose: `world_from_camera` with OpenCV axes (columns right, down, forward),
    /// schema's [`Pose::from_yaw_pitch`] (the convention `replica-ssg figure --camera` shares).
    #[must_use]
    pub fn pose(&self) -> Pose {
        Pose::from_yaw_pitch(self.position, self.yaw_rad, self.pitch_rad)
    }

    /// The camera looking along `pose`'s optical axis from its centre (roll is dropped).
    #[must_use]
    pub fn from_pose(pose: &Pose) -> Self {
        let f = pose.rotation.z_axis;
        let f = if f.length_squared() > 0.0 {
            f.normalize()
        } else {
            DVec3::X
        };
        Self {
            position: pose.translation,
            yaw_rad: f.y.atan2(f.x),
            pitch_rad: f
                .z
                .clamp(-1.0, 1.0)
                .asin()
                .clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD),
        }
    }

    /// Moves in the horizontal plane (`forward_m` along the heading, `right_m` sideways) and
    /// vertically (`up_m` along world z), as the published labeller's W A S D Z X did.
    pub fn translate(&mut self, forward_m: f64, right_m: f64, up_m: f64) {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let heading = DVec3::new(cy, sy, 0.0);
        self.position += heading * forward_m + self.right() * right_m + DVec3::Z * up_m;
    }

    /// Turns (positive yaw = left) and looks up (positive pitch).
    pub fn rotate(&mut self, yaw_rad: f64, pitch_rad: f64) {
        self.yaw_rad = (self.yaw_rad + yaw_rad).rem_euclid(std::f64::consts::TAU);
        self.pitch_rad = (self.pitch_rad + pitch_rad).clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
    }

    /// Turns to look at `target` from where the camera is.
    pub fn look_at(&mut self, target: DVec3) {
        let d = target - self.position;
        if d.length_squared() < 1e-12 {
            return;
        }
        let d = d.normalize();
        self.yaw_rad = d.y.atan2(d.x);
        self.pitch_rad =
            d.z.clamp(-1.0, 1.0)
                .asin()
                .clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
    }

    /// Orbits around `target`, keeping the distance, then looks at it.
    pub fn orbit(&mut self, target: DVec3, yaw_rad: f64, pitch_rad: f64) {
        let offset = self.position - target;
        let distance = offset.length().max(0.05);
        let mut around = Self::from_pose(&Pose {
            rotation: DMat3::from_cols(DVec3::X, DVec3::Y, offset / distance),
            translation: target,
        });
        around.rotate(-yaw_rad, -pitch_rad);
        self.position = target + around.forward() * distance;
        self.look_at(target);
    }

    /// Moves towards (`amount_m > 0`) or away from the point looked at.
    pub fn dolly(&mut self, amount_m: f64) {
        self.position += self.forward() * amount_m;
    }

    /// Places the camera to see a box of radius `radius_m` centred at `target`, keeping the
    /// direction it looks from (but not closer than 0.5 m).
    pub fn frame(&mut self, target: DVec3, radius_m: f64, hfov_rad: f64) {
        let distance = (radius_m / (hfov_rad * 0.5).tan() * 1.3).max(0.5);
        let mut dir = target - self.position;
        if dir.length_squared() < 1e-12 {
            dir = self.forward();
        }
        self.position = target - dir.normalize() * distance;
        self.look_at(target);
    }
}

/// Nearest depth along the optical axis that [`project`] projects (metres).
pub const MIN_PROJECT_DEPTH_M: f64 = 0.01;

/// Projects a world point to continuous pixel coordinates; `None` behind or too near the camera
/// (schema's [`Pose::camera_point`] and [`Intrinsics::project_in_front`]).
#[must_use]
pub fn project(pose: &Pose, intrinsics: &Intrinsics, point_in_world: DVec3) -> Option<DVec2> {
    intrinsics.project_in_front(pose.camera_point(point_in_world), MIN_PROJECT_DEPTH_M)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_axes_are_opencv() {
        let cam = FlyCamera {
            position: DVec3::ZERO,
            yaw_rad: 0.0,
            pitch_rad: 0.0,
        };
        let p = cam.pose();
        // Looking along +x with z up: right = -y, down = -z.
        assert!((p.rotation.x_axis - DVec3::new(0.0, -1.0, 0.0)).length() < 1e-12);
        assert!((p.rotation.y_axis - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
        assert!((p.rotation.z_axis - DVec3::X).length() < 1e-12);
        // A habitat keyframe with identity rotation looks along Replica +y (spec 5.3).
        let k = schema::Keyframe::from_arrays([0.0; 3], [1.0, 0.0, 0.0, 0.0]);
        let k_pose = renderer::trajectory::pose_from_keyframe(&k).unwrap();
        let from_k = FlyCamera::from_pose(&k_pose);
        assert!((from_k.yaw_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((from_k.pose().rotation - k_pose.rotation).abs_diff_eq(DMat3::ZERO, 1e-12));
    }

    #[test]
    fn projection_and_look_at() {
        let mut cam = FlyCamera {
            position: DVec3::new(1.0, 1.0, 1.0),
            yaw_rad: 0.3,
            pitch_rad: 0.2,
        };
        let target = DVec3::new(4.0, -2.0, 0.5);
        cam.look_at(target);
        let k = Intrinsics::from_hfov(960, 540, 90.0);
        let px = project(&cam.pose(), &k, target).unwrap();
        assert!((px - DVec2::new(480.0, 270.0)).length() < 1e-9);
        // A point 1 m right and 1 m ahead of an x-looking camera lands at u = cx + fx.
        let cam = FlyCamera {
            position: DVec3::ZERO,
            yaw_rad: 0.0,
            pitch_rad: 0.0,
        };
        let px = project(&cam.pose(), &k, DVec3::new(1.0, -1.0, 0.0)).unwrap();
        assert!((px - DVec2::new(960.0, 270.0)).length() < 1e-9);
        assert!(project(&cam.pose(), &k, DVec3::new(-1.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn orbit_keeps_distance_and_looks_at_target() {
        let mut cam = FlyCamera {
            position: DVec3::new(3.0, 0.0, 1.0),
            yaw_rad: 0.0,
            pitch_rad: 0.0,
        };
        let target = DVec3::new(0.0, 0.0, 1.0);
        cam.orbit(target, 0.5, 0.2);
        assert!(((cam.position - target).length() - 3.0).abs() < 1e-9);
        assert!((cam.forward() - (target - cam.position).normalize()).length() < 1e-9);
        cam.translate(1.0, 0.0, 0.5);
        assert!(((cam.position - target).length() - 3.0).abs() > 1e-3);
    }
}
