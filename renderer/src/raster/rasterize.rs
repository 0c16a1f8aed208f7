//! Rasterisation of the binned triangles of one band: edge functions in fixed point with the
//! top-left rule at pixel centres, a strict "greater" test on 1 / w (the order of reverse-z
//! depth), the first triangle drawn winning ties, as on the GPU.

use super::setup::{BAND_ROWS, JobBins, SUBPIXEL_BITS, Triangle};

/// Rasterises into one band: `inv_w` and `ids` hold the band's rows (`width` pixels each) from
/// image row `first_row`. Pixels keep the payload of the nearest triangle; `inv_w` its 1 / w.
pub(crate) fn rasterize_band(
    bins: &[JobBins],
    band: usize,
    first_row: usize,
    width: usize,
    inv_far: f32,
    inv_w: &mut [f32],
    ids: &mut [u32],
) {
    let rows = inv_w.len() / width;
    debug_assert!(rows <= BAND_ROWS);
    for job in bins {
        let Some(triangles) = job.bands.get(band) else {
            continue;
        };
        for t in triangles {
            if is_small(t) {
                draw_small(t, first_row, rows, width, inv_far, inv_w, ids);
            } else {
                draw(t, first_row, rows, width, inv_far, inv_w, ids);
            }
        }
    }
}

/// Edge function of edge a -> b at fixed-point point p; positive inside (corners with positive
/// area), minus one when the edge is neither a top nor a left edge, so that `>= 0` is coverage.
#[inline]
fn edge(ax: i32, ay: i32, bx: i32, by: i32) -> (i64, i64, i64) {
    let dx = i64::from(bx) - i64::from(ax);
    let dy = i64::from(by) - i64::from(ay);
    // Top-left rule in framebuffer coordinates (y down): a left edge goes up (dy < 0), a top edge
    // is horizontal going right.
    let top_left = dy < 0 || (dy == 0 && dx > 0);
    (dx, dy, if top_left { 0 } else { -1 })
}

#[inline]
fn draw(
    t: &Triangle,
    first_row: usize,
    rows: usize,
    width: usize,
    inv_far: f32,
    inv_w: &mut [f32],
    ids: &mut [u32],
) {
    let row_lo = usize::from(t.py0).max(first_row);
    let row_hi = usize::from(t.py1).min(first_row + rows - 1);
    if row_lo > row_hi {
        return;
    }
    let (px0, px1) = (usize::from(t.px0), usize::from(t.px1));
    let one = 1i64 << SUBPIXEL_BITS;
    let half = one / 2;
    let cx = px0 as i64 * one + half;
    let cy = row_lo as i64 * one + half;
    let mut e = [0i64; 3];
    let mut step_x = [0i64; 3];
    let mut step_y = [0i64; 3];
    for i in 0..3 {
        let (a, b) = (i, (i + 1) % 3);
        let (dx, dy, bias) = edge(t.x[a], t.y[a], t.x[b], t.y[b]);
        e[i] = dx * (cy - i64::from(t.y[a])) - dy * (cx - i64::from(t.x[a])) + bias;
        step_x[i] = -dy * one;
        step_y[i] = dx * one;
    }
    for row in row_lo..=row_hi {
        let offset = (row - first_row) * width;
        let (mut e0, mut e1, mut e2) = (e[0], e[1], e[2]);
        let row_inv_w = t.inv_w + t.inv_w_dy * (row - usize::from(t.py0)) as f32;
        for px in px0..=px1 {
            // Evaluated afresh per pixel (no accumulated rounding along wide rows).
            let z = row_inv_w + t.inv_w_dx * (px - px0) as f32;
            if (e0 | e1 | e2) >= 0 && z >= inv_far {
                let i = offset + px;
                if z > inv_w[i] {
                    inv_w[i] = z;
                    ids[i] = t.payload;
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

/// [`draw`] in `i32` for small triangles ([`is_small`]).
#[inline]
fn draw_small(
    t: &Triangle,
    first_row: usize,
    rows: usize,
    width: usize,
    inv_far: f32,
    inv_w: &mut [f32],
    ids: &mut [u32],
) {
    let row_lo = usize::from(t.py0).max(first_row);
    let row_hi = usize::from(t.py1).min(first_row + rows - 1);
    if row_lo > row_hi {
        return;
    }
    let (px0, px1) = (usize::from(t.px0), usize::from(t.px1));
    let one = 1i32 << SUBPIXEL_BITS;
    let half = one / 2;
    let cx = px0 as i32 * one + half;
    let cy = row_lo as i32 * one + half;
    let mut e = [0i32; 3];
    let mut step_x = [0i32; 3];
    let mut step_y = [0i32; 3];
    for i in 0..3 {
        let (a, b) = (i, (i + 1) % 3);
        let (dx, dy) = (t.x[b] - t.x[a], t.y[b] - t.y[a]);
        let bias = if dy < 0 || (dy == 0 && dx > 0) { 0 } else { -1 };
        e[i] = dx * (cy - t.y[a]) - dy * (cx - t.x[a]) + bias;
        step_x[i] = -dy * one;
        step_y[i] = dx * one;
    }
    for row in row_lo..=row_hi {
        let offset = (row - first_row) * width;
        let (mut e0, mut e1, mut e2) = (e[0], e[1], e[2]);
        let row_inv_w = t.inv_w + t.inv_w_dy * (row - usize::from(t.py0)) as f32;
        for px in px0..=px1 {
            if (e0 | e1 | e2) >= 0 {
                let z = row_inv_w + t.inv_w_dx * (px - px0) as f32;
                let i = offset + px;
                if z >= inv_far && z > inv_w[i] {
                    inv_w[i] = z;
                    ids[i] = t.payload;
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
