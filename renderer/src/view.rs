//! The pinhole camera of one view, its clip-space projection and its frustum planes (shared by
//! the GPU renderer and the CPU rasteriser).

use glam::{DMat4, DVec3, DVec4};
use schema::{Intrinsics, Pose};

use crate::CpuMesh;
use crate::RenderError;
use crate::ptex::PtexScene;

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

    /// Checks that the view's image is `width x height` (a renderer's size) and that it can be
    /// rendered ([`CameraView::validate`]).
    ///
    /// # Errors
    /// [`RenderError::SizeMismatch`] or [`RenderError::InvalidView`].
    pub fn check_for(&self, width: u32, height: u32) -> Result<(), RenderError> {
        let k = &self.intrinsics;
        if (k.width, k.height) != (width, height) {
            return Err(RenderError::SizeMismatch {
                width: k.width,
                height: k.height,
                renderer_width: width,
                renderer_height: height,
            });
        }
        self.validate()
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

    /// The six frustum planes in world coordinates, `(n, d)` with inside `n . p + d >= 0`:
    /// near, far, and the planes through the image borders `u = 0`, `u = W`, `v = 0`, `v = H`.
    #[must_use]
    pub fn frustum_planes(&self) -> [(DVec3, f64); 6] {
        let k = &self.intrinsics;
        let (w, h) = (f64::from(k.width), f64::from(k.height));
        let camera_planes = [
            (DVec3::Z, -f64::from(self.near_meters)),
            (DVec3::NEG_Z, f64::from(self.far_meters)),
            (DVec3::new(k.fx, 0.0, k.cx), 0.0),
            (DVec3::new(-k.fx, 0.0, w - k.cx), 0.0),
            (DVec3::new(0.0, k.fy, k.cy), 0.0),
            (DVec3::new(0.0, -k.fy, h - k.cy), 0.0),
        ];
        let pose = &self.world_from_camera;
        camera_planes.map(|(a, b)| {
            // a . p_cam + b with p_cam = R^T (p_world - t).
            let n = pose.rotation * a;
            (n, b - n.dot(pose.translation))
        })
    }
}

/// Whether an axis-aligned box `[min, max]` (padded by `pad` for rounding) is entirely outside
/// one of the `planes` ([`CameraView::frustum_planes`]).
#[must_use]
pub fn box_outside(planes: &[(DVec3, f64); 6], min: glam::Vec3, max: glam::Vec3, pad: f64) -> bool {
    let centre = ((min + max) * 0.5).as_dvec3();
    let half = ((max - min) * 0.5).as_dvec3() + DVec3::splat(pad);
    planes
        .iter()
        .any(|(n, d)| n.dot(centre) + n.abs().dot(half) + d < 0.0)
}

/// Which images a frame produces. Depth and instance ids are always rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// Also render the RGB colour image.
    pub rgb: bool,
}

impl Outputs {
    /// Depth and instance ids only.
    pub const DEPTH_INSTANCE: Self = Self { rgb: false };
    /// RGB, depth and instance ids.
    pub const ALL: Self = Self { rgb: true };
}

/// Where the colour image comes from.
#[derive(Clone, Copy, Debug)]
pub enum ColorSource<'a> {
    /// Per-vertex colours of a mesh (`mesh.ply` of a scene without PTex textures, or a generated
    /// mesh), interpolated across triangles.
    VertexColors(&'a CpuMesh),
    /// PTex atlases on the `mesh.ply` quads, tone-mapped as habitat-sim does.
    Ptex(&'a PtexScene),
    /// No colour: only depth and instance ids can be rendered.
    None,
}
