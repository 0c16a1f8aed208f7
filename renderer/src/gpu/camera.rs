//! The pinhole camera of one view and its clip-space projection.

use glam::{DMat4, DVec4};
use schema::{Intrinsics, Pose};

use super::RenderError;

/// One view to render: pinhole intrinsics, camera-to-world pose and clip distances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    /// Intrinsics (continuous pixel coordinates); width and height are the image size.
    pub intrinsics: Intrinsics,
    /// Camera-to-world transform, Replica world (z up), OpenCV camera axes.
    pub world_from_camera: Pose,
    /// Near clip distance along the optical axis, metres (habitat: 0.01).
    pub near_meters: f32,
    /// Far clip distance along the optical axis, metres (habitat: 1000).
    pub far_meters: f32,
}

impl CameraView {
    /// habitat-sim's default clip distances, 0.01 m and 1000 m.
    #[must_use]
    pub fn with_habitat_clip(intrinsics: Intrinsics, world_from_camera: Pose) -> Self {
        Self {
            intrinsics,
            world_from_camera,
            near_meters: 0.01,
            far_meters: 1000.0,
        }
    }

    /// The matrix from OpenCV camera coordinates to wgpu clip space, with reverse z
    /// (near -> 1, far -> 0) and `w = z`:
    /// `x_clip = (2 fx / W) x + (2 cx / W - 1) z`, `y_clip = -(2 fy / H) y + (1 - 2 cy / H) z`,
    /// so that NDC maps back to `u = fx x / z + cx`, `v = fy y / z + cy` in framebuffer pixels.
    #[must_use]
    pub fn clip_from_camera(&self) -> DMat4 {
        let k = &self.intrinsics;
        let w = f64::from(k.width);
        let h = f64::from(k.height);
        let near = f64::from(self.near_meters);
        let far = f64::from(self.far_meters);
        let a = -near / (far - near);
        let b = near * far / (far - near);
        // Columns: the coefficients of x, y, z and 1.
        DMat4::from_cols(
            DVec4::new(2.0 * k.fx / w, 0.0, 0.0, 0.0),
            DVec4::new(0.0, -2.0 * k.fy / h, 0.0, 0.0),
            DVec4::new(2.0 * k.cx / w - 1.0, 1.0 - 2.0 * k.cy / h, a, 1.0),
            DVec4::new(0.0, 0.0, b, 0.0),
        )
    }

    /// Checks that the view can be rendered.
    ///
    /// # Errors
    /// [`RenderError::InvalidView`] for non-positive focal lengths or near plane, `far <= near`,
    /// non-finite values or a pose whose rotation is not a rotation.
    pub fn validate(&self) -> Result<(), RenderError> {
        let k = &self.intrinsics;
        let problem = if !(k.fx > 0.0 && k.fy > 0.0 && k.fx.is_finite() && k.fy.is_finite()) {
            Some(format!(
                "focal lengths must be > 0, got fx {} fy {}",
                k.fx, k.fy
            ))
        } else if !(k.cx.is_finite() && k.cy.is_finite()) {
            Some(format!(
                "principal point must be finite, got {} {}",
                k.cx, k.cy
            ))
        } else if !(self.near_meters > 0.0
            && self.far_meters > self.near_meters
            && self.far_meters.is_finite())
        {
            Some(format!(
                "need 0 < near < far, got near {} far {}",
                self.near_meters, self.far_meters
            ))
        } else if !self.world_from_camera.world_from_camera().is_finite() {
            Some("pose has non-finite values".to_owned())
        } else if (self.world_from_camera.rotation.determinant() - 1.0).abs() > 1e-3 {
            Some(format!(
                "pose rotation has determinant {}, expected 1",
                self.world_from_camera.rotation.determinant()
            ))
        } else {
            None
        };
        match problem {
            Some(problem) => Err(RenderError::InvalidView { problem }),
            None => Ok(()),
        }
    }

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
