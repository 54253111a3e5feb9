//! URDF names as flexloop names: identifiers, unique, not reserved.
//!
//! The rule: every character other than an ASCII letter, digit or `_`
//! becomes `_`; a name that then starts with a digit gets a leading `_`;
//! `ground`, `origin` and Rust keywords get a trailing `_`; a name already
//! taken gets `_2`, `_3`, … (links and joints share one namespace, so a
//! body, a joint and a node never clash).

use crate::validate::is_keyword;
use std::collections::HashSet;

#[derive(Default)]
pub struct Names {
    taken: HashSet<String>,
    /// (URDF name, flexloop name) of every name the rule changed.
    pub renamed: Vec<(String, String)>,
}

impl Names {
    /// The flexloop name of URDF name `urdf`, unique among those given.
    pub fn claim(&mut self, urdf: &str) -> String {
        let mut base: String = urdf
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if !base.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
            base.insert(0, '_');
        }
        if matches!(base.as_str(), "ground" | "origin") || is_keyword(&base) {
            base.push('_');
        }
        let mut name = base.clone();
        let mut k = 2;
        while self.taken.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        if name != urdf {
            self.renamed.push((urdf.to_string(), name.clone()));
        }
        self.taken.insert(name.clone());
        name
    }
}
