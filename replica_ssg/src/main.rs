//! `replica-ssg`: builds, validates and evaluates ReplicaSSG datasets (the program is
//! [`replica_ssg::main`]).

fn main() -> std::process::ExitCode {
    replica_ssg::main()
}
