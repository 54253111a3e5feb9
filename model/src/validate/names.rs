//! Element names and node references (`body.node`).

use super::check::Checker;
use crate::mechanism::{BodyId, NodeRef, ORIGIN_NODE};
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;

/// True for names usable as identifiers in generated code.
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// True for Rust keywords (strict, reserved and `_`), which cannot name the
/// generated module.
pub fn is_keyword(s: &str) -> bool {
    const KEYWORDS: &[&str] = &[
        "_", "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate",
        "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in",
        "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref", "return",
        "self", "Self", "static", "struct", "super", "trait", "true", "try", "type", "typeof", "union",
        "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
    ];
    KEYWORDS.contains(&s)
}

/// Checks a name's spelling; records an error and returns false otherwise.
pub fn check_name(ck: &mut Checker, name: &Spanned<String>, what: &str) -> bool {
    if is_identifier(name.get_ref()) {
        return true;
    }
    ck.error(
        name.span(),
        format!("{what} name `{}` is not an identifier", name.get_ref()),
        "use letters, digits and `_`, starting with a letter or `_`",
    );
    false
}

/// The closest candidate within a small edit distance, for "did you mean".
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|&(d, c)| d <= 2.max(c.len() / 3))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The one namespace of top-level elements (bodies, joints, loops, springs,
/// loads): input and output names are built from them, so they must differ.
#[derive(Default)]
pub struct Namespace {
    seen: HashMap<String, (usize, &'static str)>,
}

impl Namespace {
    /// Registers a name; reports duplicates and reserved names.
    pub fn declare(&mut self, ck: &mut Checker, name: &Spanned<String>, what: &'static str) -> bool {
        if !check_name(ck, name, what) {
            return false;
        }
        let n = name.get_ref();
        let reserved = match n.as_str() {
            "ground" => Some("`ground` names the inertial frame in node references"),
            ORIGIN_NODE => Some("`origin` names the implicit node at every body's origin (`body.origin`)"),
            _ => None,
        };
        if let Some(why) = reserved {
            ck.error(
                name.span(),
                format!("`{n}` is reserved and cannot name a {what}"),
                format!("{why}; choose another name, e.g. `{n}_{what}`"),
            );
            return false;
        }
        if let Some(&(line, kind)) = self.seen.get(n) {
            ck.error(
                name.span(),
                format!("duplicate name `{n}`: a {kind} on line {line} already has it"),
                "every body, joint, loop, spring and load needs its own name",
            );
            return false;
        }
        let line = ck.src.locate(name.span().start).line;
        self.seen.insert(n.clone(), (line, what));
        true
    }
}

/// Node names of ground and of every body, for resolving references.
pub struct NodeTable {
    pub ground: Vec<String>,
    /// Body name and node names; `None` for a body that failed its own
    /// checks, whose references are then not reported again.
    pub bodies: Vec<(String, Option<Vec<String>>)>,
}

impl NodeTable {
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|(n, _)| n == name)
    }

    /// Resolves `ground`, `ground.node`, `body` or `body.node`; the bare
    /// owner name means its origin.
    pub fn resolve(&self, ck: &mut Checker, r: &Spanned<String>, what: &str) -> Option<NodeRef> {
        let text = r.get_ref();
        let (owner, node) = text.split_once('.').unwrap_or((text, ORIGIN_NODE));
        let (body, nodes) = if owner == "ground" {
            (None, &self.ground)
        } else if let Some(id) = self.body_id(owner) {
            (Some(id), self.bodies[id].1.as_ref()?)
        } else {
            let hint = suggest(owner, self.bodies.iter().map(|(n, _)| n.as_str())).map_or_else(
                || "name a declared [[body]] or `ground`".to_string(),
                |s| format!("did you mean `{s}`?"),
            );
            ck.error(
                span(r),
                format!("{what} `{text}` names an unknown body `{owner}`"),
                hint,
            );
            return None;
        };
        match nodes.iter().position(|n| n == node) {
            Some(i) => Some(NodeRef { body, node: i }),
            None => {
                let list = nodes.join(", ");
                let hint = suggest(node, nodes.iter().map(String::as_str)).map_or_else(
                    || format!("its nodes are: {list}"),
                    |s| format!("did you mean `{owner}.{s}`? its nodes are: {list}"),
                );
                ck.error(
                    span(r),
                    format!("{what} `{text}`: `{owner}` has no node `{node}`"),
                    hint,
                );
                None
            }
        }
    }
}

fn span<T>(s: &Spanned<T>) -> Range<usize> {
    s.span()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_and_suggestions() {
        assert!(is_identifier("link_1") && is_identifier("_x"));
        assert!(!is_identifier("1link") && !is_identifier("a.b") && !is_identifier(""));
        assert_eq!(suggest("lnik1", ["link1", "link2", "base"]), Some("link1"));
        assert_eq!(suggest("zzz", ["link1"]), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
