// Colour pass from PTex atlases (docs/replica-format.md section 4).
//
// Each quad is four vertices (corners in file order, each carrying the quad's face id j within
// its sub-mesh) drawn with indices (0,1,2, 0,2,3), so vertex_index % 4 is the corner. The atlas is
// re-packed on upload into a 2D array: face j's tile is at tile column j % tiles_per_row and
// tile row r = j / tiles_per_row, stored in layer r / rows_per_layer at row r % rows_per_layer.

struct Camera {
    clip_from_world: mat4x4<f32>,
    z_row: vec4<f32>,
}

struct PtexParams {
    _reserved: u32,
    tile_size: u32,
    tiles_per_row: u32,
    rows_per_layer: u32,
    exposure: f32,
    gamma_exponent: f32,
    saturation: f32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> params: PtexParams;
@group(1) @binding(1) var atlas: texture_2d_array<f32>;
@group(1) @binding(2) var<storage, read> adjacency: array<u32>;

const FACE_MASK: u32 = 0x3FFFFFFFu;

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) face: u32,
}

@vertex
fn vs_main(
    @builtin(vertex_index) vertex_index: u32,
    @location(0) position_in_world: vec3<f32>,
    @location(1) face: u32,
) -> VertexOutput {
    let corner = vertex_index & 3u;
    var out: VertexOutput;
    out.clip_position = camera.clip_from_world * vec4<f32>(position_in_world, 1.0);
    // Corner 0 (0,0), 1 (1,0), 2 (1,1), 3 (0,1).
    out.uv = vec2<f32>(f32(corner == 1u || corner == 2u), f32(corner >= 2u));
    out.face = face;
    return out;
}

fn rotate_texel(p: vec2<i32>, rot: u32, s: i32) -> vec2<i32> {
    switch rot {
        case 1u: { return vec2<i32>(p.y, s - 1 - p.x); }
        case 2u: { return vec2<i32>(s - 1 - p.x, s - 1 - p.y); }
        case 3u: { return vec2<i32>(s - 1 - p.y, p.x); }
        default: { return p; }
    }
}

// Neighbour entry of (face, edge): x = neighbour face (FACE_MASK when none), y = rotation.
fn neighbour(face: u32, edge: u32) -> vec2<u32> {
    let entry = adjacency[face * 4u + edge];
    return vec2<u32>(entry & FACE_MASK, entry >> 30u);
}

// Resolves texel p of face `face` (possibly outside the tile) to (x, y, face), unclamped.
fn resolve_texel(face: u32, p_in: vec2<i32>, s: i32) -> vec3<i32> {
    var p = p_in;
    let original = vec3<i32>(p_in, i32(face));
    if p.y < 0 || p.y > s - 1 {
        let first = neighbour(face, select(2u, 0u, p.y < 0));
        if first.x == FACE_MASK {
            return original;
        }
        p.y = select(p.y - s, p.y + s, p.y < 0);
        if p.x > s - 1 || p.x < 0 {
            var second_edge: u32;
            if p.x > s - 1 {
                p.x = p.x - s;
                second_edge = (1u - first.y) & 3u;
            } else {
                p.x = p.x + s;
                second_edge = (3u - first.y) & 3u;
            }
            p = rotate_texel(p, first.y, s);
            let second = neighbour(first.x, second_edge);
            if second.x == FACE_MASK {
                // Quirk kept from habitat: shifted, rotated p on the original face.
                return vec3<i32>(p, i32(face));
            }
            return vec3<i32>(rotate_texel(p, second.y, s), i32(second.x));
        }
        return vec3<i32>(rotate_texel(p, first.y, s), i32(first.x));
    }
    if p.x < 0 || p.x > s - 1 {
        let first = neighbour(face, select(1u, 3u, p.x < 0));
        if first.x == FACE_MASK {
            return original;
        }
        p.x = select(p.x - s, p.x + s, p.x < 0);
        return vec3<i32>(rotate_texel(p, first.y, s), i32(first.x));
    }
    return original;
}

// Texel q (inside the tile) of face f.
fn load_tile_texel(f: u32, q: vec2<i32>) -> vec3<f32> {
    let s = i32(params.tile_size);
    let tile_row = f / params.tiles_per_row;
    let column = f % params.tiles_per_row;
    let layer = tile_row / params.rows_per_layer;
    let row_in_layer = tile_row % params.rows_per_layer;
    let texel = vec2<i32>(i32(column) * s, i32(row_in_layer) * s) + q;
    return textureLoad(atlas, texel, i32(layer), 0).rgb;
}

fn fetch_texel(face: u32, p: vec2<i32>) -> vec3<f32> {
    let s = i32(params.tile_size);
    let r = resolve_texel(face, p, s);
    let q = clamp(r.xy, vec2<i32>(0), vec2<i32>(s - 1));
    return load_tile_texel(u32(r.z), q);
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let q = in.uv * f32(params.tile_size) - vec2<f32>(0.5);
    let i = floor(q);
    let f = q - i;
    let p = vec2<i32>(i);
    let s = i32(params.tile_size);
    var t00: vec3<f32>;
    var t10: vec3<f32>;
    var t01: vec3<f32>;
    var t11: vec3<f32>;
    if all(p >= vec2<i32>(0)) && all(p <= vec2<i32>(s - 2)) {
        // Fast path: the 2 x 2 footprint is inside the tile (same result as fetch_texel).
        t00 = load_tile_texel(in.face, p);
        t10 = load_tile_texel(in.face, p + vec2<i32>(1, 0));
        t01 = load_tile_texel(in.face, p + vec2<i32>(0, 1));
        t11 = load_tile_texel(in.face, p + vec2<i32>(1, 1));
    } else {
        t00 = fetch_texel(in.face, p);
        t10 = fetch_texel(in.face, p + vec2<i32>(1, 0));
        t01 = fetch_texel(in.face, p + vec2<i32>(0, 1));
        t11 = fetch_texel(in.face, p + vec2<i32>(1, 1));
    }
    let texel = mix(mix(t00, t10, f.x), mix(t01, t11, f.x), f.y);
    // Tone mapping (docs/replica-format.md 4.6): exposure, saturation, clamp at 0, pow.
    let c = texel * params.exposure;
    let luminance = sqrt(dot(c * c, vec3<f32>(0.299, 0.587, 0.114)));
    let saturated = vec3<f32>(luminance) + (c - vec3<f32>(luminance)) * params.saturation;
    let positive = max(saturated, vec3<f32>(0.0));
    let mapped = select(vec3<f32>(0.0), pow(positive, vec3<f32>(params.gamma_exponent)), positive > vec3<f32>(0.0));
    return vec4<f32>(min(mapped, vec3<f32>(1.0)), 1.0);
}
