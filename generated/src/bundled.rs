//! Finding a bundled solver at run time: a program that has loaded a
//! mechanism file (the `flexloop` command) asks for the compiled solver that
//! file generates, and gets it, with its compile-time sizes, in a visitor.

use flexloop_runtime::compiled::Visit;

/// Runs `visitor` on the bundled solver whose `DIGEST` equals `digest` (the
/// `flexloop_codegen::Generated::digest` of a mechanism file), or gives the
/// visitor back when no bundled solver is generated from that file.
pub fn find<V: Visit>(digest: u64, visitor: V) -> Result<V::Output, V> {
    super::visit_digest(digest, visitor)
}

/// The names of the bundled mechanisms.
pub fn names() -> &'static [&'static str] {
    super::NAMES
}
