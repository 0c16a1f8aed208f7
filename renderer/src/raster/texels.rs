//! The PTex texels in the layout the CPU fetch reads, and the last step of the tone mapping
//! (`docs/cpu-renderer.md`, "PTex texels on the CPU").
//!
//! Every quad's `S x S` tile is stored with a ring of one texel around it, the ring's texels
//! resolved through the adjacency when the scene is prepared (`fetch_texel` of `ptex.wgsl`,
//! `docs/replica-format.md` 4.5). A bilinear footprint at `uv S - 1/2`, `uv` in `[0, 1]`, then
//! lies inside the padded tile: two runs of two texels, with no adjacency walk per pixel. The
//! tiles are kept in the colour mesh's drawing order (the rank of a quad), so that the pixels
//! of neighbouring triangles read neighbouring memory.

#![expect(
    clippy::inline_always,
    reason = "the fetch is compiled into the AVX2 copy of `isa.rs` only where inlined"
)]

use rayon::prelude::*;

use super::isa::{Isa, prefetch};
use crate::ptex::{PtexScene, ToneMapping, resolve_texel};

/// A bilinear footprint: texels 00, 10, 01, 11 as RGB half floats, and the weights `(fx, fy)`.
pub(crate) type Footprint = ([[u16; 3]; 4], [f32; 2]);

/// Where a bilinear footprint lies: its first texel's index in the padded tiles (`usize::MAX`
/// beyond the ring), its texel `(px, py)` 00 and its weights.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Located {
    first: usize,
    px: i32,
    py: i32,
    weights: [f32; 2],
}

impl Located {
    /// The bilinear weights `(fx, fy)`.
    #[inline(always)]
    pub(crate) fn weights(&self) -> [f32; 2] {
        self.weights
    }
}

/// Per sub-mesh, what footprints beyond the ring read.
#[derive(Clone, Debug)]
struct SubMesh {
    adjacency: Vec<u32>,
    /// Per face id, the rank of its quad.
    rank: Vec<u32>,
}

/// The PTex colour data of a scene for the CPU renderer.
#[derive(Clone, Debug)]
pub(crate) struct PtexTexels {
    tile_size: usize,
    /// `S + 2`, texels per side of a padded tile.
    side: usize,
    /// Per rank, `side x side` RGB half floats, rows top to bottom: texel `(x, y)` of the tile,
    /// `-1 <= x, y <= S`, at `(x + 1, y + 1)`.
    tiles: Vec<u16>,
    /// Per rank, (sub-mesh, face id).
    faces: Vec<(u32, u32)>,
    sub_meshes: Vec<SubMesh>,
    /// Per triangle in the order the shading reads them (the semantic mesh's drawing order for
    /// twin meshes, else the colour mesh's): its corners in the screen vertices the shading
    /// uses, and its slot (`2 rank + odd`). One read per pixel where there were two.
    pub records: Vec<[u32; 4]>,
    pub tone: ToneMapping,
    pub curve: ToneCurve,
}

impl PtexTexels {
    /// The texels of `ptex`'s quads, `quad_order[rank]` being the quad of each rank.
    pub(crate) fn new(ptex: &PtexScene, tone: ToneMapping, quad_order: &[u32]) -> Self {
        let s = ptex.tile_size as usize;
        let side = s + 2;
        let mut face_of_quad = vec![(0u32, 0u32); ptex.quads.len()];
        for (index, sub) in ptex.sub_meshes.iter().enumerate() {
            for (j, &quad) in sub.faces.iter().enumerate() {
                face_of_quad[quad as usize] = (index as u32, j as u32);
            }
        }
        let faces: Vec<(u32, u32)> = quad_order
            .iter()
            .map(|&quad| face_of_quad.get(quad as usize).copied().unwrap_or((0, 0)))
            .collect();
        let mut sub_meshes: Vec<SubMesh> = ptex
            .sub_meshes
            .iter()
            .map(|sub| SubMesh {
                adjacency: sub.adjacency.clone(),
                rank: vec![u32::MAX; sub.faces.len()],
            })
            .collect();
        for (rank, &(sub, face)) in faces.iter().enumerate() {
            if let Some(slot) = sub_meshes
                .get_mut(sub as usize)
                .and_then(|m| m.rank.get_mut(face as usize))
            {
                *slot = rank as u32;
            }
        }
        let mut tiles = vec![0u16; 3 * side * side * faces.len()];
        if s > 0 {
            tiles
                .par_chunks_mut(3 * side * side)
                .zip(&faces)
                .for_each(|(tile, &(sub, face))| {
                    let sub = &ptex.sub_meshes[sub as usize];
                    let si = s as i32;
                    for y in -1..=si {
                        for x in -1..=si {
                            // A texel inside the tile resolves to itself.
                            let r = resolve_texel(&sub.adjacency, face, x, y, si);
                            let r = (r.face, r.x.clamp(0, si - 1), r.y.clamp(0, si - 1));
                            let at = 3 * ((y + 1) as usize * side + (x + 1) as usize);
                            tile[at..at + 3].copy_from_slice(&atlas_texel(
                                ptex,
                                sub,
                                r.0,
                                r.1 as usize,
                                r.2 as usize,
                            ));
                        }
                    }
                });
        }
        Self {
            tile_size: s,
            side,
            tiles,
            faces,
            sub_meshes,
            records: Vec::new(),
            tone,
            curve: ToneCurve::new(tone.gamma_exponent),
        }
    }

    /// Texels per quad edge.
    pub(crate) fn tile_size(&self) -> usize {
        self.tile_size
    }

    /// Texel `(x, y)`, `0 <= x, y < S`, of the quad of rank `rank`.
    fn interior(&self, rank: usize, x: usize, y: usize) -> [u16; 3] {
        let i = 3 * ((rank * self.side + y + 1) * self.side + x + 1);
        match self.tiles.get(i..i + 3) {
            Some(t) => [t[0], t[1], t[2]],
            None => [0; 3],
        }
    }

    /// Where the bilinear footprint at `(qx, qy) = uv S - 1/2` (`fs_main` of `ptex.wgsl`) of
    /// the quad of rank `rank` lies.
    #[inline(always)]
    pub(crate) fn locate(&self, rank: usize, [qx, qy]: [f32; 2]) -> Located {
        let s = self.tile_size as i32;
        let sf = self.tile_size as f32;
        // floor without a libm call: inside the quad (uv in [0, 1]) the values are in
        // [-1/2, S - 1/2]; others (rounding at silhouettes) may fall beyond the ring.
        let floor = |q: f32| {
            if q > -1.0 && q < sf {
                (q + 1.0) as i32 - 1
            } else {
                q.floor() as i32
            }
        };
        let (px, py) = (floor(qx), floor(qy));
        let first = if px >= -1 && py >= -1 && px < s && py < s {
            3 * ((rank * self.side + (py + 1) as usize) * self.side) + 3 * (px + 1) as usize
        } else {
            usize::MAX
        };
        Located {
            first,
            px,
            py,
            weights: [qx - px as f32, qy - py as f32],
        }
    }

    /// Prefetches both rows of a footprint inside the ring (for [`Self::footprint`]).
    #[inline(always)]
    pub(crate) fn prefetch(&self, at: &Located) {
        if at.first != usize::MAX {
            prefetch(&self.tiles, at.first);
            prefetch(&self.tiles, at.first + 3 * self.side + 5);
        }
    }

    /// The footprint [`Self::locate`] found for the quad of rank `rank`: its four texels and
    /// the weights.
    #[inline(always)]
    pub(crate) fn footprint(&self, rank: usize, at: Located) -> Footprint {
        if at.first != usize::MAX {
            let (first, row) = (at.first, 3 * self.side);
            return match (
                self.tiles.get(first..first + 6),
                self.tiles.get(first + row..first + row + 6),
            ) {
                (Some(top), Some(bottom)) => (
                    [
                        [top[0], top[1], top[2]],
                        [top[3], top[4], top[5]],
                        [bottom[0], bottom[1], bottom[2]],
                        [bottom[3], bottom[4], bottom[5]],
                    ],
                    at.weights,
                ),
                _ => ([[0; 3]; 4], at.weights),
            };
        }
        let (px, py) = (at.px, at.py);
        let texel = |x: i32, y: i32| self.beyond_ring(rank, x, y);
        (
            [
                texel(px, py),
                texel(px + 1, py),
                texel(px, py + 1),
                texel(px + 1, py + 1),
            ],
            at.weights,
        )
    }

    /// The footprints of lanes `k0..k0 + 8` of `located`, widened to `f32` into
    /// `out[corner][channel][k0..k0 + 8]` by [`Isa::widen_footprints`] (lanes past the end of
    /// `located` read the first texels, and are not used); `false`, writing nothing, where
    /// that does not apply (the baseline, a footprint beyond the ring, the atlas's last
    /// texels): the caller then reads them by [`Self::footprint`].
    #[inline(always)]
    pub(crate) fn widen_footprints<const N: usize>(
        &self,
        isa: Isa,
        located: &[Located],
        k0: usize,
        out: &mut [[[f32; N]; 3]; 4],
    ) -> bool {
        let first = std::array::from_fn(|j| located.get(k0 + j).map_or(0, |at| at.first));
        isa.widen_footprints(&self.tiles, &first, 3 * self.side, out, k0)
    }

    /// Texel `(x, y)` of the quad of rank `rank` anywhere, through the adjacency: inside the
    /// tile itself, else `fetch_texel`'s neighbour, clamped into its tile.
    fn beyond_ring(&self, rank: usize, x: i32, y: i32) -> [u16; 3] {
        let s = self.tile_size as i32;
        if (0..s).contains(&x) && (0..s).contains(&y) {
            return self.interior(rank, x as usize, y as usize);
        }
        let Some(&(sub, face)) = self.faces.get(rank) else {
            return [0; 3];
        };
        let Some(sub) = self.sub_meshes.get(sub as usize) else {
            return [0; 3];
        };
        let r = resolve_texel(&sub.adjacency, face, x, y, s);
        match sub.rank.get(r.face as usize) {
            Some(&rank) if rank != u32::MAX => self.interior(
                rank as usize,
                r.x.clamp(0, s - 1) as usize,
                r.y.clamp(0, s - 1) as usize,
            ),
            _ => [0; 3],
        }
    }
}

/// Texel `(x, y)` of face id `face`'s tile in `sub`'s atlas (`docs/replica-format.md` 4.3);
/// black for a face beyond the sub-mesh or a tile row beyond the atlas.
fn atlas_texel(
    ptex: &PtexScene,
    sub: &crate::ptex::PtexSubMesh,
    face: u32,
    x: usize,
    y: usize,
) -> [u16; 3] {
    let s = ptex.tile_size as usize;
    let face = face as usize;
    if face >= sub.faces.len() {
        return [0; 3];
    }
    let per_row = sub.tiles_per_row(ptex.tile_size).max(1) as usize;
    let dim = sub.atlas.dim() as usize;
    let (ox, oy) = ((face % per_row) * s, (face / per_row) * s);
    let start = 3 * ((oy + y) * dim + ox);
    match sub.atlas.halves().get(start..start + 3 * s) {
        Some(row) => [row[3 * x], row[3 * x + 1], row[3 * x + 2]],
        None => [0; 3],
    }
}

/// `f16` bits to `f32`, exactly as `half::f16::to_f32` for every value but NaN (which stays a
/// NaN), without the 256 KB table it replaced (random reads of it missed the L1 cache); no
/// branches, so a loop over lanes vectorises.
#[inline(always)]
pub(crate) fn half_to_f32(h: u16) -> f32 {
    let h = u32::from(h);
    let sign = (h & 0x8000) << 16;
    let magnitude = h & 0x7fff;
    // Normal: exponent rebiased from 15 to 127, mantissa moved up by 13 bits.
    let normal = (magnitude << 13) + ((127 - 15) << 23);
    // Infinity and NaN keep an all-ones exponent.
    let special = (magnitude << 13) | 0x7f80_0000;
    // Subnormal (and zero): m 2^-24, exact in f32.
    let subnormal = (magnitude as f32 * f32::from_bits(0x3380_0000)).to_bits();
    let bits = if magnitude >= 0x7c00 {
        special
    } else if magnitude < 0x0400 {
        subnormal
    } else {
        normal
    };
    f32::from_bits(bits | sign)
}

/// Bits of an `f32` dropped to form a bucket of the tone curve: 8 mantissa bits are kept, so
/// 256 buckets per octave.
const BUCKET_SHIFT: u32 = 15;

/// The final `pow(c, gamma_exponent)`, `min(1)` and 8-bit rounding of the tone mapping as a
/// table of thresholds: the output is the number of thresholds `T_k <= c`,
/// `T_k = ((k + 1/2) / 255)^(1 / gamma_exponent)`, `k < 255`. The count is looked up per
/// bucket of `c`'s bit pattern (logarithmic: a bucket is 1/256 of an octave, narrower than the
/// gap between neighbouring thresholds for habitat's gamma), then finished with a fixed number
/// of compare-and-add steps, so without branches.
#[derive(Clone, Debug)]
pub(crate) struct ToneCurve {
    /// `T_0 .. T_254`, then NaN (never `<=`, so the count stops at 255).
    thresholds: [f32; 256],
    /// Index 0: below the first bucket (count 0); then per bucket from `first_bucket` the count
    /// of thresholds at or below its lowest value; last: above every threshold (255). As
    /// `u32`, the element [`Isa::tone_counts`] gathers.
    start: Vec<u32>,
    first_bucket: u32,
    /// Most thresholds strictly inside one bucket: the steps that finish the count.
    steps: usize,
    /// `gamma_exponent`, when the thresholds are not positive and increasing (an exponent
    /// <= 0 or not finite): the formula is evaluated instead.
    direct: Option<f32>,
}

impl ToneCurve {
    pub(crate) fn new(gamma_exponent: f32) -> Self {
        let inverse = 1.0 / f64::from(gamma_exponent);
        let mut thresholds = [f32::NAN; 256];
        for (k, t) in thresholds.iter_mut().take(255).enumerate() {
            *t = ((k as f64 + 0.5) / 255.0).powf(inverse) as f32;
        }
        let usable = thresholds[..255].iter().all(|t| t.is_finite() && *t > 0.0)
            && thresholds[..255].windows(2).all(|w| w[0] <= w[1]);
        if !usable {
            return Self {
                thresholds,
                start: vec![0, 255],
                first_bucket: u32::MAX,
                steps: 0,
                direct: Some(gamma_exponent),
            };
        }
        let bucket = |t: f32| t.to_bits() >> BUCKET_SHIFT;
        let lowest = |b: u32| f32::from_bits(b << BUCKET_SHIFT);
        let first_bucket = bucket(thresholds[0]);
        let last_bucket = bucket(thresholds[254]);
        let count_at_most = |c: f32| thresholds[..255].partition_point(|&t| t <= c);
        let mut start = Vec::with_capacity((last_bucket - first_bucket) as usize + 3);
        start.push(0);
        let mut steps = 0;
        for b in first_bucket..=last_bucket {
            let (lo, hi) = (lowest(b), lowest(b + 1));
            let below = count_at_most(lo);
            let inside = thresholds[..255]
                .iter()
                .filter(|&&t| t > lo && t < hi)
                .count();
            steps = steps.max(inside);
            start.push(below as u32);
        }
        start.push(255);
        Self {
            thresholds,
            start,
            first_bucket,
            steps,
            direct: None,
        }
    }

    /// [`Self::map`] of eight values at once by [`Isa::tone_counts`] (AVX2 gathers);
    /// `None`, computing nothing, in the baseline or for an exponent evaluated by the formula.
    #[inline(always)]
    pub(crate) fn map_eight(&self, isa: Isa, c: &[f32; 8]) -> Option<[u8; 8]> {
        if self.direct.is_some() {
            return None;
        }
        let counts = isa.tone_counts(
            &self.start,
            &self.thresholds,
            self.first_bucket,
            self.steps,
            c,
        )?;
        Some(counts.map(|k| k as u8))
    }

    /// `round(255 min(1, c^g))` for `c > 0`, 0 otherwise (NaN included).
    #[inline(always)]
    pub(crate) fn map(&self, c: f32) -> u8 {
        if let Some(g) = self.direct {
            return if c > 0.0 {
                (c.powf(g).min(1.0) * 255.0).round() as u8
            } else {
                0
            };
        }
        let last = self.start.len() - 1;
        let index = ((c.to_bits() >> BUCKET_SHIFT) + 1)
            .saturating_sub(self.first_bucket)
            .min(last as u32) as usize;
        let mut k = self.start[index] as usize;
        for _ in 0..self.steps {
            k += usize::from(c >= self.thresholds[k & 255]);
        }
        if c > 0.0 { k.min(255) as u8 } else { 0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ptex::{PtexAtlas, PtexScene};
    use glam::Vec3;

    /// An `n x n` grid of quads on shared vertices, quad `(i, j)`'s corners rotated by
    /// `(i + 2 j) mod 4` (every adjacency rotation), in two sub-meshes (the left columns and
    /// the rest, so that edges between them and the grid's border have no neighbour), with
    /// texels numbered apart.
    fn grid_scene(n: u32, tile: u32) -> PtexScene {
        let at = |i: u32, j: u32| j * (n + 1) + i;
        let positions = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| Vec3::new(i as f32, j as f32, 0.0)))
            .collect();
        let quads: Vec<[u32; 4]> = (0..n * n)
            .map(|q| {
                let (i, j) = (q % n, q / n);
                let mut c = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                c.rotate_left(((i + 2 * j) % 4) as usize);
                c
            })
            .collect();
        let blocks: Vec<Vec<u32>> = vec![
            (0..n * n).filter(|q| q % n < 2).collect(),
            (0..n * n).rev().filter(|q| q % n >= 2).collect(),
        ];
        let atlases = blocks
            .iter()
            .map(|block| {
                let dim = tile * (block.len() as f64).sqrt().ceil() as u32;
                let halves = (0..3 * dim * dim)
                    .map(|i| half::f16::from_f32(i as f32 / 64.0).to_bits())
                    .collect();
                PtexAtlas::from_halves(dim, halves).expect("atlas")
            })
            .collect();
        PtexScene::new(positions, quads, tile, blocks, atlases).expect("ptex scene")
    }

    #[test]
    fn padded_footprints_are_fetch_texel_of_every_corner() {
        // The reference is `fetch_texel` of ptex.wgsl written per texel (docs/replica-format.md
        // 4.5): a texel inside the tile is read from the atlas; one outside is resolved through
        // the adjacency (`resolve_texel`), clamped into the tile found, and read from there.
        // Every footprint origin from -2 to S (so both the ring and beyond it) of every quad,
        // with the ranks in an order that is not the file's.
        for tile in [1u32, 2, 4] {
            let ptex = grid_scene(6, tile);
            let quad_order: Vec<u32> = (0..ptex.quads.len() as u32).rev().collect();
            let texels = PtexTexels::new(&ptex, ToneMapping::HABITAT, &quad_order);
            let s = tile as i32;
            let mut beyond_ring = 0;
            let neighbours = std::cell::Cell::new(0);
            for (rank, &quad) in quad_order.iter().enumerate() {
                let (sub_index, sub) = ptex
                    .sub_meshes
                    .iter()
                    .enumerate()
                    .find(|(_, sub)| sub.faces.contains(&quad))
                    .expect("a sub-mesh");
                let face = sub.faces.iter().position(|&f| f == quad).expect("face") as u32;
                let read = |face: u32, x: i32, y: i32| {
                    let per_row = sub.tiles_per_row(tile);
                    let (ox, oy) = ((face % per_row) * tile, (face / per_row) * tile);
                    sub.atlas.texel_bits(ox + x as u32, oy + y as u32)
                };
                let want = |x: i32, y: i32| {
                    if (0..s).contains(&x) && (0..s).contains(&y) {
                        return read(face, x, y);
                    }
                    let r = resolve_texel(&sub.adjacency, face, x, y, s);
                    if r.face as usize >= sub.faces.len() {
                        return [0; 3];
                    }
                    neighbours.set(neighbours.get() + usize::from(r.face != face));
                    read(r.face, r.x.clamp(0, s - 1), r.y.clamp(0, s - 1))
                };
                for py in -2..=s {
                    for px in -2..=s {
                        let q = [px as f32 + 0.25, py as f32 + 0.75];
                        let at = texels.locate(rank, q);
                        beyond_ring += usize::from(at.first == usize::MAX);
                        let (got, weights) = texels.footprint(rank, at);
                        let expected = [
                            want(px, py),
                            want(px + 1, py),
                            want(px, py + 1),
                            want(px + 1, py + 1),
                        ];
                        assert_eq!(
                            got, expected,
                            "tile {tile}, sub-mesh {sub_index}, face {face}, origin ({px}, {py})"
                        );
                        assert_eq!(weights, [0.25, 0.75]);
                    }
                }
            }
            assert!(beyond_ring > 0, "tile {tile}: the general path ran");
            assert!(
                neighbours.get() > 100,
                "tile {tile}: texels of neighbours were read"
            );
        }
    }

    #[test]
    fn half_to_f32_is_the_half_crates_conversion() {
        // The reference is `half::f16::to_f32`, for all 65,536 bit patterns.
        for h in 0..=u16::MAX {
            assert_widened_as_the_half_crate(h, half_to_f32(h));
        }
    }

    /// `got`, the `f32` of half-float bits `h`, is `half::f16::to_f32`'s value bit for bit, or
    /// a NaN where that is one.
    fn assert_widened_as_the_half_crate(h: u16, got: f32) {
        let want = half::f16::from_bits(h).to_f32();
        if want.is_nan() {
            assert!(got.is_nan(), "{h:#06x}");
        } else {
            assert_eq!(got.to_bits(), want.to_bits(), "{h:#06x}");
        }
    }

    #[test]
    fn the_instruction_sets_widen_halves_as_the_half_crate() {
        // The reference is `half::f16::to_f32`, for all 65,536 bit patterns, through
        // `Isa::widen_halves` in 32-lane chunks: F16C where the CPU has the AVX2 copy (on this
        // machine it has), nothing written and `false` in the baseline.
        use crate::raster::isa::Isa;
        let detected = Isa::detect();
        let halves: Vec<u16> = (0..=u16::MAX).collect();
        for isa in [Isa::BASELINE, detected] {
            for chunk in halves.chunks_exact(32) {
                let chunk: &[u16; 32] = chunk.try_into().unwrap();
                let mut out = [-1.0f32; 32];
                let widened = isa.widen_halves(chunk, &mut out);
                assert_eq!(widened, isa != Isa::BASELINE, "{isa:?}");
                if !widened {
                    assert!(out.iter().all(|&v| v == -1.0), "nothing written");
                    continue;
                }
                for (&h, &got) in chunk.iter().zip(&out) {
                    assert_widened_as_the_half_crate(h, got);
                }
            }
        }
    }

    #[test]
    fn footprints_in_lanes_are_the_footprints_one_by_one() {
        // The reference is `footprint` with `half_to_f32`, lane by lane. Every footprint origin
        // of every quad of the grid scenes (inside, on and beyond the ring), in groups of eight
        // taken with a stride so that neighbouring lanes read unrelated tiles; the atlas's last
        // footprint (whose 8-half loads would run past the end) and the beyond-ring ones must
        // make their group fall back; then the footprints inside the ring alone, in the same
        // order. With lanes past a short group's end (`located` shorter than the group).
        use crate::raster::isa::Isa;
        let detected = Isa::detect();
        let mut counts = [0usize; 2];
        for tile in [1u32, 2, 4] {
            let ptex = grid_scene(6, tile);
            let quad_order: Vec<u32> = (0..ptex.quads.len() as u32).collect();
            let texels = PtexTexels::new(&ptex, ToneMapping::HABITAT, &quad_order);
            let s = tile as i32;
            let mut all: Vec<(usize, Located)> = Vec::new();
            for rank in 0..quad_order.len() {
                for py in -2..=s {
                    for px in -2..=s {
                        let q = [px as f32 + 0.25, py as f32 + 0.75];
                        all.push((rank, texels.locate(rank, q)));
                    }
                }
            }
            let last = texels.locate(quad_order.len() - 1, [s as f32 - 0.75, s as f32 - 0.75]);
            let stride = 37;
            let order: Vec<usize> = (0..all.len()).map(|i| i * stride % all.len()).collect();
            let mut groups: Vec<Vec<(usize, Located)>> = order
                .chunks(8)
                .map(|g| g.iter().map(|&i| all[i]).collect())
                .collect();
            let inside: Vec<(usize, Located)> = order
                .iter()
                .map(|&i| all[i])
                .filter(|(_, at)| at.first != usize::MAX)
                .collect();
            groups.extend(inside.chunks(8).map(<[_]>::to_vec));
            groups.push(vec![all[0], (quad_order.len() - 1, last)]);
            for group in &groups {
                let located: Vec<Located> = group.iter().map(|&(_, at)| at).collect();
                for isa in [Isa::BASELINE, detected] {
                    let mut out = [[[-1.0f32; 16]; 3]; 4];
                    let widened =
                        texels.widen_footprints(isa, &located, 8, &mut [[[0.0; 8]; 3]; 4]);
                    assert!(!widened, "lanes 8.. are past an array of 8");
                    let widened = texels.widen_footprints(isa, &located, 0, &mut out);
                    let fits = located.iter().all(|at| {
                        at.first != usize::MAX
                            && at.first + 3 * texels.side + 8 <= texels.tiles.len()
                    });
                    assert_eq!(widened, isa != Isa::BASELINE && fits, "{isa:?}");
                    if !widened {
                        assert!(out.iter().flatten().flatten().all(|&v| v == -1.0));
                        continue;
                    }
                    counts[usize::from(isa == Isa::BASELINE)] += 1;
                    for (j, &(rank, at)) in group.iter().enumerate() {
                        let (want, _) = texels.footprint(rank, at);
                        for (corner, texel) in want.iter().enumerate() {
                            for (channel, &h) in texel.iter().enumerate() {
                                let got = out[corner][channel][j];
                                assert_widened_as_the_half_crate(h, got);
                            }
                        }
                    }
                    assert!(
                        out.iter()
                            .flatten()
                            .all(|lanes| lanes[8..].iter().all(|&v| v == -1.0))
                    );
                }
            }
            assert!(!texels.widen_footprints(detected, &[last], 0, &mut [[[0.0; 8]; 3]; 4]));
        }
        assert_eq!(counts[1], 0, "the baseline never widens in lanes");
        if detected != Isa::BASELINE {
            assert!(counts[0] > 100, "{counts:?}");
        }
    }

    #[test]
    fn tone_curve_counts_the_thresholds_at_or_below_c() {
        // The reference is the definition: the number of thresholds T_k <= c (a binary search
        // over them), at every threshold and 64 bit patterns either side, and at every 4099th
        // positive bit pattern below 2 (so every bucket, both ends and beyond).
        for g in [ToneMapping::HABITAT.gamma_exponent, 1.0, 1.0 / 2.2, 3.0] {
            let curve = ToneCurve::new(g);
            assert!(curve.direct.is_none(), "gamma {g}");
            let want = |c: f32| {
                if c > 0.0 {
                    curve.thresholds[..255].partition_point(|&t| t <= c) as u8
                } else {
                    0
                }
            };
            let check = |bits: u32| {
                let c = f32::from_bits(bits);
                assert_eq!(curve.map(c), want(c), "gamma {g}, c {c:e}");
            };
            for t in &curve.thresholds[..255] {
                for d in -64i64..=64 {
                    check((i64::from(t.to_bits()) + d) as u32);
                }
            }
            for bits in (0..0x4000_0000u32).step_by(4099) {
                check(bits);
            }
            assert!(curve.steps <= 3, "gamma {g}: {} steps", curve.steps);
        }
        // Habitat's curve: a bucket is narrower than any gap between thresholds.
        assert_eq!(ToneCurve::new(ToneMapping::HABITAT.gamma_exponent).steps, 1);
    }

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
        for (c, want) in [
            (-1.0, 0),
            (-0.0, 0),
            (f32::NAN, 0),
            (1e-30, 0),
            (1e9, 255),
            (f32::INFINITY, 255),
            (f32::NEG_INFINITY, 0),
        ] {
            assert_eq!(curve.map(c), want, "{c}");
        }
    }

    #[test]
    fn tone_curve_in_lanes_is_map_value_by_value() {
        // The reference is `map`. Every 1021st f32 bit pattern (both signs, NaNs, infinities,
        // subnormals), every threshold and its neighbours one ulp away, for habitat's exponent,
        // one with more steps per bucket (8) and one evaluated by the formula (-1: `None`).
        use crate::raster::isa::Isa;
        let detected = Isa::detect();
        for g in [ToneMapping::HABITAT.gamma_exponent, 8.0, -1.0] {
            let curve = ToneCurve::new(g);
            let mut values: Vec<f32> = (0..=u32::MAX / 1021)
                .map(|i| f32::from_bits(i * 1021))
                .collect();
            for t in curve.thresholds.iter().take(255) {
                values.extend([t.next_down(), *t, t.next_up()]);
            }
            values.extend([0.0, -0.0, 1.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
            let mut compared = 0usize;
            for chunk in values.chunks_exact(8) {
                let c: &[f32; 8] = chunk.try_into().unwrap();
                assert_eq!(curve.map_eight(Isa::BASELINE, c), None);
                let Some(got) = curve.map_eight(detected, c) else {
                    assert!(detected == Isa::BASELINE || curve.direct.is_some());
                    continue;
                };
                for (&v, got) in c.iter().zip(got) {
                    assert_eq!(
                        got,
                        curve.map(v),
                        "gamma exponent {g}, {v:e} ({:#x})",
                        v.to_bits()
                    );
                }
                compared += 1;
            }
            if detected != Isa::BASELINE && curve.direct.is_none() {
                assert!(compared > 500_000, "{compared}");
                assert!(curve.steps >= 1);
            }
        }
    }

    #[test]
    fn tone_curve_of_an_unusable_exponent_is_the_formula() {
        // An exponent <= 0 gives thresholds that are not increasing: the formula, by hand.
        let curve = ToneCurve::new(-1.0);
        assert!(curve.direct.is_some());
        assert_eq!(curve.map(0.5), 255); // 0.5^-1 = 2, min 1
        assert_eq!(curve.map(2.0), 128); // 2^-1 = 0.5, 127.5 rounds to 128
        assert_eq!(curve.map(0.0), 0);
    }
}
