//! CPU mesh loading: Replica PLY, glTF 2.0 and OBJ, all into [`CpuMesh`].

mod cpu_mesh;

pub use cpu_mesh::CpuMesh;
