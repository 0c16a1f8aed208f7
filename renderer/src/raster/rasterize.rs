//! Rasterisation of the binned triangles of one band: edge functions in fixed point with the
//! top-left rule at pixel centres and a depth test that keeps, per pixel, the fragment with the
//! greatest 1 / w (the order of reverse-z depth) and of those the earliest drawn (the lowest
//! payload, which is the triangle's drawing order): what the GPU's strict "greater" test keeps
//! when it draws in that order, whatever order the CPU visits the fragments in. When one pass
//! renders two meshes made of the same triangles ([`Twins`]), each pixel also keeps the
//! earliest drawn of the nearest fragments in the second mesh's order.

use std::ops::{Add, AddAssign, BitOr, Mul, Sub};

use super::bins::{BAND_ROWS, JobBins, SUBPIXEL_BITS, Triangle, edge};

/// The buffers of one band that the depth test writes: per pixel 1 / w and the payload of the
/// nearest fragment, and for twin meshes the colour winner.
pub(crate) trait Pixels {
    /// Depth-tests fragment `(z, payload)` at pixel `i` and keeps it when it wins.
    fn test(&mut self, i: usize, z: f32, payload: u32);
}

/// One mesh: 1 / w and the payload of the winner.
pub(crate) struct Single<'a> {
    pub inv_w: &'a mut [f32],
    pub ids: &'a mut [u32],
}

impl Pixels for Single<'_> {
    #[inline]
    fn test(&mut self, i: usize, z: f32, payload: u32) {
        let old = self.inv_w[i];
        if z > old || (z == old && payload < self.ids[i]) {
            self.inv_w[i] = z;
            self.ids[i] = payload;
        }
    }
}

/// Twin meshes (the same triangles in two drawing orders; fragments carry the first mesh's
/// order): the nearest 1 / w, and of the fragments at that 1 / w the earliest in each order.
/// The colour winner is kept as its first-mesh index (`colors`), whose corners and colour
/// source are what shading reads; `second_order[t]` is the drawing order in the second mesh of
/// the first mesh's triangle `t`, looked up only on ties of 1 / w (rare: coplanar surfaces).
pub(crate) struct Twins<'a> {
    pub inv_w: &'a mut [f32],
    pub ids: &'a mut [u32],
    pub colors: &'a mut [u32],
    pub second_order: &'a [u32],
}

impl Pixels for Twins<'_> {
    #[inline]
    fn test(&mut self, i: usize, z: f32, payload: u32) {
        let old = self.inv_w[i];
        if z > old {
            self.inv_w[i] = z;
            self.ids[i] = payload;
            self.colors[i] = payload;
        } else if z == old {
            // Both orders break the tie independently: the two meshes' own passes would.
            self.ids[i] = self.ids[i].min(payload);
            let order = |t: u32| {
                self.second_order
                    .get(t as usize)
                    .copied()
                    .unwrap_or(u32::MAX)
            };
            if order(payload) < order(self.colors[i]) {
                self.colors[i] = payload;
            }
        }
    }
}

/// Where a band is: its index, its first image row, its size (`width`-pixel rows, `rows` of
/// them) and the far plane's 1 / w (fragments below it are dropped).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BandArea {
    pub band: usize,
    pub first_row: usize,
    pub width: usize,
    pub rows: usize,
    pub inv_far: f32,
}

/// Rasterises the binned triangles and fragments of `bins` into one band.
pub(crate) fn rasterize_band<P: Pixels>(bins: &[JobBins], area: BandArea, pixels: &mut P) {
    let BandArea {
        band,
        first_row,
        width,
        rows,
        inv_far,
    } = area;
    debug_assert!(rows <= BAND_ROWS);
    for job in bins {
        if let Some(fragments) = job.fragments.get(band) {
            for f in fragments {
                pixels.test(f.pixel as usize, f.inv_w, f.payload);
            }
        }
        let Some(triangles) = job.bands.get(band) else {
            continue;
        };
        for t in triangles {
            if is_small(t) {
                draw::<i32, P>(t, first_row, rows, width, inv_far, pixels);
            } else {
                draw::<i64, P>(t, first_row, rows, width, inv_far, pixels);
            }
        }
    }
}

/// The integer type of the edge functions: `i64` in general, `i32` for small triangles
/// ([`is_small`]).
trait EdgeInt:
    Copy
    + From<i32>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + BitOr<Output = Self>
    + AddAssign
    + Ord
{
    /// From the `i64` of [`edge`], whose values fit (checked by [`is_small`] for `i32`).
    fn narrow(v: i64) -> Self;
}

impl EdgeInt for i32 {
    #[inline]
    fn narrow(v: i64) -> Self {
        v as i32
    }
}

impl EdgeInt for i64 {
    #[inline]
    fn narrow(v: i64) -> Self {
        v
    }
}

#[inline]
fn draw<T: EdgeInt, P: Pixels>(
    t: &Triangle,
    first_row: usize,
    rows: usize,
    width: usize,
    inv_far: f32,
    pixels: &mut P,
) {
    let row_lo = usize::from(t.py0).max(first_row);
    let row_hi = usize::from(t.py1).min(first_row + rows - 1);
    if row_lo > row_hi {
        return;
    }
    let (px0, px1) = (usize::from(t.px0), usize::from(t.px1));
    let one = 1i32 << SUBPIXEL_BITS;
    let half = one / 2;
    // Pixel centres in fixed point (at most 16384 * 256, within i32).
    let cx = T::from(px0 as i32 * one + half);
    let cy = T::from(row_lo as i32 * one + half);
    let one = T::from(one);
    let zero = T::from(0);
    let mut e = [zero; 3];
    let mut step_x = [zero; 3];
    let mut step_y = [zero; 3];
    for i in 0..3 {
        let (a, b) = (i, (i + 1) % 3);
        let (dx, dy, bias) = edge(t.x[a], t.y[a], t.x[b], t.y[b]);
        let (dx, dy, bias) = (T::narrow(dx), T::narrow(dy), T::narrow(bias));
        e[i] = dx * (cy - T::from(t.y[a])) - dy * (cx - T::from(t.x[a])) + bias;
        step_x[i] = zero - dy * one;
        step_y[i] = dx * one;
    }
    for row in row_lo..=row_hi {
        let offset = (row - first_row) * width;
        let (mut e0, mut e1, mut e2) = (e[0], e[1], e[2]);
        let row_inv_w = t.inv_w + t.inv_w_dy * (row - usize::from(t.py0)) as f32;
        for px in px0..=px1 {
            if (e0 | e1 | e2) >= zero {
                // Evaluated afresh per pixel (no accumulated rounding along wide rows).
                let z = row_inv_w + t.inv_w_dx * (px - px0) as f32;
                if z >= inv_far {
                    pixels.test(offset + px, z, t.payload);
                }
            }
            e0 += step_x[0];
            e1 += step_x[1];
            e2 += step_x[2];
        }
        for i in 0..3 {
            e[i] += step_y[i];
        }
    }
}

/// Corners within 32 pixels of each other on both axes: every edge function value at the
/// centres of the pixel box fits in 28 bits, so `i32` arithmetic is exact.
#[inline]
fn is_small(t: &Triangle) -> bool {
    const LIMIT: i32 = 32 << SUBPIXEL_BITS;
    let span = |v: [i32; 3]| v[0].max(v[1]).max(v[2]) - v[0].min(v[1]).min(v[2]);
    span(t.x) < LIMIT && span(t.y) < LIMIT
}
