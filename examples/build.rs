//! Generates the arm's solver into OUT_DIR, as a user's build script does.

fn main() {
    flexloop_codegen::mechanism("mechanisms/arm.toml").build();
}
