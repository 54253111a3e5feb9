//! `flexloop`: check mechanism files, compute modal data, generate and
//! evaluate solvers.

fn main() -> std::process::ExitCode {
    flexloop::main()
}
