// Colour pass from per-vertex RGB8 colours (meshes without PTex textures).

struct Camera {
    clip_from_world: mat4x4<f32>,
    z_row: vec4<f32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec3<f32>,
}

@vertex
fn vs_main(@location(0) position_in_world: vec3<f32>, @location(1) color: vec4<f32>) -> VertexOutput {
    var out: VertexOutput;
    out.clip_position = camera.clip_from_world * vec4<f32>(position_in_world, 1.0);
    out.color = color.rgb;
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}
