//! No input makes the loader panic: seeded mutations of every valid and
//! invalid mechanism file either load or return diagnostics.

use flexloop_model::load_str;
use std::path::Path;

/// xorshift64*: a small deterministic generator, so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const TOKENS: [&str; 22] = [
    "=",
    "[",
    "]",
    "{",
    "}",
    "\"",
    ",",
    ".",
    "\n",
    "nan",
    "inf",
    "-1",
    "0",
    "1e308",
    "-0.0",
    "1e-320",
    "[[joint]]",
    "[[loop]]",
    "ground",
    "origin",
    "kind = \"free\"",
    "modes = 9",
];

fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(3) {
        let at = rng.below(s.len() + 1);
        match rng.below(4) {
            0 => s.truncate(at),
            1 => {
                let end = (at + 1 + rng.below(12)).min(s.len());
                s.drain(at.min(end)..end);
            }
            2 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                s.splice(at..at, t.chars());
            }
            _ => {
                // Replace the number nearest `at` by an extreme value.
                let start = (at..s.len()).find(|&i| s[i].is_ascii_digit()).unwrap_or(s.len());
                let end = (start..s.len())
                    .find(|&i| !(s[i].is_ascii_alphanumeric() || s[i] == '.' || s[i] == '-'))
                    .unwrap_or(s.len());
                let t = ["0", "-1e300", "1e300", "nan", "-0", "3", "-3"][rng.below(7)];
                s.splice(start..end, t.chars());
            }
        }
    }
    s.into_iter().collect()
}

fn inputs() -> Vec<(std::path::PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in [root.join("../mechanisms"), root.join("tests/data/invalid")] {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(&p).unwrap();
                out.push((p, text));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn mutated_files_never_panic() {
    let seed = 0x5eed_f1e7_100b;
    let mut rng = Rng(seed);
    let files = inputs();
    // 30 mutants per file: about 2000 loads, a few seconds.
    for (path, text) in &files {
        for i in 0..30 {
            let mutant = mutate(&mut rng, text);
            let result = std::panic::catch_unwind(|| {
                let _ = load_str(&mutant, path);
            });
            assert!(
                result.is_ok(),
                "panic on mutant {i} of {} (seed {seed:#x}):\n{mutant}",
                path.display()
            );
        }
    }
}
