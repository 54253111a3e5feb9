//! Seeded mutations of mechanism-file text, for the fuzz tests: truncation,
//! deletion, insertion of syntax and hostile tokens, and numbers replaced
//! by extremes.

use crate::Rng;

/// Inserted at random places: TOML syntax, extreme and non-finite values,
/// table headers, reserved names, kinds, counts, long and non-ASCII text.
const TOKENS: [&str; 30] = [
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
    "1e155",
    "10.0",
    "[[joint]]",
    "[[loop]]",
    "[[body]]",
    "ground",
    "origin",
    "kind = \"free\"",
    "kind = \"revolut\"",
    "modes = 9",
    "1979-05-27T07:32:00Z",
    ", \"x\"",
    "é∑\u{1F600}",
    "\"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\"",
];

/// Extremes a number is replaced by.
const NUMBERS: [&str; 9] = ["0", "-1e300", "1e300", "nan", "-0", "3", "-3", "1e-310", "1e155"];

/// One to three mutations of `text`; half of them replace a number, which
/// keeps the file's syntax so that the mutant reaches validation, the
/// generator and the solver.
pub fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..rng.range(1, 3) {
        let at = rng.below(s.len() + 1);
        match rng.below(10) {
            0 => s.truncate(at),
            1 => {
                let end = (at + 1 + rng.below(12)).min(s.len());
                s.drain(at.min(end)..end);
            }
            2 | 3 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                s.splice(at..at, t.chars());
            }
            4 => {
                // Duplicate a line (a repeated key or table).
                let start = s[..at].iter().rposition(|c| *c == '\n').map_or(0, |i| i + 1);
                let end = (at..s.len()).find(|&i| s[i] == '\n').map_or(s.len(), |i| i + 1);
                let line: Vec<char> = s[start..end].to_vec();
                s.splice(end..end, line);
            }
            _ => {
                // Replace the number nearest `at` by an extreme value.
                let start = (at..s.len()).find(|&i| s[i].is_ascii_digit()).unwrap_or(s.len());
                let end = (start..s.len())
                    .find(|&i| !(s[i].is_ascii_alphanumeric() || s[i] == '.' || s[i] == '-'))
                    .unwrap_or(s.len());
                let t = NUMBERS[rng.below(NUMBERS.len())];
                s.splice(start..end, t.chars());
            }
        }
    }
    s.into_iter().collect()
}
