//! Set-up of a meshlet's small triangles in lanes: the coverage of triangles whose pixel box is
//! at most 4 x 4 pixels (nine in ten of the triangles of a finely tessellated mesh), computed for
//! the meshlet's 32 triangles at once in arrays over the meshlet (structure of arrays, loops
//! without branches, so that the compiler runs several triangles per SIMD instruction), and
//! turned into fragments. The integer edge values, the plane of 1 / w and the fragments' 1 / w are
//! those of the per-triangle path (`push_triangle`, and `rasterize.rs` for boxes above 2 x 2),
//! operation for operation, so the frame is the same bit for bit (`docs/cpu-renderer.md`,
//! "Changes of 18 December, night").

#![expect(
    clippy::inline_always,
    reason = "the lanes are compiled into the AVX2 copy of `isa.rs` only where inlined"
)]
#![expect(
    clippy::needless_bitwise_bool,
    clippy::needless_range_loop,
    reason = "lanes: loops over the lane index of several arrays, without branches"
)]

use super::bins::{JobBins, SUBPIXEL_BITS, ScreenVertex, Target, edge, inv_w_plane};
use super::clusters::TRIANGLES_PER_MESHLET;
use super::isa::Isa;
use super::occlusion::DepthTiles;

/// Lanes: one per triangle of a meshlet.
const LANES: usize = TRIANGLES_PER_MESHLET;

/// Largest pixel box side handled in lanes.
const BOX_SIDE: usize = 4;

/// Spans of corners, on both axes, below which every edge value at the box's centres fits in
/// `i32` (as `is_small` of `rasterize.rs`): 32 pixels in 1/256 pixel.
const SPAN_LIMIT: i32 = 32 << SUBPIXEL_BITS;

/// The lanes `k < n` for which `lane(k)` holds, as bits (bit `k`), without a branch per lane:
/// what the loops over few of a meshlet's lanes visit instead of testing each (a test per lane
/// is a branch mispredicted in no pattern, `docs/cpu-renderer.md`, "Changes of 18 December,
/// late evening").
#[inline(always)]
fn lane_bits(n: usize, lane: impl Fn(usize) -> bool) -> u32 {
    let mut bits = 0;
    for k in 0..n.min(LANES) {
        bits |= u32::from(lane(k)) << k;
    }
    bits
}

/// Per corner and lane: the snapped fixed-point position, 1 / w and the unsnapped position.
#[derive(Clone, Copy)]
struct Corners {
    x: [[i32; LANES]; 3],
    y: [[i32; LANES]; 3],
    inv_w: [[f32; LANES]; 3],
    sx: [[f32; LANES]; 3],
    sy: [[f32; LANES]; 3],
}

/// A lane value as its 32 bits, so that corners are swapped by masks rather than selects.
trait LaneBits: Copy {
    fn to_bits(self) -> u32;
    fn from_bits(bits: u32) -> Self;
}

impl LaneBits for i32 {
    #[inline(always)]
    fn to_bits(self) -> u32 {
        self.cast_unsigned()
    }
    #[inline(always)]
    fn from_bits(bits: u32) -> Self {
        bits.cast_signed()
    }
}

impl LaneBits for f32 {
    #[inline(always)]
    fn to_bits(self) -> u32 {
        f32::to_bits(self)
    }
    #[inline(always)]
    fn from_bits(bits: u32) -> Self {
        f32::from_bits(bits)
    }
}

/// `out`: the corners of `v` with corners 1 and 2 swapped in the lanes where `flip` is all
/// ones (0 elsewhere), by exclusive-or masks: a select per lane (`if flip { .. }`) compiled to
/// a branch per lane and value, about a fifth of the setup's time (`docs/cpu-renderer.md`,
/// "Changes of 18 December, day").
#[inline(always)]
fn order<T: LaneBits>(out: &mut [[T; LANES]; 3], v: &[[T; LANES]; 3], flip: &[u32; LANES]) {
    out[0] = v[0];
    for k in 0..LANES {
        let (a, b) = (v[1][k].to_bits(), v[2][k].to_bits());
        let swap = (a ^ b) & flip[k];
        out[1][k] = T::from_bits(a ^ swap);
        out[2][k] = T::from_bits(b ^ swap);
    }
}

/// The arrays of one meshlet's triangles.
pub(crate) struct SmallTriangles {
    /// The corners as loaded.
    loaded: Corners,
    /// The corners with positive area: corners 1 and 2 swapped where the area is negative, as
    /// the per-triangle path does. Written by a pass of its own rather than swapped in place:
    /// rustc 1.95's AVX2 copy of an in-place swap of five such arrays left the fifth unswapped
    /// (`docs/cpu-renderer.md`, "Changes of 18 December, night").
    ordered: Corners,
    /// All three corners usable directly.
    usable: [bool; LANES],
    /// Pixel box (first column and row) and its size less one.
    px0: [i32; LANES],
    py0: [i32; LANES],
    /// Covered centres of the box, bit `4 r + c` for column `px0 + c`, row `py0 + r`.
    covered: [u32; LANES],
    /// Eligible for this path (see [`Self::general_lanes`]).
    small: [bool; LANES],
    /// The plane of 1 / w: at the centre of pixel (px0, py0), and its steps.
    plane: [[f32; LANES]; 3],
    px1: [i32; LANES],
    py1: [i32; LANES],
    /// The centres of the box, as bits of `covered` (none for a hidden lane).
    in_box: [u32; LANES],
}

impl Default for SmallTriangles {
    fn default() -> Self {
        let corners = Corners {
            x: [[0; LANES]; 3],
            y: [[0; LANES]; 3],
            inv_w: [[0.0; LANES]; 3],
            sx: [[0.0; LANES]; 3],
            sy: [[0.0; LANES]; 3],
        };
        Self {
            loaded: corners,
            ordered: corners,
            usable: [false; LANES],
            px0: [0; LANES],
            py0: [0; LANES],
            covered: [0; LANES],
            small: [false; LANES],
            plane: [[0.0; LANES]; 3],
            px1: [0; LANES],
            py1: [0; LANES],
            in_box: [0; LANES],
        }
    }
}

impl SmallTriangles {
    /// Loads the corners of up to [`LANES`] triangles, `triangles` (indices into the job's
    /// screen vertices `screen`, which start at vertex `base`): eight lanes of a corner at a
    /// time by [`Isa::gather_screen`] (AVX2), else one by one. Lanes past the triangles read
    /// vertex 0 and are not used.
    #[inline(always)]
    pub(crate) fn load(
        &mut self,
        triangles: &[[u32; 3]],
        screen: &[ScreenVertex],
        base: usize,
        isa: Isa,
    ) -> usize {
        let n = triangles.len().min(LANES);
        let mut index = [[0u32; LANES]; 3];
        for (k, t) in triangles[..n].iter().enumerate() {
            for (lane, &i) in index.iter_mut().zip(t) {
                lane[k] = (i as usize).wrapping_sub(base) as u32;
            }
        }
        let l = &mut self.loaded;
        for (j, lanes) in index.iter().enumerate() {
            for k0 in (0..n).step_by(8) {
                let group: &[u32; 8] = lanes[k0..k0 + 8].try_into().expect("8 lanes");
                if let Some([x, y, inv_w, sx, sy]) = isa.gather_screen(screen, group) {
                    for k in 0..8 {
                        l.x[j][k0 + k] = x[k].cast_signed();
                        l.y[j][k0 + k] = y[k].cast_signed();
                        l.inv_w[j][k0 + k] = f32::from_bits(inv_w[k]);
                        l.sx[j][k0 + k] = f32::from_bits(sx[k]);
                        l.sy[j][k0 + k] = f32::from_bits(sy[k]);
                    }
                    continue;
                }
                for k in k0..(k0 + 8).min(n) {
                    let v = screen[group[k - k0] as usize];
                    l.x[j][k] = v.fx;
                    l.y[j][k] = v.fy;
                    l.inv_w[j][k] = v.inv_w;
                    l.sx[j][k] = v.sx;
                    l.sy[j][k] = v.sy;
                }
            }
        }
        for k in 0..n {
            self.usable[k] =
                (l.x[0][k] != i32::MIN) & (l.x[1][k] != i32::MIN) & (l.x[2][k] != i32::MIN);
        }
        n
    }

    /// Sets up the first `n` loaded lanes: pixel box; in the second phase of a frame, the
    /// occlusion test of each box (a hidden lane gets an empty box); then, unless every lane
    /// is done already (hidden or empty, none for the per-triangle path), the coverage of the
    /// boxes' centres and the plane of 1 / w. Each pass is a loop over the lanes without
    /// branches (selects only), so that it vectorises.
    ///
    /// Testing the boxes before the coverage is what makes the second phase cheap: there most
    /// lanes are hidden, and a meshlet whose lanes all are skips the rest
    /// (`docs/cpu-renderer.md`, "Changes of 18 December, afternoon").
    #[inline(always)]
    pub(crate) fn set_up(&mut self, n: usize, target: Target) {
        self.boxes(target);
        if let Some(tiles) = target.occluders {
            self.drop_hidden(tiles);
            if (0..n).all(|k| self.small[k] & (self.in_box[k] == 0)) {
                self.covered = [0; LANES];
                return;
            }
        }
        self.coverage();
        self.plane();
    }

    /// Empties the box of every small lane that is certainly hidden behind the first phase's
    /// depth tiles ([`DepthTiles::hides_small`]; the bound is the corners' greatest 1 / w, as
    /// the per-triangle path's).
    #[inline(always)]
    fn drop_hidden(&mut self, tiles: &DepthTiles) {
        // Every lane is tested, without a branch on whether it has a box (an unpredictable
        // one), its rectangle clamped to at most 4 x 4 pixels: the answer counts for the small
        // lanes with a box only, whose rectangles the clamping leaves as they are.
        let o = &self.ordered;
        for k in 0..LANES {
            let nearest = o.inv_w[0][k].max(o.inv_w[1][k]).max(o.inv_w[2][k]);
            let (px0, py0) = (self.px0[k], self.py0[k]);
            let side = BOX_SIDE as i32 - 1;
            let rect = [
                px0,
                self.px1[k].clamp(px0, px0 + side),
                py0,
                self.py1[k].clamp(py0, py0 + side),
            ];
            let hidden = self.small[k] & tiles.hides_small(rect.map(|v| v as usize), nearest);
            self.in_box[k] = if hidden { 0 } else { self.in_box[k] };
        }
    }

    /// Area sign (corners 1 and 2 swapped where negative, as the per-triangle path does),
    /// pixel box and eligibility.
    #[inline(always)]
    fn boxes(&mut self, target: Target) {
        let (width, height) = (target.width as i32, target.height as i32);
        let one = 1i32 << SUBPIXEL_BITS;
        let half = one / 2;
        let l = &self.loaded;
        let mut flip = [0u32; LANES];
        for k in 0..LANES {
            let (x0, x1, x2) = (l.x[0][k], l.x[1][k], l.x[2][k]);
            let (y0, y1, y2) = (l.y[0][k], l.y[1][k], l.y[2][k]);
            let (lo_x, hi_x) = (x0.min(x1).min(x2), x0.max(x1).max(x2));
            let (lo_y, hi_y) = (y0.min(y1).min(y2), y0.max(y1).max(y2));
            let (span_x, span_y) = (hi_x.wrapping_sub(lo_x), hi_y.wrapping_sub(lo_y));
            let span_ok =
                (span_x < SPAN_LIMIT) & (span_y < SPAN_LIMIT) & (span_x >= 0) & (span_y >= 0);
            // Exact in i32 when the spans are below the limit (products below 2^26).
            let area = (x1.wrapping_sub(x0))
                .wrapping_mul(y2.wrapping_sub(y0))
                .wrapping_sub((x2.wrapping_sub(x0)).wrapping_mul(y1.wrapping_sub(y0)));
            // Pixel centres (i + 1/2) * 256 inside [lo, hi] (floor division by 256), clipped.
            let px0 = (lo_x.wrapping_sub(half).wrapping_add(one - 1) >> SUBPIXEL_BITS).max(0);
            let px1 = (hi_x.wrapping_sub(half) >> SUBPIXEL_BITS).min(width - 1);
            let py0 = (lo_y.wrapping_sub(half).wrapping_add(one - 1) >> SUBPIXEL_BITS).max(0);
            let py1 = (hi_y.wrapping_sub(half) >> SUBPIXEL_BITS).min(height - 1);
            let (columns, rows) = (px1.wrapping_sub(px0), py1.wrapping_sub(py0));
            let fits = (columns < BOX_SIDE as i32) & (rows < BOX_SIDE as i32);
            let empty = (area == 0) | (columns < 0) | (rows < 0);
            self.small[k] = self.usable[k] & span_ok & (fits | empty);
            // The box's centres as a mask (bit 4 r + c), none for an empty box or zero area.
            let column_bits = (2u32 << columns.clamp(0, 3)) - 1;
            let row_bits = (1u32 << (4 * (rows.clamp(0, 3) + 1))) - 1;
            let in_box = (column_bits * 0x1111) & row_bits;
            self.in_box[k] = if empty { 0 } else { in_box };
            self.px0[k] = px0;
            self.py0[k] = py0;
            self.px1[k] = px1;
            self.py1[k] = py1;
            flip[k] = 0u32.wrapping_sub(u32::from(area < 0));
        }
        let o = &mut self.ordered;
        order(&mut o.x, &l.x, &flip);
        order(&mut o.y, &l.y, &flip);
        order(&mut o.inv_w, &l.inv_w, &flip);
        order(&mut o.sx, &l.sx, &flip);
        order(&mut o.sy, &l.sy, &flip);
    }

    /// The covered centres of each lane's box: the edge functions of `setup::edge`, in i32 (exact
    /// for spans below the limit), stepped over the 4 x 4 centres from the box's first one.
    #[inline(always)]
    fn coverage(&mut self) {
        let one = 1i32 << SUBPIXEL_BITS;
        let half = one / 2;
        let mut e = [[0i32; LANES]; 3];
        let mut step_x = [[0i32; LANES]; 3];
        let mut step_y = [[0i32; LANES]; 3];
        for i in 0..3 {
            let (a, b) = (i, (i + 1) % 3);
            for k in 0..LANES {
                let o = &self.ordered;
                let (xa, ya) = (o.x[a][k], o.y[a][k]);
                // In i64 (no overflow whatever the lane), narrowed: exact for small lanes.
                let (dx, dy, bias) = edge(xa, ya, o.x[b][k], o.y[b][k]);
                let (dx, dy, bias) = (dx as i32, dy as i32, bias as i32);
                let cx = self.px0[k].wrapping_mul(one).wrapping_add(half);
                let cy = self.py0[k].wrapping_mul(one).wrapping_add(half);
                e[i][k] = dx
                    .wrapping_mul(cy.wrapping_sub(ya))
                    .wrapping_sub(dy.wrapping_mul(cx.wrapping_sub(xa)))
                    .wrapping_add(bias);
                step_x[i][k] = 0i32.wrapping_sub(dy.wrapping_mul(one));
                step_y[i][k] = dx.wrapping_mul(one);
            }
        }
        // Bits of the centres outside some edge (sign bit of the OR of the three values).
        let mut outside = [0u32; LANES];
        for r in 0..BOX_SIDE {
            let mut col = e;
            for c in 0..BOX_SIDE {
                let bit = 4 * r + c;
                for k in 0..LANES {
                    let v = col[0][k] | col[1][k] | col[2][k];
                    outside[k] |= ((v as u32) >> 31) << bit;
                    for i in 0..3 {
                        col[i][k] = col[i][k].wrapping_add(step_x[i][k]);
                    }
                }
            }
            for i in 0..3 {
                for k in 0..LANES {
                    e[i][k] = e[i][k].wrapping_add(step_y[i][k]);
                }
            }
        }
        for k in 0..LANES {
            self.covered[k] = !outside[k] & self.in_box[k];
        }
    }

    /// The plane of 1 / w through the unsnapped corners (`setup::inv_w_plane`, from the corners
    /// in the per-triangle path's order, so the same bits), per lane.
    #[inline(always)]
    fn plane(&mut self) {
        for k in 0..LANES {
            let o = &self.ordered;
            let pick = |v: &[[f32; LANES]; 3]| [v[0][k], v[1][k], v[2][k]];
            let (inv_w, sx, sy) = (pick(&o.inv_w), pick(&o.sx), pick(&o.sy));
            let exact = [(sx[0], sy[0]), (sx[1], sy[1]), (sx[2], sy[2])];
            let (px0, py0) = (i64::from(self.px0[k]), i64::from(self.py0[k]));
            let (at_origin, gx, gy) = inv_w_plane(inv_w, exact, px0, py0);
            self.plane[0][k] = at_origin;
            self.plane[1][k] = gx;
            self.plane[2][k] = gy;
        }
    }

    /// The lanes among the first `n` left to the per-triangle path, as bits: a corner unusable
    /// directly (behind the near plane or beyond the guard band), a corner span of 32 pixels
    /// or more, or a box above 4 x 4. The others are set up here (their fragments pushed, or
    /// none: zero area, no centre covered). As bits ([`lane_bits`]) so that the setup visits
    /// only those.
    #[inline(always)]
    pub(crate) fn general_lanes(&self, n: usize) -> u32 {
        lane_bits(n, |k| !self.small[k])
    }

    /// Pushes the fragments of the small lanes among the first `n` (`payload(k)` the drawing
    /// order of lane `k`); those hidden in the second phase have none left ([`Self::set_up`]).
    #[inline(always)]
    pub(crate) fn push(
        &self,
        n: usize,
        payload: impl Fn(usize) -> u32,
        bins: &mut JobBins,
        target: Target,
    ) {
        // The lanes with fragments as bits ([`lane_bits`]), so that the loop visits only those.
        let mut lanes = lane_bits(n, |k| self.small[k] & (self.covered[k] != 0));
        while lanes != 0 {
            let k = lanes.trailing_zeros() as usize;
            lanes &= lanes - 1;
            let mut covered = self.covered[k];
            let (px0, py0) = (self.px0[k], self.py0[k]);
            let [at_origin, gx, gy] = [self.plane[0][k], self.plane[1][k], self.plane[2][k]];
            let payload = payload(k);
            while covered != 0 {
                let bit = covered.trailing_zeros() as i32;
                covered &= covered - 1;
                let (c, r) = (bit % 4, bit / 4);
                // As the band rasteriser: the row's value first, then the step along the row.
                let row_inv_w = at_origin + gy * r as f32;
                let z = row_inv_w + gx * c as f32;
                bins.push_fragment((px0 + c) as usize, (py0 + r) as usize, z, payload, target);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::bins::BAND_ROWS;
    use crate::raster::isa::Isa;
    use crate::raster::occlusion::{DepthTiles, fill_band};
    use crate::raster::setup::push_triangle;

    const WIDTH: u32 = 61;
    const HEIGHT: u32 = 45;

    /// Triangles of every kind the lanes meet, from a fixed xorshift sequence: tiny and up to
    /// 40 pixels wide, both orientations, on and beyond the image borders, degenerate ones
    /// (repeated or collinear corners), corners on exact pixel centres and edges.
    fn triangles(seed: u64, n: usize, sizes: &[f32]) -> Vec<[ScreenVertex; 3]> {
        let mut next = crate::raster::tests::xorshift(seed);
        (0..n)
            .map(|t| {
                let size = sizes[t % sizes.len()];
                let (bx, by) = (
                    (next() % 800) as f32 / 10.0 - 10.0,
                    (next() % 600) as f32 / 10.0 - 8.0,
                );
                let mut corner = |_| {
                    let on_grid = next().is_multiple_of(4);
                    let mut offset = || {
                        let v = (next() % 10_000) as f32 / 10_000.0 * size;
                        if on_grid { v.round() + 0.5 } else { v }
                    };
                    let (sx, sy) = (bx + offset(), by + offset());
                    let w = 0.5 + (next() % 1000) as f32 / 100.0;
                    ScreenVertex {
                        hx: sx * w,
                        hy: sy * w,
                        w,
                        fx: (sx * 256.0).round() as i32,
                        fy: (sy * 256.0).round() as i32,
                        inv_w: 1.0 / w,
                        sx,
                        sy,
                    }
                };
                let mut c: [ScreenVertex; 3] = std::array::from_fn(&mut corner);
                match t % 23 {
                    0 => c[2] = c[0],
                    1 => {
                        // Collinear: the midpoint of the other two.
                        c[2].fx = (c[0].fx + c[1].fx) / 2;
                        c[2].fy = (c[0].fy + c[1].fy) / 2;
                    }
                    _ => {}
                }
                c
            })
            .collect()
    }

    /// Triangle `t` with corners `c` through the per-triangle path.
    fn per_triangle(bins: &mut JobBins, c: &[ScreenVertex; 3], t: usize, target: Target) {
        push_triangle(
            bins,
            c.map(|v| v.fx),
            c.map(|v| v.fy),
            c.map(|v| v.inv_w),
            c.map(|v| (v.sx, v.sy)),
            t as u32,
            target,
        );
    }

    /// The band buffers (1 / w bits and winners) after rasterising `bins` over a first phase
    /// that left 1 / w `first(i)` at pixel `i`: what a frame keeps, and with occluders made from
    /// `first` the same whichever certainly hidden triangles a path leaves out.
    fn raster(bins: &JobBins, first: impl Fn(usize) -> f32) -> Vec<(u32, u32)> {
        crate::raster::tests::rasterize_image(bins, WIDTH as usize, HEIGHT as usize, first)
    }

    /// Depth tiles filled from the pixels' 1 / w `depth(i)` (`i` the pixel index).
    fn occluding(depth: impl Fn(usize) -> f32) -> DepthTiles {
        let num_bands = (HEIGHT as usize).div_ceil(BAND_ROWS);
        let mut occluding = DepthTiles::default();
        let tiles = occluding.reset(WIDTH as usize, num_bands, BAND_ROWS);
        let depth: Vec<f32> = (0..WIDTH as usize * HEIGHT as usize).map(depth).collect();
        let band_len = BAND_ROWS * WIDTH as usize;
        let tiles_per_band = tiles.len() / num_bands;
        for (band, pixels) in tiles.chunks_mut(tiles_per_band).zip(depth.chunks(band_len)) {
            fill_band(band, pixels, WIDTH as usize);
        }
        occluding
    }

    #[test]
    fn lanes_give_the_fragments_of_the_per_triangle_path_in_both_instruction_sets() {
        // The reference is the per-triangle path (`push_triangle`, with the band rasteriser
        // for boxes above 2 x 2); the lanes must give the same band buffers bit for bit, with
        // and without occluding depth tiles (over the first phase's pixels they were made
        // from: the two paths leave out different sets of hidden triangles), in the baseline
        // and the detected instruction set (the same on a CPU without AVX2).
        let num_bands = (HEIGHT as usize).div_ceil(BAND_ROWS);
        // Mostly empty pixels (tiles that hide little), then near tiles over the image but for
        // a window of empty ones (most lanes hidden, and with small triangles only, whole
        // meshlets: the lanes' early exit).
        let sparse_depth = |i: usize| {
            if i.is_multiple_of(7) {
                0.0
            } else {
                0.05 + (i % 13) as f32 * 0.04
            }
        };
        let sparse = occluding(sparse_depth);
        let window = |i: usize| {
            let (x, y) = (i % WIDTH as usize, i / WIDTH as usize);
            (20..30).contains(&x) && (10..22).contains(&y)
        };
        let dense_depth = |i: usize| if window(i) { 0.0 } else { 0.9 };
        let dense = occluding(dense_depth);
        let no_depth = |_: usize| 0.0;
        let all_sizes = [0.8, 2.0, 4.5, 12.0, 40.0];
        let small_sizes = [0.8, 2.0];
        let (mut done, mut general) = (0, 0);
        // Meshlets of small lanes only (in phases with occluders), with and without fragments.
        let (mut meshlets_without_fragments, mut meshlets_with_fragments) = (0, 0);
        let depths: [&dyn Fn(usize) -> f32; 3] = [&no_depth, &sparse_depth, &dense_depth];
        for (occluders, first_phase, sizes) in [
            (None, depths[0], &all_sizes[..]),
            (Some(&sparse), depths[1], &all_sizes),
            (Some(&dense), depths[2], &all_sizes),
            (Some(&dense), depths[2], &small_sizes),
        ] {
            let target = Target {
                width: WIDTH,
                height: HEIGHT,
                inv_far: 0.01,
                occluders,
            };
            for (seed, isa) in [
                (1u64, Isa::BASELINE),
                (1, Isa::detect()),
                (7, Isa::detect()),
            ] {
                let all = triangles(0x9e37_79b9_7f4a_7c15 ^ seed, 40 * LANES + 5, sizes);
                let mut want = JobBins::default();
                let mut got = JobBins::default();
                want.clear(num_bands);
                got.clear(num_bands);
                for (t, c) in all.iter().enumerate() {
                    per_triangle(&mut want, c, t, target);
                }
                // Reused from meshlet to meshlet, as in the setup.
                let mut lanes = SmallTriangles::default();
                for (chunk, corners) in all.chunks(LANES).enumerate() {
                    // The corners as a job's screen vertices (after seven others) and the
                    // triangles as indices into the mesh, whose job starts at vertex 100.
                    let screen: Vec<ScreenVertex> = std::iter::repeat_n(ScreenVertex::default(), 7)
                        .chain(corners.iter().flatten().copied())
                        .collect();
                    let indices: Vec<[u32; 3]> = (0..corners.len() as u32)
                        .map(|k| [0, 1, 2].map(|j| 107 + 3 * k + j))
                        .collect();
                    struct SetUp<'a> {
                        lanes: &'a mut SmallTriangles,
                        indices: &'a [[u32; 3]],
                        screen: &'a [ScreenVertex],
                        target: Target<'a>,
                        isa: Isa,
                    }
                    impl crate::raster::isa::Work for SetUp<'_> {
                        type Output = usize;
                        #[inline(always)]
                        fn run(self) -> usize {
                            let n = self.lanes.load(self.indices, self.screen, 100, self.isa);
                            self.lanes.set_up(n, self.target);
                            n
                        }
                    }
                    let n = isa.run(SetUp {
                        lanes: &mut lanes,
                        indices: &indices,
                        screen: &screen,
                        target,
                        isa,
                    });
                    assert_eq!(n, corners.len());
                    let first = chunk * LANES;
                    let before: usize = got.fragments.iter().map(Vec::len).sum();
                    lanes.push(n, |k| (first + k) as u32, &mut got, target);
                    let pushed = got.fragments.iter().map(Vec::len).sum::<usize>() - before;
                    let general_bits = lanes.general_lanes(n);
                    let all_done = general_bits == 0;
                    if occluders.is_some() && all_done {
                        if pushed == 0 {
                            meshlets_without_fragments += 1;
                        } else {
                            meshlets_with_fragments += 1;
                        }
                    }
                    for (k, c) in corners.iter().enumerate() {
                        if general_bits & (1 << k) == 0 {
                            done += 1;
                            continue;
                        }
                        general += 1;
                        per_triangle(&mut got, c, first + k, target);
                    }
                }
                let (want, got) = (raster(&want, first_phase), raster(&got, first_phase));
                // Pixels won over the first phase (2,404 down to 6 for the dense tiles and
                // small triangles only, whose window is mostly missed).
                let hit = want.iter().filter(|p| p.0 != 0 && p.1 != u32::MAX).count();
                assert!(hit > 5, "{hit} pixels hit");
                assert!(
                    want == got,
                    "seed {seed}, {isa:?}, occluders {}",
                    occluders.is_some()
                );
            }
        }
        assert!(
            done > 2 * general && general > 100,
            "{done} lanes done, {general} general"
        );
        assert!(
            meshlets_without_fragments > 5 && meshlets_with_fragments > 5,
            "{meshlets_without_fragments} meshlets hidden or empty, {meshlets_with_fragments} with fragments"
        );
    }
}
