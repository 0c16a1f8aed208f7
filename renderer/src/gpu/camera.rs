//! The camera uniform of a [`CameraView`] (the view itself is [`crate::view`]).

use crate::view::CameraView;

impl CameraView {
    /// The uniform block the shaders read.
    #[must_use]
    pub fn uniform(&self) -> CameraUniform {
        let camera_from_world = self.world_from_camera.world_from_camera().inverse();
        let clip_from_world = self.clip_from_camera() * camera_from_world;
        let z_row = camera_from_world.row(2);
        CameraUniform {
            clip_from_world: clip_from_world.as_mat4().to_cols_array(),
            z_row: z_row.as_vec4().to_array(),
        }
    }
}

/// The camera uniform block (`struct Camera` in every shader), 80 bytes.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct CameraUniform {
    /// Column-major `clip_from_world`.
    pub clip_from_world: [f32; 16],
    /// Third row of `camera_from_world` (gives the camera z of a world point).
    pub z_row: [f32; 4],
}

#[cfg(test)]
mod tests {
    use glam::{DMat3, DVec3};
    use schema::{Intrinsics, Pose};

    use super::*;

    fn project(view: &CameraView, point_in_world: DVec3) -> (f64, f64, f64) {
        let camera_from_world = view.world_from_camera.world_from_camera().inverse();
        let clip = view.clip_from_camera() * camera_from_world * point_in_world.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let w = f64::from(view.intrinsics.width);
        let h = f64::from(view.intrinsics.height);
        ((ndc.x + 1.0) / 2.0 * w, (1.0 - ndc.y) / 2.0 * h, ndc.z)
    }

    #[test]
    fn projection_matches_the_pinhole_formula() {
        let intrinsics = Intrinsics {
            width: 960,
            height: 540,
            fx: 480.0,
            fy: 480.0,
            cx: 480.0,
            cy: 270.0,
        };
        let pose = Pose {
            rotation: DMat3::from_cols(DVec3::X, DVec3::new(0.0, 0.0, -1.0), DVec3::Y),
            translation: DVec3::new(1.0, 2.0, 3.0),
        };
        let view = CameraView::with_habitat_clip(intrinsics, pose);
        // Camera point (0.5, -0.25, 2): u = 480 * 0.25 + 480 = 600, v = 480 * -0.125 + 270 = 210.
        let world = pose.transform_point(DVec3::new(0.5, -0.25, 2.0));
        let (u, v, _) = project(&view, world);
        assert!(
            (u - 600.0).abs() < 1e-9 && (v - 210.0).abs() < 1e-9,
            "{u} {v}"
        );
        // Reverse z: near -> 1, far -> 0.
        let (_, _, z_near) = project(&view, pose.transform_point(DVec3::new(0.0, 0.0, 0.01)));
        let (_, _, z_far) = project(&view, pose.transform_point(DVec3::new(0.0, 0.0, 1000.0)));
        assert!(
            (z_near - 1.0).abs() < 1e-6 && z_far.abs() < 1e-6,
            "{z_near} {z_far}"
        );
        // The z row gives camera z.
        let u = view.uniform();
        let z = f64::from(u.z_row[0]) * world.x
            + f64::from(u.z_row[1]) * world.y
            + f64::from(u.z_row[2]) * world.z
            + f64::from(u.z_row[3]);
        assert!((z - 2.0).abs() < 1e-5, "{z}");
    }

    #[test]
    fn validate_rejects_bad_views() {
        let intrinsics = Intrinsics::from_hfov(64, 48, 90.0);
        let mut view = CameraView::with_habitat_clip(intrinsics, Pose::IDENTITY);
        assert!(view.validate().is_ok());
        view.near_meters = 0.0;
        assert!(view.validate().is_err());
        view.near_meters = 2000.0;
        assert!(view.validate().is_err());
    }
}
