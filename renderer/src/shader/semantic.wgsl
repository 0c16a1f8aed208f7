// Semantic pass: linear z-depth (metres) into R32Float and the instance id into R32Uint.
// Vertices are un-indexed (three per triangle), each carrying its triangle's instance id.

struct Camera {
    // Projection of Replica world points to clip space (OpenCV pinhole, reverse z).
    clip_from_world: mat4x4<f32>,
    // Third row of camera_from_world: z_camera = dot(z_row, vec4(p, 1)).
    z_row: vec4<f32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) depth_meters: f32,
    @location(1) @interpolate(flat) instance_id: u32,
}

@vertex
fn vs_main(@location(0) position_in_world: vec3<f32>, @location(1) instance_id: u32) -> VertexOutput {
    let p = vec4<f32>(position_in_world, 1.0);
    var out: VertexOutput;
    out.clip_position = camera.clip_from_world * p;
    out.depth_meters = dot(camera.z_row, p);
    out.instance_id = instance_id;
    return out;
}

struct FragmentOutput {
    @location(0) depth_meters: f32,
    @location(1) instance_id: u32,
}

@fragment
fn fs_main(in: VertexOutput) -> FragmentOutput {
    var out: FragmentOutput;
    out.depth_meters = in.depth_meters;
    out.instance_id = in.instance_id;
    return out;
}
