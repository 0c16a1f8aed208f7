//! What the setup hands to the band rasteriser, and what it reads: the screen vertices, the
//! image being binned into, and per job the bins of set-up triangles and fragments. Shared by
//! the per-triangle setup (`setup.rs`), the lanes (`small.rs`) and the rasteriser.

use super::occlusion::DepthTiles;

/// Sub-pixel precision: 8 bits (1/256 pixel), as Mesa's llvmpipe/lavapipe snaps vertices.
pub(crate) const SUBPIXEL_BITS: u32 = 8;
/// Rows of pixels per band (the unit of parallel rasterisation).
pub(crate) const BAND_ROWS: usize = 16;

/// A vertex on screen: homogeneous pixel coordinates (`px w`, `py w`, `w` with `w` the camera
/// z) and, when usable directly (`w >= near`, inside the guard band), the snapped fixed-point
/// position, `1 / w` and the unsnapped pixel position (`hx / w`, `hy / w`), computed once per
/// vertex rather than once per triangle corner (a vertex is a corner of about six triangles:
/// nine divisions per triangle saved); otherwise `fx == i32::MIN`.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ScreenVertex {
    pub hx: f32,
    pub hy: f32,
    pub w: f32,
    pub fx: i32,
    pub fy: i32,
    pub inv_w: f32,
    pub sx: f32,
    pub sy: f32,
}

/// A set-up triangle: fixed-point corners with positive area, the pixel box of the pixel
/// centres it may cover, the plane of 1 / w (at the centre of the box's first pixel) and its
/// payload.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Triangle {
    pub x: [i32; 3],
    pub y: [i32; 3],
    /// First and last pixel column and row (inclusive) whose centres may be covered.
    pub px0: u16,
    pub px1: u16,
    pub py0: u16,
    pub py1: u16,
    /// 1 / w at the centre of pixel (px0, py0), and its steps per pixel in x and y.
    pub inv_w: f32,
    pub inv_w_dx: f32,
    pub inv_w_dy: f32,
    /// The triangle's drawing order in its mesh.
    pub payload: u32,
}

/// One covered pixel centre of a triangle whose pixel box is at most 2 x 2 pixels, resolved at
/// setup (most triangles of a finely tessellated mesh): the pixel's index in its band, the
/// fragment's 1 / w and the triangle's payload.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Fragment {
    pub pixel: u32,
    pub inv_w: f32,
    pub payload: u32,
}

/// Bins of one job: per band, the triangles overlapping it and the fragments of small
/// triangles in it. The depth test orders fragments by (1 / w, then the lower payload = the
/// earlier drawn), so the order within and between the lists does not matter.
#[derive(Clone, Debug, Default)]
pub(crate) struct JobBins {
    pub bands: Vec<Vec<Triangle>>,
    pub fragments: Vec<Vec<Fragment>>,
}

impl JobBins {
    pub(crate) fn clear(&mut self, num_bands: usize) {
        self.bands.resize_with(num_bands, Vec::new);
        self.fragments.resize_with(num_bands, Vec::new);
        for band in &mut self.bands {
            band.clear();
        }
        for band in &mut self.fragments {
            band.clear();
        }
    }
}

/// The image being binned into: its size, the far plane's 1 / w (fragments below it are
/// dropped) and, in the second phase of a frame, the first phase's depth tiles (triangles
/// certainly hidden behind them are left out: `occlusion.rs`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Target<'a> {
    pub width: u32,
    pub height: u32,
    pub inv_far: f32,
    pub occluders: Option<&'a DepthTiles>,
}
