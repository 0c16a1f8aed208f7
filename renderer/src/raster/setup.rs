//! Per frame: vertices to screen space, triangle setup (fixed-point edges, top-left rule, the
//! plane of 1 / z), clipping at the near plane and the guard band, and binning into bands.

#![expect(
    clippy::inline_always,
    reason = "the triangle setup is compiled into the AVX2 copy of `isa.rs` only where inlined"
)]

use glam::{Mat4, Vec3};

use super::bins::{
    BAND_ROWS, JobBins, SUBPIXEL_BITS, ScreenVertex, Target, Triangle, edge, inv_w_plane,
};
use super::clusters::{ClusterMesh, TRIANGLES_PER_MESHLET};
use super::isa::{Isa, Work};
use super::occlusion::plane_bound;
use super::small::SmallTriangles;

const SUBPIXEL: f32 = (1 << SUBPIXEL_BITS) as f32;
const HALF_PIXEL: i64 = 1 << (SUBPIXEL_BITS - 1);

/// Guard band, pixels beyond each image border: triangles reaching further are clipped first.
const GUARD_PIXELS: f32 = 4096.0;

/// Rounds a framebuffer coordinate (pixels) to 1/256 pixel, to nearest (ties to even), without a
/// libm call: adding and subtracting 1.5 * 2^52 rounds an f64 to an integer.
#[inline(always)]
fn snap(pixels: f32) -> i32 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    ((f64::from(pixels) * f64::from(SUBPIXEL) + MAGIC) - MAGIC) as i32
}

/// The per-frame camera transform, as the vertex shader computes it (f32 `clip_from_world`),
/// with the viewport transform to framebuffer pixels.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Projection {
    pub clip_from_world: Mat4,
    pub width: f32,
    pub height: f32,
    pub near: f32,
    pub inv_far: f32,
}

/// Vertices transformed together by [`Projection::vertices`].
const VERTEX_LANES: usize = 8;

impl Projection {
    /// One vertex as the vertex shader and the viewport transform give it: the reference the
    /// lanes of [`Self::vertices`] are tested against.
    #[cfg(test)]
    fn vertex(&self, p: Vec3) -> ScreenVertex {
        let c = self.clip_from_world * p.extend(1.0);
        let w = c.w;
        // Framebuffer pixels: x = (ndc_x + 1) W / 2, y = (1 - ndc_y) H / 2 (wgpu's y flip).
        let hx = (c.x + w) * (0.5 * self.width);
        let hy = (w - c.y) * (0.5 * self.height);
        let mut v = ScreenVertex {
            hx,
            hy,
            w,
            fx: i32::MIN,
            ..ScreenVertex::default()
        };
        if w >= self.near {
            let ndc_x = c.x / w;
            let ndc_y = c.y / w;
            let sx = ndc_x * (0.5 * self.width) + 0.5 * self.width;
            let sy = -ndc_y * (0.5 * self.height) + 0.5 * self.height;
            if sx > -GUARD_PIXELS
                && sx < self.width + GUARD_PIXELS
                && sy > -GUARD_PIXELS
                && sy < self.height + GUARD_PIXELS
            {
                v.fx = snap(sx);
                v.fy = snap(sy);
                v.inv_w = 1.0 / w;
                v.sx = hx / w;
                v.sy = hy / w;
            }
        }
        v
    }

    /// Every position on screen, into `out` (the same length): the vertex shader's f32
    /// `clip_from_world`, framebuffer pixels (x = (ndc_x + 1) W / 2, y = (1 - ndc_y) H / 2,
    /// wgpu's y flip), snapped to 1/256 pixel, with 1 / w and the unsnapped position for
    /// vertices in front of the near plane and inside the guard band (`fx == i32::MIN`
    /// otherwise). [`VERTEX_LANES`] at a time in arrays over the lanes, whose loops have no
    /// branches, so that the AVX2 copy runs the products, the five divisions and the snapping
    /// on 8 vertices per instruction (one vertex at a time, the transform was about an eighth
    /// of a PTex frame, a long chain of dependent operations per vertex; in lanes the setup
    /// takes about 6 % less: `docs/cpu-renderer.md`, "Changes of 18 December, afternoon"). The
    /// operations are glam's `Mat4 * Vec4` (`((x_axis x + y_axis y) + z_axis z) + w_axis`) in
    /// its order, so the bits of the per-vertex formula (`vertex`, the tests' reference). A
    /// last run shorter than the lanes goes through them padded with its last position.
    #[inline(always)]
    pub(crate) fn vertices(&self, positions: &[Vec3], out: &mut [ScreenVertex]) {
        let (chunks, rest) = positions.as_chunks::<VERTEX_LANES>();
        let (outs, rest_out) = out.as_chunks_mut::<VERTEX_LANES>();
        for (p, o) in chunks.iter().zip(outs) {
            self.vertex_lanes(p, o);
        }
        if let Some(&last) = rest.last() {
            let padded = std::array::from_fn(|k| rest.get(k).copied().unwrap_or(last));
            let mut lanes = [ScreenVertex::default(); VERTEX_LANES];
            self.vertex_lanes(&padded, &mut lanes);
            for (o, v) in rest_out.iter_mut().zip(lanes) {
                *o = v;
            }
        }
    }

    #[inline(always)]
    #[expect(
        clippy::needless_bitwise_bool,
        reason = "lanes: a select per lane, no branch"
    )]
    fn vertex_lanes(&self, p: &[Vec3; VERTEX_LANES], out: &mut [ScreenVertex; VERTEX_LANES]) {
        let m = &self.clip_from_world;
        let (half_w, half_h) = (0.5 * self.width, 0.5 * self.height);
        let mut v = [[0f32; VERTEX_LANES]; 6];
        let mut fx = [0i32; VERTEX_LANES];
        let mut fy = [0i32; VERTEX_LANES];
        for k in 0..VERTEX_LANES {
            let (x, y, z) = (p[k].x, p[k].y, p[k].z);
            let cx = ((m.x_axis.x * x + m.y_axis.x * y) + m.z_axis.x * z) + m.w_axis.x;
            let cy = ((m.x_axis.y * x + m.y_axis.y * y) + m.z_axis.y * z) + m.w_axis.y;
            let w = ((m.x_axis.w * x + m.y_axis.w * y) + m.z_axis.w * z) + m.w_axis.w;
            let hx = (cx + w) * half_w;
            let hy = (w - cy) * half_h;
            let sx = (cx / w) * half_w + half_w;
            let sy = -(cy / w) * half_h + half_h;
            let inside = (w >= self.near)
                & (sx > -GUARD_PIXELS)
                & (sx < self.width + GUARD_PIXELS)
                & (sy > -GUARD_PIXELS)
                & (sy < self.height + GUARD_PIXELS);
            let (snapped_x, snapped_y) = (snap(sx), snap(sy));
            let (inv_w, ex, ey) = (1.0 / w, hx / w, hy / w);
            fx[k] = if inside { snapped_x } else { i32::MIN };
            fy[k] = if inside { snapped_y } else { 0 };
            v[0][k] = hx;
            v[1][k] = hy;
            v[2][k] = w;
            v[3][k] = if inside { inv_w } else { 0.0 };
            v[4][k] = if inside { ex } else { 0.0 };
            v[5][k] = if inside { ey } else { 0.0 };
        }
        for (k, o) in out.iter_mut().enumerate() {
            *o = ScreenVertex {
                hx: v[0][k],
                hy: v[1][k],
                w: v[2][k],
                fx: fx[k],
                fy: fy[k],
                inv_w: v[3][k],
                sx: v[4][k],
                sy: v[5][k],
            };
        }
    }
}

/// Sets up the triangle with snapped corners `(x, y)` and `1 / w` values, clipped to the
/// image, and pushes it into the bands it overlaps; a triangle whose pixel box is at most 2 x 2
/// pixels is resolved here into the fragments of the centres it covers.
#[inline(always)]
pub(super) fn push_triangle(
    bins: &mut JobBins,
    mut x: [i32; 3],
    mut y: [i32; 3],
    mut inv_w: [f32; 3],
    mut exact: [(f32, f32); 3],
    payload: u32,
    target: Target,
) {
    let area = i64::from(x[1] - x[0]) * i64::from(y[2] - y[0])
        - i64::from(x[2] - x[0]) * i64::from(y[1] - y[0]);
    if area == 0 {
        return;
    }
    if area < 0 {
        x.swap(1, 2);
        y.swap(1, 2);
        inv_w.swap(1, 2);
        exact.swap(1, 2);
    }
    // Pixel centres (i + 1/2) * 256 inside [min, max].
    let first = |lo: i32| (i64::from(lo) - HALF_PIXEL + 255).div_euclid(256);
    let last = |hi: i32| (i64::from(hi) - HALF_PIXEL).div_euclid(256);
    let px0 = first(x[0].min(x[1]).min(x[2])).max(0);
    let px1 = last(x[0].max(x[1]).max(x[2])).min(i64::from(target.width) - 1);
    let py0 = first(y[0].min(y[1]).min(y[2])).max(0);
    let py1 = last(y[0].max(y[1]).max(y[2])).min(i64::from(target.height) - 1);
    if px0 > px1 || py0 > py1 {
        return;
    }
    // For the occlusion tests of phase 2 (unused, and so not computed, in phase 1).
    let nearest = inv_w[0].max(inv_w[1]).max(inv_w[2]);
    let rect = [px0, px1, py0, py1].map(|v| v as usize);
    if let Some(tiles) = target.occluders {
        // The corners' greatest 1 / w bounds the fragments' (with the margin of `hides`).
        if tiles.hides(rect, nearest) {
            return;
        }
    }
    if px1 - px0 <= 1 && py1 - py0 <= 1 {
        push_fragments(
            bins,
            x,
            y,
            inv_w,
            exact,
            payload,
            target,
            [px0, px1, py0, py1],
        );
        return;
    }
    let (at_origin, gx, gy) = inv_w_plane(inv_w, exact, px0, py0);
    if let Some(tiles) = target.occluders {
        // With the plane known, a bound without the relative margin: in phase 2 it hides most
        // of the triangles binned whole that the corners' bound keeps (`plane_bound`).
        if plane_bound(nearest, [at_origin, gx, gy], rect)
            .is_some_and(|bound| tiles.below(rect, bound))
        {
            return;
        }
    }
    let triangle = Triangle {
        x,
        y,
        px0: px0 as u16,
        px1: px1 as u16,
        py0: py0 as u16,
        py1: py1 as u16,
        inv_w: at_origin,
        inv_w_dx: gx,
        inv_w_dy: gy,
        payload,
    };
    let rows = BAND_ROWS as i64;
    for band in py0 / rows..=py1 / rows {
        bins.bands[band as usize].push(triangle);
    }
}

/// The fragments of a triangle (corners with positive area) whose pixel box `[px0, px1, py0,
/// py1]` is at most 2 x 2 pixels: the same coverage and 1 / w as the band rasteriser computes
/// (`rasterize.rs`), evaluated per centre.
#[expect(
    clippy::too_many_arguments,
    reason = "the hot path of binning: plain values, no struct to build per triangle"
)]
#[inline(always)]
fn push_fragments(
    bins: &mut JobBins,
    x: [i32; 3],
    y: [i32; 3],
    inv_w: [f32; 3],
    exact: [(f32, f32); 3],
    payload: u32,
    target: Target,
    [px0, px1, py0, py1]: [i64; 4],
) {
    let one = 1i64 << SUBPIXEL_BITS;
    let edges: [(i64, i64, i64); 3] =
        std::array::from_fn(|i| edge(x[i], y[i], x[(i + 1) % 3], y[(i + 1) % 3]));
    let mut covered = [(0i64, 0i64); 4];
    let mut n = 0;
    for py in py0..=py1 {
        let cy = py * one + one / 2;
        for px in px0..=px1 {
            let cx = px * one + one / 2;
            let inside = edges.iter().enumerate().all(|(i, &(dx, dy, bias))| {
                dx * (cy - i64::from(y[i])) - dy * (cx - i64::from(x[i])) + bias >= 0
            });
            if inside {
                covered[n] = (px, py);
                n += 1;
            }
        }
    }
    if n == 0 {
        return;
    }
    let (at_origin, gx, gy) = inv_w_plane(inv_w, exact, px0, py0);
    for &(px, py) in &covered[..n] {
        // As the band rasteriser: the row's value first, then the step along the row.
        let row_inv_w = at_origin + gy * (py - py0) as f32;
        let z = row_inv_w + gx * (px - px0) as f32;
        bins.push_fragment(px as usize, py as usize, z, payload, target);
    }
}

/// A vertex of a clipped polygon: homogeneous pixel coordinates.
#[derive(Clone, Copy, Debug, Default)]
struct ClipVertex {
    hx: f32,
    hy: f32,
    w: f32,
}

/// Signed distance of a vertex to a clipping plane, given near, width and height.
type ClipPlane = fn(&ClipVertex, f32, f32, f32) -> f32;

/// Clips a triangle that reaches behind the near plane or beyond the guard band (in homogeneous
/// pixel coordinates) and pushes the fan of the clipped polygon.
fn push_clipped(
    bins: &mut JobBins,
    corners: [ScreenVertex; 3],
    payload: u32,
    projection: &Projection,
    target: Target,
) {
    let (wd, hd) = (projection.width, projection.height);
    // Inside when >= 0: w >= near, hx >= -G w, hx <= (W + G) w, likewise for hy.
    let planes: [ClipPlane; 5] = [
        |v, near, _, _| v.w - near,
        |v, _, _, _| v.hx + GUARD_PIXELS * v.w,
        |v, _, wd, _| (wd + GUARD_PIXELS) * v.w - v.hx,
        |v, _, _, _| v.hy + GUARD_PIXELS * v.w,
        |v, _, _, hd| (hd + GUARD_PIXELS) * v.w - v.hy,
    ];
    let mut polygon = [ClipVertex::default(); 9];
    let mut scratch = [ClipVertex::default(); 9];
    let mut n = 3;
    for (slot, c) in polygon.iter_mut().zip(corners) {
        *slot = ClipVertex {
            hx: c.hx,
            hy: c.hy,
            w: c.w,
        };
    }
    for plane in planes {
        let distance = |v: &ClipVertex| plane(v, projection.near, wd, hd);
        let mut m = 0;
        for i in 0..n {
            let a = polygon[i];
            let b = polygon[(i + 1) % n];
            let (da, db) = (distance(&a), distance(&b));
            if da >= 0.0 {
                scratch[m] = a;
                m += 1;
            }
            if (da >= 0.0) != (db >= 0.0) && m < scratch.len() {
                let t = da / (da - db);
                scratch[m] = ClipVertex {
                    hx: a.hx + t * (b.hx - a.hx),
                    hy: a.hy + t * (b.hy - a.hy),
                    w: a.w + t * (b.w - a.w),
                };
                m += 1;
            }
        }
        n = m;
        polygon[..n].copy_from_slice(&scratch[..n]);
        if n < 3 {
            return;
        }
    }
    let snap = |v: &ClipVertex| {
        let w = v.w.max(projection.near);
        let (sx, sy) = (v.hx / w, v.hy / w);
        (snap(sx), snap(sy), 1.0 / w, (sx, sy))
    };
    let (x0, y0, iw0, e0) = snap(&polygon[0]);
    for i in 1..n - 1 {
        let (x1, y1, iw1, e1) = snap(&polygon[i]);
        let (x2, y2, iw2, e2) = snap(&polygon[i + 1]);
        push_triangle(
            bins,
            [x0, x1, x2],
            [y0, y1, y2],
            [iw0, iw1, iw2],
            [e0, e1, e2],
            payload,
            target,
        );
    }
}

/// What a phase draws: per cluster whether it holds a drawn meshlet, per meshlet whether it is
/// drawn, and in the second phase the clusters whose vertices the first phase transformed.
pub(crate) struct Selection<'a> {
    pub clusters: &'a [bool],
    pub meshlets: &'a [bool],
    pub transformed: Option<&'a [bool]>,
}

/// One job of the setup, as a unit of work for an instruction set (`isa.rs`): the bins are
/// cleared, then the vertices of the job's selected clusters are transformed into `screen` (the
/// job's vertex range; unless already transformed this frame) and the triangles of their
/// selected meshlets binned, each with its index in the cluster mesh (its drawing order) as
/// payload.
pub(crate) struct BinJob<'a> {
    pub mesh: &'a ClusterMesh,
    pub job: usize,
    pub selection: &'a Selection<'a>,
    pub screen: &'a mut [ScreenVertex],
    pub bins: &'a mut JobBins,
    pub projection: &'a Projection,
    pub target: Target<'a>,
    pub num_bands: usize,
    /// The instruction set this runs in (for [`Isa::gather_screen`]).
    pub isa: Isa,
}

impl Work for BinJob<'_> {
    type Output = ();

    #[inline(always)]
    fn run(self) {
        let BinJob {
            mesh,
            job,
            selection,
            screen,
            bins,
            projection,
            target,
            num_bands,
            isa,
        } = self;
        bins.clear(num_bands);
        let (clusters, vertices) = &mesh.jobs[job];
        let base = vertices.start;
        let mut small = SmallTriangles::default();
        for c in clusters.clone() {
            if !selection.clusters[c] {
                continue;
            }
            let cluster = &mesh.clusters[c];
            if !selection.transformed.is_some_and(|t| t[c]) {
                let range = cluster.vertices.clone();
                projection.vertices(
                    &mesh.positions[range.clone()],
                    &mut screen[range.start - base..range.end - base],
                );
            }
            for (m, triangles) in meshlets_of(cluster.triangles.clone()) {
                if !selection.meshlets[m] {
                    continue;
                }
                let n = small.load(&mesh.triangles[triangles.clone()], screen, base, isa);
                small.set_up(n, target);
                small.push(n, |k| (triangles.start + k) as u32, bins, target);
                let mut general = small.general_lanes(n);
                while general != 0 {
                    let t = triangles.start + general.trailing_zeros() as usize;
                    general &= general - 1;
                    let [a, b, c] = mesh.triangles[t].map(|i| screen[i as usize - base]);
                    let payload = t as u32;
                    if a.fx != i32::MIN && b.fx != i32::MIN && c.fx != i32::MIN {
                        push_triangle(
                            bins,
                            [a.fx, b.fx, c.fx],
                            [a.fy, b.fy, c.fy],
                            [a.inv_w, b.inv_w, c.inv_w],
                            [(a.sx, a.sy), (b.sx, b.sy), (c.sx, c.sy)],
                            payload,
                            target,
                        );
                    } else if a.w >= projection.near
                        || b.w >= projection.near
                        || c.w >= projection.near
                    {
                        push_clipped(bins, [a, b, c], payload, projection, target);
                    }
                }
            }
        }
    }
}

/// The meshlets of a cluster's triangle range: (meshlet index, its triangles).
fn meshlets_of(
    triangles: std::ops::Range<usize>,
) -> impl Iterator<Item = (usize, std::ops::Range<usize>)> {
    triangles
        .clone()
        .step_by(TRIANGLES_PER_MESHLET)
        .map(move |start| {
            (
                start / TRIANGLES_PER_MESHLET,
                start..(start + TRIANGLES_PER_MESHLET).min(triangles.end),
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::isa::Isa;
    use glam::Vec4;

    #[test]
    fn the_plane_bound_holds_for_every_fragment_of_a_triangle_binned_whole() {
        // Triangles from a fixed xorshift sequence, many seen nearly edge-on (steep planes of
        // 1 / w), through the vertex transform (`Projection::vertex`: the snapped and the
        // unsnapped positions as the frame has them) of a camera at the origin, 160 x 120,
        // f = 100 px; each pushed alone and rasterised. Every fragment of those binned whole
        // must be at most `plane_bound` of the plane it was computed from; some must exceed
        // the corners' greatest 1 / w (so the slope term is needed), and for most the bound
        // must be within the relative margin the corners' bound needs (so it is tighter).
        let (width, height) = (160u32, 120u32);
        let projection = Projection {
            clip_from_world: Mat4::from_cols(
                Vec4::new(100.0 / 80.0, 0.0, 0.0, 0.0),
                Vec4::new(0.0, 100.0 / 60.0, 0.0, 0.0),
                Vec4::new(0.0, 0.0, 0.0, 1.0),
                Vec4::new(0.0, 0.0, 0.1, 0.0),
            ),
            width: width as f32,
            height: height as f32,
            near: 0.1,
            inv_far: 0.01,
        };
        let target = Target {
            width,
            height,
            inv_far: 0.01,
            occluders: None,
        };
        let num_bands = (height as usize).div_ceil(BAND_ROWS);
        let mut bits = crate::raster::tests::xorshift(0x1405_7b7e_f767_814fu64);
        let mut next = || (bits() >> 40) as f32 / (1u64 << 24) as f32 - 0.5;
        let (mut binned, mut above_corners, mut tight) = (0, 0, 0);
        for t in 0..12_000u32 {
            let centre = Vec3::new(next() * 2.0, next() * 1.5, 2.5 + next() * 4.0);
            let size = [0.02, 0.1, 0.5][t as usize % 3];
            // Depth offsets up to 40 times the sideways ones: planes within a degree or two
            // of the line of sight.
            let steep = [1.0, 10.0, 40.0][t as usize / 3 % 3];
            let mut corner =
                || centre + Vec3::new(next() * size, next() * size, next() * size * steep);
            let mut corners = [corner(), corner(), corner()];
            if t % 2 == 1 {
                // The nearest corner within 1/600 pixel of a pixel centre, where the snapping
                // moves it onto the centre: a fragment there lies just outside the unsnapped
                // triangle half the time, above the corners' 1 / w on a steep plane.
                corners.sort_by(|a, b| a.z.total_cmp(&b.z));
                let z = corners[0].z;
                let (u, v) = (
                    (80.0 + 50.0 * next()).floor() + 0.5 + next() / 300.0,
                    (60.0 + 40.0 * next()).floor() + 0.5 + next() / 300.0,
                );
                corners[0] = Vec3::new((u - 80.0) / 100.0 * z, (v - 60.0) / 100.0 * z, z);
            }
            let c = corners.map(|p| projection.vertex(p));
            if c.iter().any(|v| v.fx == i32::MIN) {
                continue;
            }
            let mut bins = JobBins::default();
            bins.clear(num_bands);
            push_triangle(
                &mut bins,
                c.map(|v| v.fx),
                c.map(|v| v.fy),
                c.map(|v| v.inv_w),
                c.map(|v| (v.sx, v.sy)),
                t,
                target,
            );
            let Some(&whole) = bins.bands.iter().flatten().next() else {
                continue;
            };
            binned += 1;
            let nearest = c[0].inv_w.max(c[1].inv_w).max(c[2].inv_w);
            let plane = [whole.inv_w, whole.inv_w_dx, whole.inv_w_dy];
            let rect = [whole.px0, whole.px1, whole.py0, whole.py1].map(usize::from);
            let bound = plane_bound(nearest, plane, rect).expect("a finite plane");
            let image = crate::raster::tests::rasterize_image(
                &bins,
                width as usize,
                height as usize,
                |_| 0.0,
            );
            let greatest = image
                .iter()
                .fold(0.0f32, |m, &(z, _)| m.max(f32::from_bits(z)));
            assert!(
                greatest <= bound,
                "triangle {t}: a fragment at {greatest} above the bound {bound} (corners {nearest})"
            );
            above_corners += usize::from(greatest > nearest);
            tight += usize::from(bound < nearest * (1.0 + 1.0 / 64.0));
        }
        assert!(binned > 4000, "{binned} triangles binned whole");
        assert!(
            above_corners > 10,
            "{above_corners} with fragments above their corners"
        );
        assert!(
            tight * 10 > binned * 9,
            "{tight} of {binned} within the margin"
        );
    }

    #[test]
    fn vertices_in_lanes_are_the_per_vertex_transform_bit_for_bit() {
        // The reference is `Projection::vertex`, one vertex at a time; positions from a fixed
        // xorshift sequence in front of, beside and behind the camera (w below the near plane,
        // beyond the guard band, exactly 0), a count that is not a multiple of the lanes, in
        // the baseline and the detected instruction set.
        let mut bits = crate::raster::tests::xorshift(0x853c_49e6_748f_ea9bu64);
        let mut next = || (bits() >> 40) as f32 / (1u64 << 24) as f32;
        let mut positions: Vec<Vec3> = (0..1000)
            .map(|i| {
                let scale = [0.1, 1.0, 10.0, 1000.0][i % 4];
                Vec3::new(
                    (next() - 0.5) * scale,
                    (next() - 0.5) * scale,
                    (next() - 0.3) * scale,
                )
            })
            .collect();
        // In front, up to 30 focal lengths sideways: across the guard band (8.2 and beyond).
        for _ in 0..300 {
            let z = 0.2 + next();
            positions.push(Vec3::new(
                (next() - 0.5) * 30.0 * z,
                (next() - 0.5) * 30.0 * z,
                z,
            ));
        }
        positions.extend([
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 0.1),
            Vec3::new(1.0, -2.0, 0.0),
        ]);
        // A camera at the origin looking down +z (w = z), 640 x 480, f = 500 px.
        let clip_from_world = Mat4::from_cols(
            Vec4::new(500.0 / 320.0, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 500.0 / 240.0, 0.0, 0.0),
            Vec4::new(0.013, -0.021, 0.0, 1.0),
            Vec4::new(0.0, 0.0, 0.1, 0.0),
        );
        let projection = Projection {
            clip_from_world,
            width: 640.0,
            height: 480.0,
            near: 0.1,
            inv_far: 0.01,
        };
        let want: Vec<ScreenVertex> = positions.iter().map(|&p| projection.vertex(p)).collect();
        let kinds = [
            want.iter()
                .filter(|v| v.fx == i32::MIN && v.w < 0.1)
                .count(),
            want.iter()
                .filter(|v| v.fx == i32::MIN && v.w >= 0.1)
                .count(),
            want.iter().filter(|v| v.fx != i32::MIN).count(),
        ];
        assert!(kinds.iter().all(|&n| n > 50), "{kinds:?}");
        struct Transform<'a>(&'a Projection, &'a [Vec3], &'a mut [ScreenVertex]);
        impl Work for Transform<'_> {
            type Output = ();
            #[inline(always)]
            fn run(self) {
                self.0.vertices(self.1, self.2);
            }
        }
        let bits = |v: &ScreenVertex| {
            [
                v.hx.to_bits(),
                v.hy.to_bits(),
                v.w.to_bits(),
                v.fx.cast_unsigned(),
                v.fy.cast_unsigned(),
                v.inv_w.to_bits(),
                v.sx.to_bits(),
                v.sy.to_bits(),
            ]
        };
        for isa in [Isa::BASELINE, Isa::detect()] {
            for len in [positions.len(), 13, 8, 7] {
                let mut got = vec![ScreenVertex::default(); len];
                isa.run(Transform(&projection, &positions[..len], &mut got));
                for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                    assert_eq!(bits(g), bits(w), "{isa:?}, vertex {i} of {len}");
                }
            }
        }
    }
}
