//! Occlusion culling between two rasterisation phases, exact by construction of the depth test.
//!
//! Phase 1 rasterises the meshlets (runs of 32 triangles) that held a winning pixel in the
//! previous frame (all of them on a first frame); each band then records, per tile of
//! [`TILE`] x [`TILE`] pixels, the least 1 / w of its pixels (0 when a pixel is still empty). Phase 2 rasterises the other meshlets in the frustum unless a meshlet is certainly
//! hidden: every fragment it could make has a 1 / w below the tile minimum of every tile its
//! screen rectangle touches, so it loses the depth test at every pixel whatever the phase-1
//! triangles there (the final 1 / w of a pixel is never below its phase-1 value). Since the
//! depth test keeps the greatest 1 / w and of those the earliest drawn whatever the order of the
//! fragments, splitting the meshlets into two phases and leaving out hidden ones gives the frame
//! bit for bit.
//!
//! The bound on a meshlet's fragments: the camera z of its (padded) bounding box, least at a
//! corner since z is affine, gives the greatest 1 / w of any point of its triangles. A fragment's
//! 1 / w comes from the plane through the unsnapped corners evaluated at a pixel centre inside
//! the snapped triangle, so it can exceed the corners' values by the plane's slope times the
//! snapping offset (at most sqrt(2) / 512 pixel), plus f32 rounding. Both are covered by the
//! relative margin [`MARGIN`]: for a plane at distance `c` from the camera centre the slope is at
//! most `1 / (f c)` per pixel (`f` the focal length in pixels), so the margin fails only for a
//! triangle whose plane passes within `0.0028 / (f MARGIN (1 / w))` of the camera centre: 4 mm
//! at f = 480 px for a surface 10 m away, a plane seen within 0.02 degrees of edge-on
//! (`docs/cpu-renderer.md`, "Occlusion culling").

#![expect(
    clippy::inline_always,
    reason = "the occlusion test of each triangle is part of the setup compiled into the AVX2 copy of `isa.rs`"
)]

use glam::{DMat4, Vec3};

/// Side of a depth tile, pixels (a divisor of the band's rows). Tiles of 4 x 4 rather than 16
/// x 16 leave out a fifth more triangles in phase 2 and three quarters of its fragments, since
/// fewer tiles straddle a silhouette (`docs/cpu-renderer.md`, "Changes of 18 December, day").
pub(crate) const TILE: usize = 4;

/// Tiles per row of an image `width` pixels wide (the last one may be narrower).
fn tiles_per_row(width: usize) -> usize {
    width.div_ceil(TILE)
}

/// Relative margin on a meshlet's greatest 1 / w before it is compared with the tiles.
const MARGIN: f64 = 1.0 / 64.0;

/// A bound on fragments' 1 / w with the margin added, as the tiles are compared with.
#[inline(always)]
fn with_margin(inv_w: f32) -> f32 {
    inv_w * (1.0 + MARGIN as f32)
}

/// Slack, pixels, on the pixel centres a meshlet's rectangle reaches: the snapping moves a
/// vertex by at most 1/512 pixel, and the f32 transform of the setup differs from this test's
/// f64 one by far less than the rest (about 1e-4 pixel at 1000 pixels).
const CENTRE_SLACK: f64 = 1.0 / 64.0;

/// Padding of the meshlet boxes, metres, for the f32 rounding of the vertex transform.
const PADDING: f64 = 1e-3;

/// Per row of tiles (band after band), per tile: the least 1 / w of the tile's pixels after
/// phase 1.
#[derive(Clone, Debug, Default)]
pub(crate) struct DepthTiles {
    tiles_per_row: usize,
    min_inv_w: Vec<f32>,
}

impl DepthTiles {
    /// Sizes the tiles for an image `width` pixels wide in `num_bands` bands of `band_rows`
    /// rows (a multiple of [`TILE`]); returns the buffer to fill, one value per tile, band
    /// after band, each band's the same length (see [`fill_band`]).
    pub(crate) fn reset(&mut self, width: usize, num_bands: usize, band_rows: usize) -> &mut [f32] {
        debug_assert_eq!(band_rows % TILE, 0, "bands of whole tile rows");
        self.tiles_per_row = tiles_per_row(width);
        self.min_inv_w.clear();
        self.min_inv_w.resize(
            self.tiles_per_row * band_rows.div_ceil(TILE) * num_bands,
            0.0,
        );
        &mut self.min_inv_w
    }

    /// Whether fragments of at most `inv_w` (before the margin) in the pixel rectangle `rect`
    /// (first and last column and row, inside the image) are hidden behind every tile it
    /// touches: `inv_w (1 + MARGIN)` below each tile's least 1 / w.
    #[inline(always)]
    pub(crate) fn hides(&self, rect: [usize; 4], inv_w: f32) -> bool {
        self.below(rect, with_margin(inv_w))
    }

    /// Whether `bound`, a bound on fragments' 1 / w with no margin left to add (see
    /// [`plane_bound`]), is below the least 1 / w of every tile the pixel rectangle `rect`
    /// touches.
    #[inline(always)]
    pub(crate) fn below(&self, [x0, x1, y0, y1]: [usize; 4], bound: f32) -> bool {
        let (t0, t1) = (x0 / TILE, x1 / TILE);
        (y0 / TILE..=y1 / TILE).all(|row| {
            self.min_inv_w
                .get(row * self.tiles_per_row..)
                .and_then(|row| row.get(t0..=t1))
                .is_some_and(|row| row.iter().all(|&min| bound < min))
        })
    }

    /// [`Self::hides`] for a rectangle of at most [`TILE`] columns and rows (so on at most 2 x 2
    /// tiles; the small triangles of `small.rs`): the same answer from four reads and no loop,
    /// a tile outside the buffer hiding nothing.
    #[inline(always)]
    pub(crate) fn hides_small(&self, rect: [usize; 4], inv_w: f32) -> bool {
        self.below_small(rect, with_margin(inv_w))
    }

    /// [`Self::below`] for a rectangle of at most [`TILE`] columns and rows, as
    /// [`Self::hides_small`].
    #[inline(always)]
    pub(crate) fn below_small(&self, [x0, x1, y0, y1]: [usize; 4], bound: f32) -> bool {
        debug_assert!(x1 - x0 < TILE && y1 - y0 < TILE, "at most 2 x 2 tiles");
        let below = |x: usize, y: usize| {
            self.min_inv_w
                .get(y / TILE * self.tiles_per_row + x / TILE)
                .is_some_and(|&min| bound < min)
        };
        below(x0, y0) & below(x1, y0) & below(x0, y1) & below(x1, y1)
    }
}

/// How far, pixels on each axis, a pixel centre inside a snapped triangle can be from the
/// triangle through its unsnapped corners: the snapping moves a vertex by at most 1/512 pixel
/// from the f32 position it rounds, and that position (`(c_x / w) W/2 + W/2`) differs from the
/// unsnapped one (`((c_x + w) W/2) / w`) by f32 rounding, at most `2^-24 (6 |x| + 2 W/2)` pixels
/// for a coordinate `x` within the guard band: under 0.0083 pixel for images up to
/// [`super::MAX_IMAGE_SIDE`]. So 1/64, with room to spare for the f32 rounding of the plane's
/// steps it multiplies (`docs/cpu-renderer.md`, "Occlusion culling").
const SNAP_REACH: f64 = 1.0 / 64.0;

/// A bound on the 1 / w of every fragment of a set-up triangle, from what its fragments are
/// computed from: `nearest`, the corners' greatest 1 / w, and the f32 plane `[at, dx, dy]`
/// (1 / w at the centre of the box's first pixel and its steps per pixel), over the pixel box
/// `rect` (first and last column and row). `None` for a plane that is not finite.
///
/// A fragment lies at a centre `p` inside the snapped triangle. The same barycentric weights on
/// the unsnapped corners give a point `q` of the unsnapped triangle within [`SNAP_REACH`] of
/// `p` on each axis, where the plane (through the unsnapped corners) is at most `nearest`, so
/// at `p` it is at most `nearest + (|dx| + |dy|) SNAP_REACH`. The plane is also at most its
/// greatest value over the box's corners. The f32 evaluation of a fragment (`at + dy r`, then
/// `+ dx c`, from f32 values rounded from f64) adds at most `2^-21 (|at| + |dx| C + |dy| R)`;
/// the bound adds `2^-20` times that plus `nearest`, and is rounded up to f32 (the f64
/// arithmetic here is exact to far below that). Unlike the meshlets' relative [`MARGIN`],
/// which has to cover planes of any slope, this adds about a millionth for a triangle seen
/// face-on (`docs/cpu-renderer.md`, "Changes of 18 December, late evening").
#[inline(always)]
pub(crate) fn plane_bound(
    nearest: f32,
    [at, dx, dy]: [f32; 3],
    [x0, x1, y0, y1]: [usize; 4],
) -> Option<f32> {
    let (nearest, at, dx, dy) = (
        f64::from(nearest),
        f64::from(at),
        f64::from(dx),
        f64::from(dy),
    );
    // The box's last centre, counted from its first (`C` and `R` above).
    let (columns, rows) = ((x1 - x0) as f64, (y1 - y0) as f64);
    let slope = dx.abs() + dy.abs();
    let from_corners = nearest + slope * SNAP_REACH;
    let over_box = at + dx.max(0.0) * columns + dy.max(0.0) * rows;
    let rounding =
        (at.abs() + dx.abs() * columns + dy.abs() * rows + nearest) / f64::from(1u32 << 20);
    let bound = from_corners.min(over_box) + rounding;
    let bound = bound + bound.abs() / f64::from(1u32 << 22);
    bound.is_finite().then_some(bound as f32)
}

/// Fills one band's tiles from its pixels `inv_w` (whole rows of `width`): the least 1 / w over
/// the pixels of each (0 where one is empty); tile rows below the image's last row hide
/// nothing (0).
pub(crate) fn fill_band(tiles: &mut [f32], inv_w: &[f32], width: usize) {
    tiles.fill(0.0);
    let mut pixel_rows = inv_w.chunks(TILE * width);
    for tile_row in tiles.chunks_mut(tiles_per_row(width)) {
        let Some(rows) = pixel_rows.next() else {
            break;
        };
        tile_row.fill(f32::INFINITY);
        for row in rows.chunks_exact(width) {
            for (tile, pixels) in tile_row.iter_mut().zip(row.chunks(TILE)) {
                *tile = pixels.iter().fold(*tile, |m, &v| m.min(v));
            }
        }
    }
}

/// The camera transform of the occlusion test: the f64 `clip_from_world` and the image size.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Occlusion<'a> {
    pub clip_from_world: DMat4,
    pub width: u32,
    pub height: u32,
    pub near: f64,
    pub tiles: &'a DepthTiles,
}

impl Occlusion<'_> {
    /// Whether the meshlet with bounding box `min`, `max` is certainly hidden by the phase-1
    /// depth (see the module's text); `false` when any corner is nearer than the near plane.
    ///
    /// The eight corners go through the transform as arrays over the corners, without
    /// branches, so that the AVX2 copy (the selection of `mod.rs` runs in [`super::isa::Isa::run`])
    /// transforms and divides four corners per instruction; the matrix's columns are multiplied
    /// by the box's two values on each axis once, and summed per corner in glam's order
    /// (`((x_axis x + y_axis y) + z_axis z) + w_axis`), so the same values as `DMat4 * DVec4`.
    #[inline(always)]
    pub(crate) fn hidden(&self, min: Vec3, max: Vec3) -> bool {
        let (min, max) = (min.as_dvec3() - PADDING, max.as_dvec3() + PADDING);
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let m = &self.clip_from_world;
        let by_x = [m.x_axis * min.x, m.x_axis * max.x];
        let by_y = [m.y_axis * min.y, m.y_axis * max.y];
        let by_z = [m.z_axis * min.z, m.z_axis * max.z];
        let (mut cx, mut cy, mut cw) = ([0f64; 8], [0f64; 8], [0f64; 8]);
        for corner in 0..8 {
            let c = ((by_x[corner & 1] + by_y[(corner >> 1) & 1]) + by_z[corner >> 2]) + m.w_axis;
            (cx[corner], cy[corner], cw[corner]) = (c.x, c.y, c.w);
        }
        let (mut sx, mut sy) = ([0f64; 8], [0f64; 8]);
        let mut behind = false;
        for k in 0..8 {
            behind |= cw[k] < self.near;
            // Framebuffer pixels, as the vertex transform (setup.rs).
            sx[k] = (cx[k] + cw[k]) * 0.5 * w / cw[k];
            sy[k] = (cw[k] - cy[k]) * 0.5 * h / cw[k];
        }
        if behind {
            return false;
        }
        let least = |v: &[f64; 8]| v.iter().fold(f64::INFINITY, |m, &v| m.min(v));
        let greatest = |v: &[f64; 8]| v.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v));
        let least_w = least(&cw);
        let (x_lo, x_hi, y_lo, y_hi) = (least(&sx), greatest(&sx), least(&sy), greatest(&sy));
        // The pixels whose centres (i + 1/2) the box's rectangle reaches, widened by
        // [`CENTRE_SLACK`] for the snapping and the f32 transform of the vertices; none (a
        // meshlet between pixel centres, or outside the image) leaves no fragment to test.
        let first = |lo: f64| (lo - CENTRE_SLACK - 0.5).ceil().max(0.0);
        let last = |hi: f64, size: f64| (hi + CENTRE_SLACK - 0.5).floor().min(size - 1.0);
        let (x0, x1) = (first(x_lo), last(x_hi, w));
        let (y0, y1) = (first(y_lo), last(y_hi, h));
        if [x0, x1, y0, y1].iter().any(|v| v.is_nan()) {
            return false;
        }
        if x0 > x1 || y0 > y1 {
            return true;
        }
        let rect = [x0 as usize, x1 as usize, y0 as usize, y1 as usize];
        // Rounded up to f32 (f32 division of the rounded-down w would be too low).
        let greatest_inv_w = (1.0 / least_w) * (1.0 + f64::from(f32::EPSILON));
        self.tiles.hides(rect, greatest_inv_w as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::isa::Isa;

    /// The occlusion test of a camera at the origin looking down +z (OpenCV axes; the matrix
    /// as `CameraView` builds it), 96 x 64 pixels, f = 48, principal point (48, 32), against
    /// `tiles`.
    fn camera_at_origin(tiles: &DepthTiles) -> Occlusion<'_> {
        let k = schema::Intrinsics {
            width: 96,
            height: 64,
            fx: 48.0,
            fy: 48.0,
            cx: 48.0,
            cy: 32.0,
        };
        let view = crate::CameraView::with_habitat_clip(k, schema::Pose::IDENTITY);
        Occlusion {
            clip_from_world: view.clip_from_camera(),
            width: 96,
            height: 64,
            near: f64::from(view.near_meters),
            tiles,
        }
    }

    #[test]
    fn a_box_is_hidden_only_behind_nearer_tiles_beyond_the_margin() {
        // `camera_at_origin`: a box 2 to 2.1 m away around the optical axis, 0.2 m wide,
        // projects to about 46 x 46 pixels at the centre of the 96 x 64 image (f = 48). Its
        // nearest point is 2 m (minus the 1 mm padding), so its fragments' 1 / w is at most
        // 1 / 1.999: hidden behind tiles at 1.9 m, not behind tiles at 2.05 m (it is in front of
        // them), nor at 1.99 m (within the margin of 1/64 on 1 / w).
        let (min, max) = (Vec3::new(-0.1, -0.1, 2.0), Vec3::new(0.1, 0.1, 2.1));
        let occlusion = |tiles: &DepthTiles| -> bool { camera_at_origin(tiles).hidden(min, max) };
        let hidden_behind = |z: f32| {
            let mut tiles = DepthTiles::default();
            tiles.reset(96, 4, 16).fill(1.0 / z);
            occlusion(&tiles)
        };
        assert!(hidden_behind(1.9));
        assert!(!hidden_behind(2.05));
        assert!(!hidden_behind(1.99));
        // One empty tile under the box's rectangle (pixels 25 to 71, rows 9 to 55) keeps it.
        let mut tiles = DepthTiles::default();
        let values = tiles.reset(96, 4, 16);
        values.fill(1.0 / 1.5);
        values[8 * 24 + 12] = 0.0; // rows 32 to 35, columns 48 to 51
        assert!(!occlusion(&tiles));
        // Reaching nearer than the near plane: never hidden.
        assert!(!camera_at_origin(&tiles).hidden(Vec3::new(-0.1, -0.1, 0.0), max));
    }

    #[test]
    fn the_corners_in_lanes_answer_as_the_per_corner_transform() {
        // The reference transforms each corner by `DMat4 * DVec4` and keeps the rectangle's
        // bounds and the least w as it goes (the test as it was written before the lanes);
        // boxes from a fixed xorshift sequence, in front of and reaching behind the camera,
        // against tiles of varied depth with some empty, in both instruction sets.
        fn reference(o: &Occlusion<'_>, min: Vec3, max: Vec3) -> bool {
            let (min, max) = (min.as_dvec3() - PADDING, max.as_dvec3() + PADDING);
            let (w, h) = (f64::from(o.width), f64::from(o.height));
            let (mut least_w, mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for corner in 0..8 {
                let pick = |bit: usize, lo: f64, hi: f64| if corner & bit == 0 { lo } else { hi };
                let p = glam::DVec4::new(
                    pick(1, min.x, max.x),
                    pick(2, min.y, max.y),
                    pick(4, min.z, max.z),
                    1.0,
                );
                let c = o.clip_from_world * p;
                if c.w < o.near {
                    return false;
                }
                least_w = least_w.min(c.w);
                let (sx, sy) = ((c.x + c.w) * 0.5 * w / c.w, (c.w - c.y) * 0.5 * h / c.w);
                (x_lo, x_hi) = (x_lo.min(sx), x_hi.max(sx));
                (y_lo, y_hi) = (y_lo.min(sy), y_hi.max(sy));
            }
            let first = |lo: f64| (lo - CENTRE_SLACK - 0.5).ceil().max(0.0);
            let last = |hi: f64, size: f64| (hi + CENTRE_SLACK - 0.5).floor().min(size - 1.0);
            let (x0, x1, y0, y1) = (first(x_lo), last(x_hi, w), first(y_lo), last(y_hi, h));
            if x0 > x1 || y0 > y1 {
                return true;
            }
            let greatest_inv_w = (1.0 / least_w) * (1.0 + f64::from(f32::EPSILON));
            let rect = [x0 as usize, x1 as usize, y0 as usize, y1 as usize];
            o.tiles.hides(rect, greatest_inv_w as f32)
        }
        let mut tiles = DepthTiles::default();
        for (i, tile) in tiles.reset(96, 4, 16).iter_mut().enumerate() {
            *tile = if i % 11 == 0 {
                0.0
            } else {
                1.0 / (1.0 + (i % 7) as f32 * 0.5)
            };
        }
        let occlusion = camera_at_origin(&tiles);
        let mut bits = crate::raster::tests::xorshift(0x6a09_e667_f3bc_c909_u64);
        let mut next = || (bits() >> 40) as f32 / (1u64 << 24) as f32 - 0.5;
        let mut answers = [0usize; 2];
        for _ in 0..4000 {
            let centre = Vec3::new(next() * 4.0, next() * 3.0, 2.5 + next() * 5.0);
            let half = Vec3::new(next(), next(), next()).abs() * [0.05, 0.3, 1.0][answers[0] % 3];
            let (min, max) = (centre - half, centre + half);
            let want = reference(&occlusion, min, max);
            for isa in [Isa::BASELINE, Isa::detect()] {
                struct Hidden<'a>(&'a Occlusion<'a>, Vec3, Vec3);
                impl crate::raster::isa::Work for Hidden<'_> {
                    type Output = bool;
                    #[inline(always)]
                    fn run(self) -> bool {
                        self.0.hidden(self.1, self.2)
                    }
                }
                let got = isa.run(Hidden(&occlusion, min, max));
                assert_eq!(got, want, "{isa:?}, box {min} to {max}");
            }
            answers[usize::from(want)] += 1;
        }
        assert!(answers[0] > 500 && answers[1] > 500, "{answers:?}");
    }

    #[test]
    fn tiles_keep_the_least_value_and_zero_for_empty_pixels() {
        // Two bands of 8 rows, 6 columns: per band two rows of two tiles (columns 0 to 3 and 4
        // to 5), values by hand.
        let width = 6;
        let band_len = 8 * width;
        let mut tiles = DepthTiles::default();
        let buffer = tiles.reset(width, 2, 8);
        assert_eq!(buffer.len(), 8);
        let mut band = vec![0.5f32; band_len];
        band[3] = 0.25; // row 0, column 3: tile 0
        band[width + 5] = 0.75; // row 1, column 5: tile 1 (not its least)
        band[5 * width + 4] = 0.125; // row 5, column 4: tile 3
        fill_band(&mut buffer[..4], &band, width);
        band.fill(0.5);
        band[band_len - 1] = 0.0; // row 15, column 5: the last tile, empty
        fill_band(&mut buffer[4..], &band, width);
        assert_eq!(buffer, &[0.25, 0.5, 0.5, 0.125, 0.5, 0.5, 0.5, 0.0]);
        // Hidden: below every touched tile by more than the margin.
        let below = 0.25 / (1.0 + MARGIN as f32) * 0.999;
        assert!(tiles.hides([0, 3, 0, 3], below));
        assert!(!tiles.hides([0, 3, 0, 3], 0.25), "a tie is not hidden");
        assert!(
            !tiles.hides([0, 3, 0, 3], 0.25 / (1.0 + MARGIN as f32) * 1.001),
            "within the margin is not hidden"
        );
        assert!(
            !tiles.hides([0, 5, 0, 15], below),
            "an empty pixel hides nothing"
        );
        assert!(tiles.hides([4, 5, 0, 3], 0.4));
        assert!(!tiles.hides([4, 5, 0, 7], 0.4), "tile 3 is farther");
        assert!(tiles.hides([0, 3, 8, 15], 0.4));
        assert!(
            !tiles.hides([0, 3, 8, 16], 0.4),
            "rows past the image hide nothing"
        );
        // A band of 6 rows (the last of a 14-row image): its second tile row has two.
        let mut tiles = DepthTiles::default();
        let buffer = tiles.reset(width, 1, 8);
        let mut band = vec![0.5f32; 6 * width];
        band[5 * width] = 0.375;
        fill_band(buffer, &band, width);
        assert_eq!(buffer, &[0.5, 0.5, 0.375, 0.5]);
    }

    #[test]
    fn a_box_is_tested_on_the_pixel_centres_it_reaches() {
        // `camera_at_origin` (f = 48, principal point (48, 32), 96 x 64): a point
        // (x, y, 2) lands at u = 24 x + 48, v = 24 y + 32. Thin boxes at 2 to 2.001 m, by hand:
        // x, y in [0.01875, 0.0375] spans u in [48.45, 48.9] and v in [32.45, 32.9] (the 1 mm
        // padding adds 0.024 px a side), so the only centre it reaches is pixel (48, 32)'s
        // (48.5, 32.5), in tile column 12 of tile row 8 (tile 8 * 24 + 12); x, y in [0.025,
        // 0.035] (u in [48.58, 48.86] padded) reaches no centre at all.
        let hidden = |tiles: &DepthTiles, lo: f32, hi: f32| {
            camera_at_origin(tiles).hidden(Vec3::new(lo, lo, 2.0), Vec3::new(hi, hi, 2.001))
        };
        // Every tile empty but the one under the centre, which is nearer (1.5 m): hidden. A
        // rectangle padded by whole pixels would touch the empty neighbours and keep it.
        let mut tiles = DepthTiles::default();
        tiles.reset(96, 4, 16)[8 * 24 + 12] = 1.0 / 1.5;
        assert!(hidden(&tiles, 0.01875, 0.0375));
        // The same tile empty too: kept.
        let mut empty = DepthTiles::default();
        empty.reset(96, 4, 16);
        assert!(!hidden(&empty, 0.01875, 0.0375));
        // Between pixel centres: no fragment to draw whatever the tiles hold.
        assert!(hidden(&empty, 0.025, 0.035));
    }

    #[test]
    fn the_small_test_answers_as_the_general_one() {
        // Every rectangle of at most 4 x 4 pixels of a 10 x 24 image (3 x 6 tiles; rows past
        // the image included), against tiles of distinct values with an empty one, at values
        // around each tile's (below, within and beyond the margin).
        let width = 10;
        let mut tiles = DepthTiles::default();
        let buffer = tiles.reset(width, 2, 8);
        assert_eq!(buffer.len(), 12);
        for (i, tile) in buffer.iter_mut().enumerate() {
            *tile = if i == 7 { 0.0 } else { 0.1 + 0.05 * i as f32 };
        }
        let values: Vec<f32> = buffer
            .iter()
            .flat_map(|&t| [t / (1.0 + MARGIN as f32) * 0.999, t, t * 0.995, t * 1.01])
            .collect();
        let mut compared = [0usize; 2];
        for (x0, y0) in (0..width).flat_map(|x| (0..18).map(move |y| (x, y))) {
            for (x1, y1) in
                (x0..(x0 + 4).min(width)).flat_map(|x| (y0..y0 + 4).map(move |y| (x, y)))
            {
                for &v in &values {
                    let rect = [x0, x1, y0, y1];
                    let hidden = tiles.hides(rect, v);
                    assert_eq!(tiles.hides_small(rect, v), hidden, "{rect:?} at {v}");
                    compared[usize::from(hidden)] += 1;
                }
            }
        }
        assert!(compared[0] > 1000 && compared[1] > 1000, "{compared:?}");
    }
}
