//! The per-sub-mesh adjacency table and the neighbour-aware addressing of texels outside a tile
//! (`docs/replica-format.md` 4.5).

/// Marks a missing neighbour in the adjacency table (the low 30 bits of an entry).
pub const ADJACENCY_INVALID: u32 = 0x3FFF_FFFF;

/// Number of bits the rotation is shifted by in an adjacency entry.
pub const ADJACENCY_ROTATION_SHIFT: u32 = 30;
/// Builds the adjacency table of one sub-mesh (`docs/replica-format.md` 4.5).
///
/// `faces[j]` is the `quads` index of the sub-mesh's face `j`. Entry `4 j + e` describes edge
/// `e` (corner `e` to corner `(e + 1) mod 4`) of face `j`:
/// `(rot << 30) | neighbour`, with `neighbour` the sub-mesh-local index of the other face on that
/// edge (for a non-manifold edge the last other face found in block order) or
/// [`ADJACENCY_INVALID`], and `rot = (e - e_neighbour + 2) & 3` when exactly two face edges share
/// the edge, otherwise 0. Edges are keyed by their unordered vertex pair; the sub-mesh's local
/// re-indexing of vertices is a bijection, so global indices give the same table.
#[must_use]
pub fn build_adjacency(quads: &[[u32; 4]], faces: &[u32]) -> Vec<u32> {
    // One record per (face, edge), in block order then edge order; a stable sort by edge key
    // keeps that order within each edge group.
    let mut records: Vec<(u64, u32, u8)> = Vec::with_capacity(faces.len() * 4);
    for (j, &face) in faces.iter().enumerate() {
        let Some(quad) = quads.get(face as usize) else {
            continue;
        };
        for e in 0..4u8 {
            let a = quad[usize::from(e)];
            let b = quad[(usize::from(e) + 1) % 4];
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            records.push((key, j as u32, e));
        }
    }
    records.sort_by_key(|r| r.0);
    let mut adjacency = vec![ADJACENCY_INVALID; faces.len() * 4];
    let mut start = 0;
    while start < records.len() {
        let key = records[start].0;
        let mut end = start + 1;
        while end < records.len() && records[end].0 == key {
            end += 1;
        }
        let group = &records[start..end];
        for &(_, j, e) in group {
            let Some(&(_, nj, ne)) = group.iter().rev().find(|r| r.1 != j) else {
                continue;
            };
            let rot = if group.len() == 2 {
                u32::from((e + 4 - ne + 2) & 3)
            } else {
                0
            };
            adjacency[j as usize * 4 + usize::from(e)] =
                (rot << ADJACENCY_ROTATION_SHIFT) | (nj & ADJACENCY_INVALID);
        }
        start = end;
    }
    adjacency
}

/// Where a texel fetch outside the tile ends up: the face it reads and the (unclamped) texel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResolvedTexel {
    /// Sub-mesh-local face id whose tile is read.
    pub face: u32,
    /// Texel coordinate within that tile, before the final clamp.
    pub x: i32,
    /// Texel coordinate within that tile, before the final clamp.
    pub y: i32,
}

/// Rotates a tile coordinate by `rot` quarter turns into the neighbour's frame.
#[must_use]
pub fn rotate_texel(x: i32, y: i32, rot: u32, tile_size: i32) -> (i32, i32) {
    let s1 = tile_size - 1;
    match rot & 3 {
        1 => (y, s1 - x),
        2 => (s1 - x, s1 - y),
        3 => (s1 - y, x),
        _ => (x, y),
    }
}

/// The neighbour-aware addressing of integer texel (x, y) of face `face`
/// (`docs/replica-format.md` 4.5, including the quirk of a missing diagonal neighbour).
#[must_use]
pub fn resolve_texel(
    adjacency: &[u32],
    face: u32,
    x: i32,
    y: i32,
    tile_size: i32,
) -> ResolvedTexel {
    let s = tile_size;
    let lookup = |f: u32, edge: u32| -> (Option<u32>, u32) {
        let entry = adjacency
            .get(f as usize * 4 + edge as usize)
            .copied()
            .unwrap_or(ADJACENCY_INVALID);
        let neighbour = entry & ADJACENCY_INVALID;
        let rot = entry >> ADJACENCY_ROTATION_SHIFT;
        ((neighbour != ADJACENCY_INVALID).then_some(neighbour), rot)
    };
    let original = ResolvedTexel { face, x, y };
    if y < 0 || y > s - 1 {
        let edge = if y < 0 { 0 } else { 2 };
        let (Some(neighbour), rot) = lookup(face, edge) else {
            return original;
        };
        let y = if y < 0 { y + s } else { y - s };
        if x > s - 1 || x < 0 {
            let (x, second_edge) = if x > s - 1 {
                (x - s, (1u32.wrapping_sub(rot)) & 3)
            } else {
                (x + s, (3u32.wrapping_sub(rot)) & 3)
            };
            let (x, y) = rotate_texel(x, y, rot, s);
            let (Some(diagonal), rot2) = lookup(neighbour, second_edge) else {
                // Quirk: p stays shifted and rotated, the face is the original one.
                return ResolvedTexel { face, x, y };
            };
            let (x, y) = rotate_texel(x, y, rot2, s);
            return ResolvedTexel {
                face: diagonal,
                x,
                y,
            };
        }
        let (x, y) = rotate_texel(x, y, rot, s);
        return ResolvedTexel {
            face: neighbour,
            x,
            y,
        };
    }
    if x < 0 || x > s - 1 {
        let edge = if x < 0 { 3 } else { 1 };
        let (Some(neighbour), rot) = lookup(face, edge) else {
            return original;
        };
        let x = if x < 0 { x + s } else { x - s };
        let (x, y) = rotate_texel(x, y, rot, s);
        return ResolvedTexel {
            face: neighbour,
            x,
            y,
        };
    }
    original
}
