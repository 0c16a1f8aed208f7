//! What the setup hands to the band rasteriser, and what it reads: the screen vertices, the
//! image being binned into, per job the bins of set-up triangles and fragments, and the rules
//! both set-ups and the rasteriser apply (edge functions, the plane of 1 / w). Shared by the
//! per-triangle setup (`setup.rs`), the lanes (`small.rs`) and the rasteriser.

#![expect(
    clippy::inline_always,
    reason = "the fragment push is part of the setup compiled into the AVX2 copy of `isa.rs`"
)]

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
///
/// Laid out as written (`repr(C)`): `isa::Isa::gather_screen` reads the fields by their
/// position in the 32 bytes.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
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

const _: () = {
    use std::mem::{offset_of, size_of};
    assert!(size_of::<ScreenVertex>() == 32);
    assert!(offset_of!(ScreenVertex, fx) == 12 && offset_of!(ScreenVertex, fy) == 16);
    assert!(offset_of!(ScreenVertex, inv_w) == 20 && offset_of!(ScreenVertex, sx) == 24);
    assert!(offset_of!(ScreenVertex, sy) == 28);
};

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
    /// Pushes the fragment of 1 / w `z` at pixel `(px, py)` (inside the image) into its band,
    /// unless it lies beyond the far plane.
    #[inline(always)]
    pub(crate) fn push_fragment(
        &mut self,
        px: usize,
        py: usize,
        z: f32,
        payload: u32,
        target: Target,
    ) {
        if z >= target.inv_far {
            self.fragments[py / BAND_ROWS].push(Fragment {
                pixel: ((py % BAND_ROWS) * target.width as usize + px) as u32,
                inv_w: z,
                payload,
            });
        }
    }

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

/// Edge function of edge a -> b: `(dx, dy, bias)` with the value at point p
/// `dx (p.y - a.y) - dy (p.x - a.x) + bias`, positive inside (corners with positive area), the
/// bias minus one when the edge is neither a top nor a left edge, so that `>= 0` is coverage.
#[inline(always)]
pub(crate) fn edge(ax: i32, ay: i32, bx: i32, by: i32) -> (i64, i64, i64) {
    let dx = i64::from(bx) - i64::from(ax);
    let dy = i64::from(by) - i64::from(ay);
    // Top-left rule in framebuffer coordinates (y down): a left edge goes up (dy < 0), a top edge
    // is horizontal going right.
    let top_left = dy < 0 || (dy == 0 && dx > 0);
    (dx, dy, if top_left { 0 } else { -1 })
}

/// The plane of 1 / w in pixel units from the unsnapped corners `exact`: its value at the centre
/// of pixel (px0, py0) and its steps per pixel in x and y.
#[inline(always)]
pub(crate) fn inv_w_plane(
    inv_w: [f32; 3],
    exact: [(f32, f32); 3],
    px0: i64,
    py0: i64,
) -> (f32, f32, f32) {
    // From the unsnapped corners, as attributes are interpolated on the GPU: snapping moves a
    // corner by up to 1/512 pixel, which at grazing angles would move the depth by far more than
    // the f32 precision of the GPU's interpolated depth.
    let (x0, y0) = (f64::from(exact[0].0), f64::from(exact[0].1));
    let (dx1, dy1) = (f64::from(exact[1].0) - x0, f64::from(exact[1].1) - y0);
    let (dx2, dy2) = (f64::from(exact[2].0) - x0, f64::from(exact[2].1) - y0);
    let (d1, d2) = (
        f64::from(inv_w[1]) - f64::from(inv_w[0]),
        f64::from(inv_w[2]) - f64::from(inv_w[0]),
    );
    let exact_area = dx1 * dy2 - dx2 * dy1;
    let (gx, gy) = if exact_area == 0.0 {
        (0.0, 0.0)
    } else {
        (
            (d1 * dy2 - d2 * dy1) / exact_area,
            (d2 * dx1 - d1 * dx2) / exact_area,
        )
    };
    let at_origin =
        f64::from(inv_w[0]) + gx * (px0 as f64 + 0.5 - x0) + gy * (py0 as f64 + 0.5 - y0);
    (at_origin as f32, gx as f32, gy as f32)
}
