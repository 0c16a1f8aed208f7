//! The renderer's integration tests, one binary (each test binary links wgpu): mesh loading,
//! trajectories, and (with the `gpu` feature) the shaders and the headless renderer.

#[cfg(feature = "gpu")]
mod gpu_render;
#[cfg(feature = "gpu")]
mod gpu_shaders;
mod mesh_gltf_obj;
mod mesh_malformed;
mod mesh_replica_ply;
mod trajectory_math;
mod trajectory_published;
