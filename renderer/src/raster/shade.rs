//! Colour of the visible triangle at a pixel, once per pixel: perspective-correct barycentrics
//! from the homogeneous corners, then vertex colours or the PTex fetch of `ptex.wgsl` (bilinear
//! at `uv S - 1/2` with neighbour-aware addressing, habitat's tone mapping, 8-bit UNORM).

#![expect(
    clippy::inline_always,
    reason = "the shading is compiled into the AVX2 copy of `isa.rs` only where inlined"
)]

use super::bins::ScreenVertex;
use super::clusters::{ClusterMesh, TwinOrder};
use super::isa::{Isa, prefetch};
use super::texels::{Located, PtexTexels, half_to_f32};
use crate::ptex::ToneMapping;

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
#[inline(always)]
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

impl CpuColor {
    /// Fills what the shading reads per triangle for the order it will read them in: with
    /// `twins`, the semantic mesh's.
    pub(crate) fn prepare_shading(&mut self, semantic: &ClusterMesh, twins: Option<&TwinOrder>) {
        if let CpuColor::Ptex(mesh, texels) = self {
            let record = |corners: [u32; 3], slot: u32| [corners[0], corners[1], corners[2], slot];
            texels.records = match twins {
                Some(twins) => semantic
                    .triangles
                    .iter()
                    .zip(&twins.color_of_semantic)
                    .map(|(&corners, &j)| record(corners, mesh.payload[j as usize]))
                    .collect(),
                None => mesh
                    .triangles
                    .iter()
                    .zip(&mesh.payload)
                    .map(|(&corners, &slot)| record(corners, slot))
                    .collect(),
            };
        }
    }
}

/// Pixels shaded together, as the lanes of [`Lanes`]: whole groups of the eight the AVX2 steps
/// take at a time.
const CHUNK: usize = 32;
const _: () = assert!(CHUNK.is_multiple_of(8));

/// Chunks in flight in the shading's pipeline ([`Shading::band`]): each step of the band works
/// on four chunks at once, each at its own stage, and prefetches what the next stage of that
/// chunk reads, one step ahead.
const STAGES: usize = 4;

/// What the shading reads, prepared once per band.
struct Source<'a> {
    mesh: &'a ClusterMesh,
    texels: Option<&'a PtexTexels>,
    twins: Option<&'a TwinOrder>,
    /// The screen vertices the corners index.
    screen: &'a [ScreenVertex],
    semantic_triangles: &'a [[u32; 3]],
}

/// One chunk of a band's pixels as it moves through the stages of [`Shading::band`].
#[derive(Clone, Copy)]
struct Batch {
    /// Pixels in the chunk (0: the band is done).
    n: usize,
    /// Index of each pixel in the band.
    pixel: [u32; CHUNK],
    /// Its winner as read from the band; after [`Batch::corners`], the PTex slot or the
    /// triangle of the colour mesh.
    triangle: [u32; CHUNK],
    /// The pixel centre.
    sx: [f32; CHUNK],
    sy: [f32; CHUNK],
    /// The winner's corners in the screen vertices.
    corners: [[u32; 3]; CHUNK],
    /// PTex: where each footprint lies.
    located: [Located; CHUNK],
}

impl Default for Batch {
    fn default() -> Self {
        Self {
            n: 0,
            pixel: [0; CHUNK],
            triangle: [0; CHUNK],
            sx: [0.0; CHUNK],
            sy: [0.0; CHUNK],
            corners: [[0; 3]; CHUNK],
            located: [Located::default(); CHUNK],
        }
    }
}

/// The next pixel of a band to look at: its index and its image position, counted along (no
/// division).
struct Cursor {
    next: usize,
    column: u32,
    row: u32,
}

impl Batch {
    /// Stage 1: the band's next `CHUNK` pixels hit by the colour mesh (`inv_w > 0`), from the
    /// cursor on; prefetches what [`Self::corners`] reads.
    #[inline(always)]
    fn collect(
        &mut self,
        cursor: &mut Cursor,
        width: u32,
        inv_w: &[f32],
        triangles: &[u32],
        source: &Source<'_>,
    ) {
        let mut n = 0;
        while cursor.next < inv_w.len() && n < CHUNK {
            if inv_w[cursor.next] > 0.0 {
                self.pixel[n] = cursor.next as u32;
                self.triangle[n] = triangles[cursor.next];
                self.sx[n] = cursor.column as f32 + 0.5;
                self.sy[n] = cursor.row as f32 + 0.5;
                n += 1;
            }
            cursor.next += 1;
            cursor.column += 1;
            if cursor.column == width {
                cursor.column = 0;
                cursor.row += 1;
            }
        }
        self.n = n;
        for &t in &self.triangle[..n] {
            let t = t as usize;
            match (source.texels, source.twins) {
                (Some(texels), _) => prefetch(&texels.records, t),
                (None, Some(twins)) => {
                    prefetch(source.semantic_triangles, t);
                    prefetch(&twins.color_of_semantic, t);
                }
                (None, None) => prefetch(&source.mesh.triangles, t),
            }
        }
    }

    /// Stage 2: the winners' corners (PTex: and slots; vertex colours with twins: the colour
    /// mesh's triangle); prefetches the screen vertices [`Lanes::locate`] reads.
    #[inline(always)]
    fn corners(&mut self, source: &Source<'_>) {
        let n = self.n;
        match (source.texels, source.twins) {
            (Some(texels), _) => {
                for (c, t) in self.corners.iter_mut().zip(&mut self.triangle[..n]) {
                    let [a, b, d, slot] = texels.records[*t as usize];
                    *c = [a, b, d];
                    *t = slot;
                }
            }
            (None, Some(twins)) => {
                for (c, t) in self.corners.iter_mut().zip(&mut self.triangle[..n]) {
                    *c = source.semantic_triangles[*t as usize];
                    *t = twins.color_of_semantic[*t as usize];
                    prefetch(&source.mesh.triangles, *t as usize);
                }
            }
            (None, None) => {
                for (c, &t) in self.corners.iter_mut().zip(&self.triangle[..n]) {
                    *c = source.mesh.triangles[t as usize];
                }
            }
        }
        for corners in &self.corners[..n] {
            for &c in corners {
                prefetch(source.screen, c as usize);
            }
        }
    }
}

/// What the colour shading of a band reads.
pub(crate) struct Shading<'a> {
    pub color: &'a CpuColor,
    pub width: usize,
    pub semantic_screen: &'a [ScreenVertex],
    pub color_screen: &'a [ScreenVertex],
    pub semantic_triangles: &'a [[u32; 3]],
    /// The instruction set the band runs in (for its F16C path: [`Isa::widen_halves`]).
    pub isa: Isa,
}

impl Shading<'_> {
    /// Shades the pixels of one band hit by the colour mesh (`inv_w > 0`) from their nearest
    /// colour triangle `triangles[i]`, its drawing order in the colour mesh; with `twins`,
    /// `triangles[i]` is the drawing order of its twin in the semantic mesh, whose corners on
    /// screen are the same (the same positions, so the same values).
    ///
    /// A pixel's reads chain (its triangle's record, then the corners' screen vertices, then
    /// the texels), each likely a cache miss. The pixels go through in chunks, and the chunks
    /// through four stages ([`STAGES`]): each step of the loop collects one chunk, reads the
    /// corners of the one before, computes the barycentrics and texel positions of the one
    /// before that, and fetches and tone-maps the texels of the oldest, each stage prefetching
    /// what its chunk's next stage reads, so that the misses are in flight while the work goes
    /// on instead of stalling it.
    #[inline(always)]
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
        let source = Source {
            mesh,
            texels,
            twins,
            screen: if twins.is_some() {
                self.semantic_screen
            } else {
                self.color_screen
            },
            semantic_triangles: self.semantic_triangles,
        };
        let (width, isa) = (self.width as u32, self.isa);
        let mut cursor = Cursor {
            next: 0,
            column: 0,
            row: first_row as u32,
        };
        let mut batches = [Batch::default(); STAGES];
        let mut lanes = Lanes::default();
        // `end`: the first chunk found empty; the chunks before it go through every stage.
        let mut end = usize::MAX;
        let mut step = 0;
        while step < end.saturating_add(STAGES - 1) {
            if step < end {
                let batch = &mut batches[step % STAGES];
                batch.collect(&mut cursor, width, inv_w, triangles, &source);
                if batch.n == 0 {
                    end = step;
                }
            }
            if let Some(chunk) = step.checked_sub(1).filter(|&c| c < end) {
                batches[chunk % STAGES].corners(&source);
            }
            if let Some(chunk) = step.checked_sub(2).filter(|&c| c < end) {
                lanes.locate(&mut batches[chunk % STAGES], &source, rgb);
            }
            if let Some(chunk) = step.checked_sub(3).filter(|&c| c < end)
                && let Some(texels) = texels
            {
                lanes.fetch(&batches[chunk % STAGES], texels, isa, rgb);
            }
            step += 1;
        }
    }
}

/// One band's shading as a piece of work for [`super::isa::Isa::run`].
pub(crate) struct ShadeBand<'a, 'b> {
    pub shading: &'a Shading<'b>,
    pub first_row: usize,
    pub inv_w: &'a [f32],
    pub triangles: &'a [u32],
    pub twins: Option<&'a TwinOrder>,
    pub rgb: &'a mut [u8],
}

impl super::isa::Work for ShadeBand<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        self.shading.band(
            self.first_row,
            self.inv_w,
            self.triangles,
            self.twins,
            self.rgb,
        );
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
    weights: [[f32; CHUNK]; 3],
    /// PTex: `uv S - 1/2`.
    qx: [f32; CHUNK],
    qy: [f32; CHUNK],
    /// PTex: the footprint's texels (corner 00, 10, 01, 11; channel) as read, then widened,
    /// and the weights.
    halves: [[[u16; CHUNK]; 3]; 4],
    texels: [[[f32; CHUNK]; 3]; 4],
    fx: [f32; CHUNK],
    fy: [f32; CHUNK],
    /// PTex: the tone-mapped value before the final curve, per channel.
    saturated: [[f32; CHUNK]; 3],
    /// Vertex colours: the winner's corner colours (corner, channel).
    corner_colors: [[[f32; CHUNK]; 3]; 3],
    /// The 8-bit result per channel (vertex colours, or PTex after the tone curve).
    rgb: [[u8; CHUNK]; 3],
}

impl Default for Lanes {
    fn default() -> Self {
        Self {
            hx: [[0.0; CHUNK]; 3],
            hy: [[0.0; CHUNK]; 3],
            w: [[0.0; CHUNK]; 3],
            weights: [[0.0; CHUNK]; 3],
            qx: [0.0; CHUNK],
            qy: [0.0; CHUNK],
            halves: [[[0; CHUNK]; 3]; 4],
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
    /// Stage 3 of [`Shading::band`] for `batch`: the barycentrics; PTex: where the
    /// footprints lie, their texels prefetched for [`Self::fetch`]; vertex colours: the
    /// colours, written to `rgb`.
    #[inline(always)]
    fn locate(&mut self, batch: &mut Batch, source: &Source<'_>, rgb: &mut [u8]) {
        let n = batch.n;
        self.barycentrics(&batch.corners[..n], source.screen, &batch.sx, &batch.sy);
        let mesh = source.mesh;
        match source.texels {
            Some(texels) => {
                self.texel_coordinates(&batch.triangle[..n], texels.tile_size() as f32);
                for (k, &slot) in batch.triangle[..n].iter().enumerate() {
                    let at = texels.locate((slot / 2) as usize, [self.qx[k], self.qy[k]]);
                    texels.prefetch(&at);
                    batch.located[k] = at;
                }
            }
            None => {
                for (k, &t) in batch.triangle[..n].iter().enumerate() {
                    // With twins `t` is the colour mesh's triangle ([`Batch::corners`]),
                    // without them the corners are its own.
                    let corners = if source.twins.is_some() {
                        mesh.triangles[t as usize]
                    } else {
                        batch.corners[k]
                    };
                    for (lane, &c) in self.corner_colors.iter_mut().zip(&corners) {
                        let color = mesh.colors[c as usize];
                        for (channel, &value) in lane.iter_mut().zip(&color) {
                            channel[k] = f32::from(value);
                        }
                    }
                }
                self.vertex_colors();
                for (k, &i) in batch.pixel[..n].iter().enumerate() {
                    let i = i as usize;
                    let out = &mut rgb[3 * i..3 * i + 3];
                    for (o, channel) in out.iter_mut().zip(&self.rgb) {
                        *o = channel[k];
                    }
                }
            }
        }
    }

    /// Stage 4 of [`Shading::band`] for a PTex `batch`: the footprints' texels, the bilinear
    /// filter and the tone mapping, written to `rgb`.
    #[inline(always)]
    fn fetch(&mut self, batch: &Batch, texels: &PtexTexels, isa: Isa, rgb: &mut [u8]) {
        let n = batch.n;
        for (k, at) in batch.located[..n].iter().enumerate() {
            [self.fx[k], self.fy[k]] = at.weights();
        }
        // Eight lanes at a time in lanes (AVX2), else one by one, widened by eight.
        for k0 in (0..n).step_by(8) {
            if texels.widen_footprints(isa, &batch.located[..n], k0, &mut self.texels) {
                continue;
            }
            let end = (k0 + 8).min(n);
            for (k, &slot) in batch.triangle[..end].iter().enumerate().skip(k0) {
                let (t, _) = texels.footprint((slot / 2) as usize, batch.located[k]);
                for (lane, texel) in self.halves.iter_mut().zip(t) {
                    for (channel, value) in lane.iter_mut().zip(texel) {
                        channel[k] = value;
                    }
                }
            }
            self.widen_halves(isa, k0);
        }
        self.tone(texels.tone);
        // The tone curve eight values at a time (AVX2), else one by one.
        for (mapped, saturated) in self.rgb.iter_mut().zip(&self.saturated) {
            for (out, c) in mapped
                .as_chunks_mut::<8>()
                .0
                .iter_mut()
                .zip(saturated.as_chunks::<8>().0)
            {
                *out = texels
                    .curve
                    .map_eight(isa, c)
                    .unwrap_or_else(|| c.map(|c| texels.curve.map(c)));
            }
        }
        for (k, &i) in batch.pixel[..n].iter().enumerate() {
            let i = i as usize;
            let out = &mut rgb[3 * i..3 * i + 3];
            for (o, mapped) in out.iter_mut().zip(&self.rgb) {
                *o = mapped[k];
            }
        }
    }

    /// [`barycentrics`] of every lane's pixel centre `(sx, sy)` in its winner's corners.
    #[inline(always)]
    fn barycentrics(
        &mut self,
        corners: &[[u32; 3]],
        screen: &[ScreenVertex],
        sx: &[f32; CHUNK],
        sy: &[f32; CHUNK],
    ) {
        for (k, c) in corners.iter().enumerate() {
            for j in 0..3 {
                let v = screen[c[j] as usize];
                self.hx[j][k] = v.hx;
                self.hy[j][k] = v.hy;
                self.w[j][k] = v.w;
            }
        }
        let (hx, hy, w) = (&self.hx, &self.hy, &self.w);
        for k in 0..CHUNK {
            // b_i = (p_(i+1) x p_(i+2)) . (sx, sy, 1), glam's cross and dot term by term.
            let b = |a: usize, c: usize| {
                let x = hy[a][k] * w[c][k] - hy[c][k] * w[a][k];
                let y = w[a][k] * hx[c][k] - w[c][k] * hx[a][k];
                let z = hx[a][k] * hy[c][k] - hx[c][k] * hy[a][k];
                x * sx[k] + y * sy[k] + z * 1.0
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
    /// (0 (0,0), 1 (1,0), 2 (1,1), 3 (0,1); triangles (0, 1, 2) for an even `slot`, (0, 2, 3)
    /// for an odd one).
    #[inline(always)]
    fn texel_coordinates(&mut self, slots: &[u32], tile_size: f32) {
        let mut odd = [0.0f32; CHUNK];
        for (o, &slot) in odd.iter_mut().zip(slots) {
            *o = (slot % 2) as f32;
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

    /// PTex: the footprints' half floats of lanes `k0..k0 + 8` as `f32` (F16C in the AVX2
    /// copy, the same values).
    #[inline(always)]
    fn widen_halves(&mut self, isa: Isa, k0: usize) {
        for (texel, halves) in self.texels.iter_mut().zip(&self.halves) {
            for (channel, halves) in texel.iter_mut().zip(halves) {
                let halves: &[u16; 8] = halves[k0..k0 + 8].try_into().expect("8 lanes");
                let channel: &mut [f32; 8] =
                    (&mut channel[k0..k0 + 8]).try_into().expect("8 lanes");
                if !isa.widen_halves(halves, channel) {
                    for (value, &h) in channel.iter_mut().zip(halves) {
                        *value = half_to_f32(h);
                    }
                }
            }
        }
    }

    /// Vertex colours: `round(sum b_i c_i)` clamped to 0..=255, per channel.
    #[inline(always)]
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
    #[inline(always)]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_compute_the_per_pixel_barycentrics_bit_for_bit() {
        // The per-pixel formula is the reference; corners from a fixed xorshift sequence over
        // many magnitudes and signs (behind-the-camera w too), some degenerate (repeated
        // corners: sum 0), and a chunk that is not full.
        let mut bits = crate::raster::tests::xorshift(0x2545_f491_4f6c_dd1du64);
        let mut next = || {
            let state = bits();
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
            let (mut sx, mut sy) = ([0.0; CHUNK], [0.0; CHUNK]);
            for (k, &i) in pixel.iter().enumerate() {
                sx[k] = (i % width) as f32 + 0.5;
                sy[k] = (16 * round + i / width) as f32 + 0.5;
            }
            lanes.barycentrics(&corners, &screen, &sx, &sy);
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
