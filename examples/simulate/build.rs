//! Generates the bar's solver into OUT_DIR, as a user's build script does.

fn main() {
    flexloop_codegen::mechanism("bar.toml").build();
}
