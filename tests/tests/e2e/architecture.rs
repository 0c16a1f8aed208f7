//! The architecture's guard rails (ARCHITECTURE.md, "Guard rails"), read from the source text of
//! every member crate of the workspace: no import circle between the files of a crate
//! (`workspace_tests::module_graph`), and no source file under `<crate>/src/` over
//! [`MAX_LINES`] lines but the exceptions listed with their reason.

use std::path::{Path, PathBuf};

use workspace_tests::module_graph::{ModuleGraph, crate_sources, rust_files};

/// The most lines of a source file (ARCHITECTURE.md: "no source file over about 900 lines
/// outside tests and data tables").
const MAX_LINES: usize = 900;

/// Source files allowed over [`MAX_LINES`] lines (path from the workspace root), each with its
/// reason. Unit tests in `tests.rs` files are test code and are not counted.
const LONG_FILES: &[(&str, &str)] = &[];

/// Circles still allowed, each with its reason: (crate, module path prefix of every module of the
/// circle, reason). [`allowed_circles_are_still_there`] fails once one is gone.
const ALLOWED_CIRCLES: &[(&str, &str, &str)] = &[];

fn allowed(member: &str, circle: &[String]) -> bool {
    ALLOWED_CIRCLES.iter().any(|(krate, prefix, _)| {
        *krate == member
            && circle
                .iter()
                .all(|m| m == prefix || m.starts_with(&format!("{prefix}::")))
    })
}

fn workspace_root() -> PathBuf {
    workspace_tests::tests_dir().join("..")
}

/// The member crates of the root `Cargo.toml` (`members = [...]`).
fn members() -> Vec<String> {
    let manifest = workspace_root().join("Cargo.toml");
    let text = std::fs::read_to_string(&manifest).expect("the root Cargo.toml");
    let start = text.find("members = [").expect("a members list") + "members = [".len();
    let end = start
        + text[start..]
            .find(']')
            .expect("the end of the members list");
    let members: Vec<String> = text[start..end]
        .split(',')
        .map(|m| m.trim().trim_matches('"').to_owned())
        .filter(|m| !m.is_empty())
        .collect();
    assert!(
        members.len() >= 5,
        "members of {}: {members:?}",
        manifest.display()
    );
    members
}

/// Every member crate's name (as in `members`) with its module graph.
fn graphs() -> Vec<(String, ModuleGraph)> {
    members()
        .into_iter()
        .map(|member| {
            let src = workspace_root().join(&member).join("src");
            let files = crate_sources(&src).expect("the crate's sources");
            assert!(!files.is_empty(), "no source files in {}", src.display());
            let graph = ModuleGraph::build(&files);
            (member, graph)
        })
        .collect()
}

#[test]
fn no_crate_has_an_import_circle() {
    let mut found = Vec::new();
    for (member, graph) in graphs() {
        for circle in graph.circles() {
            if allowed(&member, &circle) {
                continue;
            }
            let edges: Vec<String> = graph
                .edge_names()
                .into_iter()
                .filter(|edge| {
                    let (from, to) = edge.split_once(" -> ").unwrap_or_default();
                    circle.iter().any(|m| m == from) && circle.iter().any(|m| m == to)
                })
                .collect();
            found.push(format!(
                "{member}: {} ({})",
                circle.join(", "),
                edges.join("; ")
            ));
        }
    }
    assert!(
        found.is_empty(),
        "import circles (ARCHITECTURE.md, guard rails):\n{}",
        found.join("\n")
    );
}

#[test]
fn allowed_circles_are_still_there() {
    let graphs = graphs();
    for (krate, prefix, _) in ALLOWED_CIRCLES {
        let still = graphs
            .iter()
            .filter(|(member, _)| member == krate)
            .any(|(member, graph)| graph.circles().iter().any(|c| allowed(member, c)));
        assert!(
            still,
            "{krate}: no circle under {prefix} any more: remove it from ALLOWED_CIRCLES"
        );
    }
}

fn line_count(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .expect("a readable source file")
        .lines()
        .count()
}

#[test]
fn no_source_file_is_over_the_line_limit() {
    let root = workspace_root();
    let mut long = Vec::new();
    for member in members() {
        for path in rust_files(&root.join(&member).join("src")).expect("the crate's sources") {
            let relative = path.strip_prefix(&root).unwrap_or(&path);
            let name = relative.to_string_lossy().replace('\\', "/");
            if path.file_name().is_some_and(|n| n == "tests.rs")
                || LONG_FILES.iter().any(|(file, _)| *file == name)
            {
                continue;
            }
            let lines = line_count(&path);
            if lines > MAX_LINES {
                long.push(format!("{name}: {lines} lines"));
            }
        }
    }
    assert!(
        long.is_empty(),
        "source files over {MAX_LINES} lines (split them along a seam, or list them in \
         LONG_FILES with the reason):\n{}",
        long.join("\n")
    );
}

#[test]
fn the_listed_long_files_exist_and_are_long() {
    for (file, reason) in LONG_FILES {
        let lines = line_count(&workspace_root().join(file));
        assert!(
            lines > MAX_LINES && !reason.is_empty(),
            "{file} ({lines} lines) need not be in LONG_FILES"
        );
    }
}
