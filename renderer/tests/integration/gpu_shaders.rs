//! Every WGSL file of the renderer parses and validates with naga (no GPU needed).

use std::path::PathBuf;

use renderer::external::wgpu::naga;

fn validate(name: &str, source: &str) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
}

#[test]
fn every_wgsl_file_validates_with_naga() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/shader");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let source = std::fs::read_to_string(&path).unwrap();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            validate(&name, &source);
            names.push(name);
        }
    }
    names.sort();
    // Every file on disk is one the renderer compiles, and vice versa.
    let mut compiled: Vec<String> = renderer::gpu::SHADER_SOURCES
        .iter()
        .map(|(n, _)| (*n).to_owned())
        .collect();
    compiled.sort();
    assert_eq!(names, compiled);
    for (name, source) in renderer::gpu::SHADER_SOURCES {
        validate(name, source);
    }
}

#[test]
fn naga_rejects_a_broken_shader() {
    let broken = "@fragment fn fs_main() -> @location(0) vec4<f32> { return vec3<f32>(1.0); }";
    let module = naga::front::wgsl::parse_str(broken);
    let valid = module.map(|m| {
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&m)
        .is_ok()
    });
    assert!(!matches!(valid, Ok(true)));
}
