//! Spatial (Morton) order of primitives, so that consecutive primitives are close in space:
//! the basis of the culling ranges of the GPU renderer and the clusters of the CPU rasteriser.

/// Spreads the low 21 bits of `v` to every third bit.
fn spread_bits(v: u64) -> u64 {
    let mut x = v & 0x1F_FFFF;
    x = (x | (x << 32)) & 0x1F_0000_0000_FFFF;
    x = (x | (x << 16)) & 0x1F_0000_FF00_00FF;
    x = (x | (x << 8)) & 0x100F_00F0_0F00_F00F;
    x = (x | (x << 4)) & 0x10C3_0C30_C30C_30C3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// Indices `0..centroids.len()` sorted by the Morton code of the centroids (ties by index), so
/// consecutive primitives are close in space.
pub fn spatial_order(centroids: &[glam::Vec3]) -> Vec<u32> {
    let (lo, hi) = centroids.iter().fold(
        (
            glam::Vec3::splat(f32::INFINITY),
            glam::Vec3::splat(f32::NEG_INFINITY),
        ),
        |(lo, hi), &c| (lo.min(c), hi.max(c)),
    );
    let scale = (hi - lo).max(glam::Vec3::splat(1e-12));
    let max_cell = f64::from((1u32 << 21) - 1);
    let mut keyed: Vec<(u64, u32)> = centroids
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let t = ((c - lo) / scale).as_dvec3();
            let cell = |x: f64| {
                if x.is_finite() {
                    (x.clamp(0.0, 1.0) * max_cell) as u64
                } else {
                    0
                }
            };
            let code = spread_bits(cell(t.x))
                | (spread_bits(cell(t.y)) << 1)
                | (spread_bits(cell(t.z)) << 2);
            (code, i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}
