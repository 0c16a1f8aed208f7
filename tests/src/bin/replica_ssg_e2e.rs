//! The `replica-ssg` program ([`replica_ssg::main`]) built inside this package, so that the
//! end-to-end tests can run the real binary through `CARGO_BIN_EXE_replica-ssg-e2e` (Cargo
//! gives a test only the binaries of its own package).

fn main() -> std::process::ExitCode {
    replica_ssg::main()
}
