//! Colour of the visible triangle at a pixel, once per pixel: perspective-correct barycentrics
//! from the homogeneous corners, then vertex colours or the PTex fetch of `ptex.wgsl` (bilinear
//! at `uv S - 1/2` with neighbour-aware addressing, habitat's tone mapping, 8-bit UNORM).

use half::f16;

use super::bins::ScreenVertex;
use super::clusters::{ClusterMesh, TwinOrder};
use crate::ptex::{PtexScene, ToneMapping, resolve_texel};

/// Perspective-correct barycentric weights of the pixel centre `(sx, sy)` in the triangle with
/// homogeneous corners `v`: the weights `b` with `sum b_i V_i` projecting onto the pixel,
/// `b ~ adj(V) (sx, sy, 1)`, normalised to sum 1. Valid whatever the corners' side of the camera.
#[cfg(test)]
pub(crate) fn barycentrics(v: &[ScreenVertex; 3], sx: f32, sy: f32) -> [f32; 3] {
    let p = |i: usize| glam::Vec3::new(v[i].hx, v[i].hy, v[i].w);
    let s = glam::Vec3::new(sx, sy, 1.0);
    let b0 = p(1).cross(p(2)).dot(s);
    let b1 = p(2).cross(p(0)).dot(s);
    let b2 = p(0).cross(p(1)).dot(s);
    let sum = b0 + b1 + b2;
    if sum == 0.0 || !sum.is_finite() {
        return [1.0 / 3.0; 3];
    }
    [b0 / sum, b1 / sum, b2 / sum]
}

/// `value.round().clamp(0.0, 255.0) as u8` (NaN to 0) without the libm call that `round` is
/// on baseline x86-64 (three per pixel were about a tenth of a vertex-coloured frame): for
/// `0.5 <= v < 255`, `v + 0.5` is exact or rounds up only across a power of two, so truncating
/// it is `round(v)` (checked next to every half-integer in the tests); below 0.5 the result is
/// 0, from 255 up it is 255. Branch-free, so it vectorises.
#[inline]
fn round_to_u8(value: f32) -> u8 {
    let rounded = (value.clamp(0.5, 255.0) + 0.5) as u8;
    if value >= 0.5 { rounded } else { 0 }
}

/// The colour source prepared for the CPU.
#[derive(Debug)]
pub(crate) enum CpuColor {
    None,
    Vertex(ClusterMesh),
    Ptex(ClusterMesh, Box<PtexTexels>),
}

/// Pixels shaded together: their memory reads (triangle, corners, texels) are issued phase by
/// phase over the chunk, so that the cache misses of its pixels overlap instead of chaining.
const CHUNK: usize = 32;

/// What the colour shading of a band reads.
pub(crate) struct Shading<'a> {
    pub color: &'a CpuColor,
    pub width: usize,
    pub semantic_screen: &'a [ScreenVertex],
    pub color_screen: &'a [ScreenVertex],
    pub semantic_triangles: &'a [[u32; 3]],
}

impl Shading<'_> {
    /// Shades the pixels of one band hit by the colour mesh (`inv_w > 0`) from their nearest
    /// colour triangle `triangles[i]`, its drawing order in the colour mesh; with `twins`,
    /// `triangles[i]` is the drawing order of its twin in the semantic mesh, whose corners on
    /// screen are the same (the same positions, so the same values).
    pub(crate) fn band(
        &self,
        first_row: usize,
        inv_w: &[f32],
        triangles: &[u32],
        twins: Option<&TwinOrder>,
        rgb: &mut [u8],
    ) {
        let (mesh, texels) = match self.color {
            CpuColor::None => return,
            CpuColor::Vertex(mesh) => (mesh, None),
            CpuColor::Ptex(mesh, texels) => (mesh, Some(&**texels)),
        };
        let screen = if twins.is_some() {
            self.semantic_screen
        } else {
            self.color_screen
        };
        let width = self.width;
        let mut pixel = [0usize; CHUNK];
        let mut triangle = [0u32; CHUNK];
        let mut corners = [[0u32; 3]; CHUNK];
        let mut lanes = Lanes::default();
        let mut next = 0;
        loop {
            let mut n = 0;
            while next < inv_w.len() && n < CHUNK {
                if inv_w[next] > 0.0 {
                    pixel[n] = next;
                    triangle[n] = triangles[next];
                    n += 1;
                }
                next += 1;
            }
            if n == 0 {
                return;
            }
            match twins {
                Some(_) => {
                    for (c, &t) in corners.iter_mut().zip(&triangle[..n]) {
                        *c = self.semantic_triangles[t as usize];
                    }
                }
                None => {
                    for (c, &t) in corners.iter_mut().zip(&triangle[..n]) {
                        *c = mesh.triangles[t as usize];
                    }
                }
            }
            lanes.barycentrics(&pixel[..n], &corners[..n], screen, width, first_row);
            match texels {
                None => {
                    if let Some(twins) = twins {
                        for t in &mut triangle[..n] {
                            *t = twins.color_of_semantic[*t as usize];
                        }
                    }
                    for (k, &t) in triangle[..n].iter().enumerate() {
                        let corners = mesh.triangles[t as usize];
                        for (lane, &c) in lanes.corner_colors.iter_mut().zip(&corners) {
                            let color = mesh.colors[c as usize];
                            for (channel, &value) in lane.iter_mut().zip(&color) {
                                channel[k] = f32::from(value);
                            }
                        }
                    }
                    lanes.vertex_colors();
                    for (k, &i) in pixel[..n].iter().enumerate() {
                        let out = &mut rgb[3 * i..3 * i + 3];
                        for (o, channel) in out.iter_mut().zip(&lanes.rgb) {
                            *o = channel[k];
                        }
                    }
                }
                Some(texels) => {
                    // The source triangle of each, then its tile (loaded ahead of the fetch).
                    let sources = twins.map_or(&mesh.payload[..], |t| &t.color_payload[..]);
                    for t in &mut triangle[..n] {
                        *t = sources[*t as usize];
                    }
                    let mut touched = 0;
                    for &source in &triangle[..n] {
                        touched ^= texels.touch((source / 2) as usize);
                    }
                    std::hint::black_box(touched);
                    lanes.texel_coordinates(&triangle[..n], texels.tile_size as f32);
                    for (k, &source) in triangle[..n].iter().enumerate() {
                        let (t, f) =
                            texels.footprint((source / 2) as usize, [lanes.qx[k], lanes.qy[k]]);
                        for (lane, texel) in lanes.texels.iter_mut().zip(t) {
                            for (channel, value) in lane.iter_mut().zip(texel) {
                                channel[k] = value;
                            }
                        }
                        lanes.fx[k] = f[0];
                        lanes.fy[k] = f[1];
                    }
                    lanes.tone(texels.tone);
                    for (k, &i) in pixel[..n].iter().enumerate() {
                        let out = &mut rgb[3 * i..3 * i + 3];
                        for (c, o) in out.iter_mut().enumerate() {
                            *o = texels.curve.map(lanes.saturated[c][k]);
                        }
                    }
                }
            }
        }
    }
}

/// The arithmetic of a chunk's pixels, as arrays over the chunk (structure of arrays): the
/// loops over all `CHUNK` lanes have no branches, so the compiler runs them on SIMD registers,
/// several pixels per instruction. The operations and their order are those of the per-pixel
/// formulas ([`barycentrics`], `fs_main` of `ptex.wgsl`), so the results are the same bits; lanes
/// past the chunk's pixels hold values that are computed and not used.
struct Lanes {
    hx: [[f32; CHUNK]; 3],
    hy: [[f32; CHUNK]; 3],
    w: [[f32; CHUNK]; 3],
    sx: [f32; CHUNK],
    sy: [f32; CHUNK],
    weights: [[f32; CHUNK]; 3],
    /// PTex: `uv S - 1/2`.
    qx: [f32; CHUNK],
    qy: [f32; CHUNK],
    /// PTex: the footprint's texels (corner 00, 10, 01, 11; channel) and weights.
    texels: [[[f32; CHUNK]; 3]; 4],
    fx: [f32; CHUNK],
    fy: [f32; CHUNK],
    /// PTex: the tone-mapped value before the final curve, per channel.
    saturated: [[f32; CHUNK]; 3],
    /// Vertex colours: the winner's corner colours (corner, channel) and the result.
    corner_colors: [[[f32; CHUNK]; 3]; 3],
    rgb: [[u8; CHUNK]; 3],
}

impl Default for Lanes {
    fn default() -> Self {
        Self {
            hx: [[0.0; CHUNK]; 3],
            hy: [[0.0; CHUNK]; 3],
            w: [[0.0; CHUNK]; 3],
            sx: [0.0; CHUNK],
            sy: [0.0; CHUNK],
            weights: [[0.0; CHUNK]; 3],
            qx: [0.0; CHUNK],
            qy: [0.0; CHUNK],
            texels: [[[0.0; CHUNK]; 3]; 4],
            fx: [0.0; CHUNK],
            fy: [0.0; CHUNK],
            saturated: [[0.0; CHUNK]; 3],
            corner_colors: [[[0.0; CHUNK]; 3]; 3],
            rgb: [[0; CHUNK]; 3],
        }
    }
}

impl Lanes {
    /// [`barycentrics`] of every pixel (`pixel` indices in the band) in its winner's corners.
    #[inline]
    fn barycentrics(
        &mut self,
        pixel: &[usize],
        corners: &[[u32; 3]],
        screen: &[ScreenVertex],
        width: usize,
        first_row: usize,
    ) {
        for (k, (&i, c)) in pixel.iter().zip(corners).enumerate() {
            for j in 0..3 {
                let v = screen[c[j] as usize];
                self.hx[j][k] = v.hx;
                self.hy[j][k] = v.hy;
                self.w[j][k] = v.w;
            }
            self.sx[k] = (i % width) as f32 + 0.5;
            self.sy[k] = (first_row + i / width) as f32 + 0.5;
        }
        let (hx, hy, w) = (&self.hx, &self.hy, &self.w);
        for k in 0..CHUNK {
            // b_i = (p_(i+1) x p_(i+2)) . (sx, sy, 1), glam's cross and dot term by term.
            let b = |a: usize, c: usize| {
                let x = hy[a][k] * w[c][k] - hy[c][k] * w[a][k];
                let y = w[a][k] * hx[c][k] - w[c][k] * hx[a][k];
                let z = hx[a][k] * hy[c][k] - hx[c][k] * hy[a][k];
                x * self.sx[k] + y * self.sy[k] + z * 1.0
            };
            let (b0, b1, b2) = (b(1, 2), b(2, 0), b(0, 1));
            let sum = b0 + b1 + b2;
            let degenerate = sum == 0.0 || !sum.is_finite();
            self.weights[0][k] = if degenerate { 1.0 / 3.0 } else { b0 / sum };
            self.weights[1][k] = if degenerate { 1.0 / 3.0 } else { b1 / sum };
            self.weights[2][k] = if degenerate { 1.0 / 3.0 } else { b2 / sum };
        }
    }

    /// PTex: `uv S - 1/2` of every pixel, from its weights and the corner uvs of `ptex.wgsl`
    /// (0 (0,0), 1 (1,0), 2 (1,1), 3 (0,1); triangles (0, 1, 2) for even `source`, (0, 2, 3)
    /// for odd).
    #[inline]
    fn texel_coordinates(&mut self, sources: &[u32], tile_size: f32) {
        let mut odd = [0.0f32; CHUNK];
        for (o, &source) in odd.iter_mut().zip(sources) {
            *o = (source % 2) as f32;
        }
        for (k, &odd) in odd.iter().enumerate() {
            let [b0, b1, b2] = [self.weights[0][k], self.weights[1][k], self.weights[2][k]];
            let even = 1.0 - odd;
            let u = b0 * 0.0 + b1 * 1.0 + b2 * even;
            let v = b0 * 0.0 + b1 * odd + b2 * 1.0;
            self.qx[k] = u * tile_size - 0.5;
            self.qy[k] = v * tile_size - 0.5;
        }
    }

    /// Vertex colours: `round(sum b_i c_i)` clamped to 0..=255, per channel.
    #[inline]
    fn vertex_colors(&mut self) {
        let (b, c) = (&self.weights, &self.corner_colors);
        for (channel, out) in self.rgb.iter_mut().enumerate() {
            for (k, o) in out.iter_mut().enumerate() {
                let value = b[0][k] * c[0][channel][k]
                    + b[1][k] * c[1][channel][k]
                    + b[2][k] * c[2][channel][k];
                *o = round_to_u8(value);
            }
        }
    }

    /// PTex: the bilinear texel and the tone mapping before its final curve
    /// (docs/replica-format.md 4.6, in the shader's order of operations).
    #[inline]
    fn tone(&mut self, tone: ToneMapping) {
        let t = &self.texels;
        for k in 0..CHUNK {
            // WGSL mix(a, b, t) = a (1 - t) + b t.
            let mix = |a: f32, b: f32, t: f32| a * (1.0 - t) + b * t;
            let (fx, fy) = (self.fx[k], self.fy[k]);
            let c: [f32; 3] = std::array::from_fn(|c| {
                mix(
                    mix(t[0][c][k], t[1][c][k], fx),
                    mix(t[2][c][k], t[3][c][k], fx),
                    fy,
                ) * tone.exposure
            });
            let luminance =
                (c[0] * c[0] * 0.299 + c[1] * c[1] * 0.587 + c[2] * c[2] * 0.114).sqrt();
            for (channel, &v) in c.iter().enumerate() {
                self.saturated[channel][k] = luminance + (v - luminance) * tone.saturation;
            }
        }
    }
}

/// Buckets of the tone curve's lookup table.
const TONE_BUCKETS: usize = 4096;

/// The final `pow(c, gamma_exponent)`, `min(1)` and 8-bit rounding of the tone mapping as a
/// table of thresholds: the output is `k` for `c` in `[T_(k-1), T_k)` with
/// `T_k = ((k + 1/2) / 255)^(1 / gamma_exponent)`, found from a bucket table plus a few steps.
#[derive(Clone, Debug)]
pub(crate) struct ToneCurve {
    thresholds: [f32; 255],
    bucket_start: Vec<u8>,
    bucket_scale: f32,
}

impl ToneCurve {
    pub(crate) fn new(gamma_exponent: f32) -> Self {
        let inverse = 1.0 / f64::from(gamma_exponent);
        let thresholds: [f32; 255] =
            std::array::from_fn(|k| ((k as f64 + 0.5) / 255.0).powf(inverse) as f32);
        let top = thresholds[254];
        let bucket_scale = TONE_BUCKETS as f32 / top;
        let bucket_start = (0..TONE_BUCKETS)
            .map(|b| {
                let lo = b as f32 / bucket_scale;
                thresholds.iter().filter(|&&t| t <= lo).count() as u8
            })
            .collect();
        Self {
            thresholds,
            bucket_start,
            bucket_scale,
        }
    }

    /// `round(255 min(1, c^g))` for `c > 0`, 0 otherwise.
    #[inline]
    pub(crate) fn map(&self, c: f32) -> u8 {
        if c.is_nan() || c <= 0.0 {
            return 0;
        }
        let bucket = (c * self.bucket_scale) as usize;
        let Some(&start) = self.bucket_start.get(bucket) else {
            return 255;
        };
        let mut k = usize::from(start);
        while k < 255 && c >= self.thresholds[k] {
            k += 1;
        }
        k as u8
    }
}

/// The PTex colour data in the layout the CPU fetch reads: per sub-mesh, the tiles of its faces
/// one after the other (`S x S` RGB half floats each, rows top to bottom).
#[derive(Clone, Debug)]
pub(crate) struct PtexTexels {
    tile_size: usize,
    /// Per sub-mesh: (tiles, adjacency).
    sub_meshes: Vec<(Vec<u16>, Vec<u32>)>,
    /// Per quad of the PTex mesh: (sub-mesh, face id j).
    pub quad_faces: Vec<(u32, u32)>,
    half_to_f32: Vec<f32>,
    tone: ToneMapping,
    curve: ToneCurve,
}

impl PtexTexels {
    pub(crate) fn new(ptex: &PtexScene, tone: ToneMapping) -> Self {
        let s = ptex.tile_size as usize;
        let mut quad_faces = vec![(0, 0); ptex.quads.len()];
        let sub_meshes = ptex
            .sub_meshes
            .iter()
            .enumerate()
            .map(|(index, sub)| {
                let per_row = sub.tiles_per_row(ptex.tile_size).max(1) as usize;
                let dim = sub.atlas.dim() as usize;
                let halves = sub.atlas.halves();
                let mut tiles = vec![0u16; 3 * s * s * sub.faces.len()];
                for (j, &face) in sub.faces.iter().enumerate() {
                    quad_faces[face as usize] = (index as u32, j as u32);
                    let (ox, oy) = ((j % per_row) * s, (j / per_row) * s);
                    for ty in 0..s {
                        let src = 3 * ((oy + ty) * dim + ox);
                        let dst = 3 * (j * s * s + ty * s);
                        if let Some(row) = halves.get(src..src + 3 * s) {
                            tiles[dst..dst + 3 * s].copy_from_slice(row);
                        }
                    }
                }
                (tiles, sub.adjacency.clone())
            })
            .collect();
        Self {
            tile_size: s,
            sub_meshes,
            quad_faces,
            half_to_f32: (0..=u16::MAX).map(|h| f16::from_bits(h).to_f32()).collect(),
            tone,
            curve: ToneCurve::new(tone.gamma_exponent),
        }
    }

    #[inline]
    fn texel(&self, tiles: &[u16], face: usize, x: usize, y: usize) -> [f32; 3] {
        let s = self.tile_size;
        let i = 3 * ((face * s + y) * s + x);
        match tiles.get(i..i + 3) {
            Some(t) => [
                self.half_to_f32[usize::from(t[0])],
                self.half_to_f32[usize::from(t[1])],
                self.half_to_f32[usize::from(t[2])],
            ],
            None => [0.0; 3],
        }
    }

    /// Texel (x, y), possibly outside the tile, of face `face` (`fetch_texel` of `ptex.wgsl`).
    fn fetch(&self, sub: usize, face: u32, x: i32, y: i32) -> [f32; 3] {
        let (tiles, adjacency) = &self.sub_meshes[sub];
        let s = self.tile_size as i32;
        let r = resolve_texel(adjacency, face, x, y, s);
        self.texel(
            tiles,
            r.face as usize,
            r.x.clamp(0, s - 1) as usize,
            r.y.clamp(0, s - 1) as usize,
        )
    }

    /// Reads the first texel of quad `quad`'s tile (to bring it into the cache early).
    #[inline]
    pub(crate) fn touch(&self, quad: usize) -> u16 {
        let Some(&(sub, face)) = self.quad_faces.get(quad) else {
            return 0;
        };
        let (tiles, _) = &self.sub_meshes[sub as usize];
        let first = 3 * face as usize * self.tile_size * self.tile_size;
        tiles.get(first).copied().unwrap_or(0)
    }

    /// The bilinear footprint of quad `quad` at `(qx, qy) = uv S - 1/2` (`fs_main` of
    /// `ptex.wgsl`): its four texels (00, 10, 01, 11) and the weights `(fx, fy)`.
    #[inline]
    fn footprint(&self, quad: usize, [qx, qy]: [f32; 2]) -> ([[f32; 3]; 4], [f32; 2]) {
        let Some(&(sub, face)) = self.quad_faces.get(quad) else {
            return ([[0.0; 3]; 4], [0.0; 2]);
        };
        let sub = sub as usize;
        let s = self.tile_size as i32;
        let sf = self.tile_size as f32;
        // floor without a libm call: the values are > -1 inside the quad (uv in [0, 1]); others
        // (rounding at silhouettes) go through the general path below.
        let floor = |q: f32| {
            if q > -1.0 && q < sf {
                (q + 1.0) as i32 - 1
            } else {
                q.floor() as i32
            }
        };
        let (px, py) = (floor(qx), floor(qy));
        let (fx, fy) = (qx - px as f32, qy - py as f32);
        let (tiles, _) = &self.sub_meshes[sub];
        let row = 3 * self.tile_size;
        let first = 3 * ((face as usize * self.tile_size + py.max(0) as usize) * self.tile_size)
            + 3 * px.max(0) as usize;
        let fast = px >= 0 && py >= 0 && px <= s - 2 && py <= s - 2;
        let [t00, t10, t01, t11] = match (
            tiles.get(first..first + 6),
            tiles.get(first + row..first + row + 6),
        ) {
            (Some(top), Some(bottom)) if fast => {
                let f = |h: u16| self.half_to_f32[usize::from(h)];
                [
                    [f(top[0]), f(top[1]), f(top[2])],
                    [f(top[3]), f(top[4]), f(top[5])],
                    [f(bottom[0]), f(bottom[1]), f(bottom[2])],
                    [f(bottom[3]), f(bottom[4]), f(bottom[5])],
                ]
            }
            _ => {
                // Texels inside the tile directly, the others through the adjacency (fetch
                // resolves an inside texel to itself).
                let at = |x: i32, y: i32| {
                    if (0..s).contains(&x) && (0..s).contains(&y) {
                        self.texel(tiles, face as usize, x as usize, y as usize)
                    } else {
                        self.fetch(sub, face, x, y)
                    }
                };
                [
                    at(px, py),
                    at(px + 1, py),
                    at(px, py + 1),
                    at(px + 1, py + 1),
                ]
            }
        };
        ([t00, t10, t01, t11], [fx, fy])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tone_curve_matches_pow_and_rounding() {
        // The reference is the formula itself: round(255 min(1, c^g)), c > 0.
        let g = ToneMapping::HABITAT.gamma_exponent;
        let curve = ToneCurve::new(g);
        let mut off = 0;
        for i in 0..200_000 {
            let c = i as f32 / 100_000.0;
            let want = if c > 0.0 {
                (c.powf(g).min(1.0) * 255.0).round() as u8
            } else {
                0
            };
            let got = curve.map(c);
            assert!(got.abs_diff(want) <= 1, "c {c}: {got} vs {want}");
            off += usize::from(got != want);
        }
        // Only values within f32 rounding of a threshold may differ.
        assert!(off < 20, "{off} values differ");
        assert_eq!(curve.map(-1.0), 0);
        assert_eq!(curve.map(f32::NAN), 0);
        assert_eq!(curve.map(1e9), 255);
    }

    #[test]
    fn lanes_compute_the_per_pixel_barycentrics_bit_for_bit() {
        // The per-pixel formula is the reference; corners from a fixed xorshift sequence over
        // many magnitudes and signs (behind-the-camera w too), some degenerate (repeated
        // corners: sum 0), and a chunk that is not full.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let unit = (state >> 40) as f32 / (1u64 << 24) as f32;
            (unit - 0.3) * 10f32.powi((state % 5) as i32)
        };
        let screen: Vec<ScreenVertex> = (0..64)
            .map(|_| ScreenVertex {
                hx: next(),
                hy: next(),
                w: next(),
                ..ScreenVertex::default()
            })
            .collect();
        let width = 7;
        for round in 0..50usize {
            let n = CHUNK - round % 5;
            let pixel: Vec<usize> = (0..n).map(|k| (round * 31 + k * 3) % 200).collect();
            let corners: Vec<[u32; 3]> = (0..n)
                .map(|k| {
                    let a = ((round * 7 + k * 5) % 64) as u32;
                    let b = if k % 9 == 0 {
                        a
                    } else {
                        ((round + k * 11) % 64) as u32
                    };
                    [a, b, ((round * 3 + k * 13) % 64) as u32]
                })
                .collect();
            let mut lanes = Lanes::default();
            lanes.barycentrics(&pixel, &corners, &screen, width, 16 * round);
            for k in 0..n {
                let v = corners[k].map(|c| screen[c as usize]);
                let (px, py) = (pixel[k] % width, 16 * round + pixel[k] / width);
                let want = barycentrics(&v, px as f32 + 0.5, py as f32 + 0.5);
                for (j, want) in want.iter().enumerate() {
                    assert_eq!(
                        lanes.weights[j][k].to_bits(),
                        want.to_bits(),
                        "round {round}, lane {k}, weight {j}"
                    );
                }
            }
        }
    }

    #[test]
    fn lanes_tone_map_as_the_shader_orders_it() {
        // The reference is fs_main's order of operations written per pixel (mix, exposure,
        // luminance, saturation), compared bit for bit.
        let tone = ToneMapping::HABITAT;
        let mut lanes = Lanes::default();
        let value = |k: usize, i: usize| ((k * 37 + i * 11) % 101) as f32 * 0.73 + 0.01;
        for k in 0..CHUNK {
            for (corner, texel) in lanes.texels.iter_mut().enumerate() {
                for (c, channel) in texel.iter_mut().enumerate() {
                    channel[k] = value(k, 3 * corner + c);
                }
            }
            lanes.fx[k] = (k as f32 / CHUNK as f32).fract();
            lanes.fy[k] = ((k * 7) as f32 / CHUNK as f32).fract();
        }
        lanes.tone(tone);
        for k in 0..CHUNK {
            let t = |corner: usize, c: usize| lanes.texels[corner][c][k];
            let mix = |a: f32, b: f32, t: f32| a * (1.0 - t) + b * t;
            let (fx, fy) = (lanes.fx[k], lanes.fy[k]);
            let texel: [f32; 3] = std::array::from_fn(|c| {
                mix(mix(t(0, c), t(1, c), fx), mix(t(2, c), t(3, c), fx), fy)
            });
            let c = texel.map(|v| v * tone.exposure);
            let l = (c[0] * c[0] * 0.299 + c[1] * c[1] * 0.587 + c[2] * c[2] * 0.114).sqrt();
            for (channel, &v) in c.iter().enumerate() {
                let want = l + (v - l) * tone.saturation;
                assert_eq!(
                    lanes.saturated[channel][k].to_bits(),
                    want.to_bits(),
                    "lane {k}"
                );
            }
        }
    }

    #[test]
    fn round_to_u8_is_round_then_clamp() {
        // The reference is the std formula. Every f32 within 4096 steps of each half-integer
        // from -0.5 to 255.5 and of 0 and 255, a sweep over [-300, 300], and the specials.
        let want = |v: f32| v.round().clamp(0.0, 255.0) as u8;
        let mut checked = 0;
        for k in -1..=511 {
            let centre = k as f32 * 0.5;
            for step in -4096i32..=4096 {
                let bits = i64::from(centre.to_bits()) + i64::from(step);
                let Ok(bits) = u32::try_from(bits) else {
                    continue;
                };
                let v = f32::from_bits(bits);
                assert_eq!(round_to_u8(v), want(v), "{v:e}");
                checked += 1;
            }
        }
        for i in -300_000..=300_000 {
            let v = i as f32 / 1000.0;
            assert_eq!(round_to_u8(v), want(v), "{v:e}");
        }
        for v in [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
            f32::MAX,
            f32::MIN,
        ] {
            assert_eq!(round_to_u8(v), want(v), "{v:e}");
        }
        assert!(checked > 4_000_000);
    }

    #[test]
    fn barycentrics_of_a_screen_aligned_triangle() {
        // Corners at pixels (0,0), (4,0), (0,4) with w = 1: the centre (1,1) has weights
        // (1 - 1/4 - 1/4, 1/4, 1/4) by hand.
        let v = |x: f32, y: f32, w: f32| ScreenVertex {
            hx: x * w,
            hy: y * w,
            w,
            ..ScreenVertex::default()
        };
        let b = barycentrics(
            &[v(0.0, 0.0, 1.0), v(4.0, 0.0, 1.0), v(0.0, 4.0, 1.0)],
            1.0,
            1.0,
        );
        for (got, want) in b.iter().zip([0.5, 0.25, 0.25]) {
            assert!((got - want).abs() < 1e-6, "{b:?}");
        }
        // With w = 2 at corner 1, the weight moves by perspective: solving by hand,
        // b ~ (w1 w2 ..): b1 / w1 : b0 / w0 ... the projected point must still be (1, 1).
        let corners = [v(0.0, 0.0, 1.0), v(4.0, 0.0, 2.0), v(0.0, 4.0, 1.0)];
        let b = barycentrics(&corners, 1.0, 1.0);
        let hx: f32 = (0..3).map(|i| b[i] * corners[i].hx).sum();
        let hy: f32 = (0..3).map(|i| b[i] * corners[i].hy).sum();
        let w: f32 = (0..3).map(|i| b[i] * corners[i].w).sum();
        assert!((hx / w - 1.0).abs() < 1e-6 && (hy / w - 1.0).abs() < 1e-6);
    }
}
