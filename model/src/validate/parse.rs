//! TOML syntax and value types, with serde's and toml's messages put in the
//! file's words: no Rust type names, "did you mean" for misspelt keys and
//! values, and the key path the error is under.

use super::names::suggest;
use crate::diagnostic::{Diagnostic, Source};
use serde::de::DeserializeOwned;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

const FORMAT_HELP: &str = "mechanisms/README.md documents the file format: every table, field and value type";

/// Most format errors reported from one file.
const MAX_FORMAT_ERRORS: usize = 20;

/// Parses a whole file, with every syntax error or else every value-type
/// error (up to [`MAX_FORMAT_ERRORS`]), in file order.
///
/// serde stops at the first type error, so after each one the key holding
/// it (the innermost: `mass` inside one `[[body]]`) is dropped and the
/// rest is read again, so every key's error is found. A required key
/// dropped so comes back as "missing field": that error is not the
/// file's, and the top-level entry holding it (a key, or one `[[body]]` …)
/// is dropped instead.
pub(crate) fn parse<T: DeserializeOwned>(src: &Source) -> Result<T, Vec<Diagnostic>> {
    let (root, syntax) = DeTable::parse_recoverable(&src.text);
    if !syntax.is_empty() {
        return Err(syntax
            .iter()
            .take(MAX_FORMAT_ERRORS)
            .map(|e| diagnose(src, e))
            .collect());
    }
    let span = root.span();
    let mut root = root.into_inner();
    let mut errors = Vec::new();
    // (key, start of its top-level entry) of every key dropped.
    let mut dropped: Vec<(String, usize)> = Vec::new();
    loop {
        let de = toml::de::Deserializer::from(Spanned::new(span.clone(), root.clone()));
        let e = match T::deserialize(de) {
            Ok(value) if errors.is_empty() => return Ok(value),
            Ok(_) => return Err(in_file_order(errors)),
            Err(e) => e,
        };
        let Some(offset) = e.span().map(|s| s.start) else {
            errors.push(diagnose(src, &e));
            return Err(in_file_order(errors));
        };
        let entry = owner(&root, offset).map(|o| o.start);
        let missing = e
            .message()
            .strip_prefix("missing field `")
            .and_then(|r| r.split('`').next());
        if let (Some(key), Some(entry)) = (missing, entry)
            && dropped.iter().any(|(k, at)| k == key && *at == entry)
        {
            if !drop_entry(&mut root, offset) {
                return Err(in_file_order(errors));
            }
            continue;
        }
        let d = diagnose(src, &e);
        // The same error again: what was dropped was not its own.
        if errors.contains(&d) {
            return Err(in_file_order(errors));
        }
        errors.push(d);
        match (drop_innermost(&mut root, offset), entry) {
            (Some(key), Some(entry)) if errors.len() < MAX_FORMAT_ERRORS => dropped.push((key, entry)),
            _ => return Err(in_file_order(errors)),
        }
    }
}

/// The entry of a table that byte `offset` lies in.
struct Owner<'i> {
    /// Where the entry starts in the file.
    start: usize,
    key: Spanned<toml::de::DeString<'i>>,
    /// The element, when the entry is an array of tables.
    element: Option<usize>,
}

/// The entry of `table`, or element of an array of tables, that byte
/// `offset` lies in; `None` when there is none. An array-of-tables
/// element's span is its `[[header]]` only, so the entry is the one that
/// starts last before `offset` (entries start in source order: keys, then
/// tables).
fn owner<'i>(table: &DeTable<'i>, offset: usize) -> Option<Owner<'i>> {
    let mut owner: Option<Owner> = None;
    for (k, v) in table.iter() {
        let tables = match v.get_ref() {
            DeValue::Array(items) => items
                .iter()
                .enumerate()
                .filter(|(_, e)| e.get_ref().is_table())
                .collect(),
            _ => Vec::new(),
        };
        // An array of tables' key span lies inside its first header.
        let key = tables.is_empty().then_some((k.span().start, None));
        let starts = key
            .into_iter()
            .chain(tables.iter().map(|(i, e)| (e.span().start, Some(*i))));
        for (start, element) in starts {
            if start <= offset && owner.as_ref().is_none_or(|o| start > o.start) {
                owner = Some(Owner {
                    start,
                    key: k.clone(),
                    element,
                });
            }
        }
    }
    owner
}

/// Removes the top-level entry that byte `offset` lies in; false when there
/// is none.
fn drop_entry(root: &mut DeTable, offset: usize) -> bool {
    owner(root, offset).is_some_and(|o| remove(root, &o))
}

/// Removes the innermost key (or array-of-tables element) that byte
/// `offset` lies in, and returns its name; `None` when there is none.
fn drop_innermost(table: &mut DeTable<'_>, offset: usize) -> Option<String> {
    let o = owner(table, offset)?;
    let inner = table.get_mut(&o.key).and_then(|value| {
        let value = match (o.element, value.get_mut()) {
            (Some(at), DeValue::Array(items)) => items.get_mut(at)?.get_mut(),
            (_, value) => value,
        };
        match value {
            DeValue::Table(t) => drop_innermost(t, offset),
            _ => None,
        }
    });
    match inner {
        Some(name) => Some(name),
        None => remove(table, &o).then(|| o.key.get_ref().to_string()),
    }
}

/// Removes an entry (or its element) from `table`.
fn remove<'i>(table: &mut DeTable<'i>, o: &Owner<'i>) -> bool {
    match (o.element, table.get_mut(&o.key)) {
        (Some(at), Some(value)) => {
            let DeValue::Array(items) = value.get_ref() else {
                return false;
            };
            let rest = items
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != at)
                .map(|(_, e)| e.clone())
                .collect();
            *value.get_mut() = DeValue::Array(rest);
            true
        }
        _ => table.remove(&o.key).is_some(),
    }
}

fn in_file_order(mut errors: Vec<Diagnostic>) -> Vec<Diagnostic> {
    errors.sort_by_key(|d| d.location.map(|l| (l.line, l.column)));
    errors
}

/// One located diagnostic in the file's words.
fn diagnose(src: &Source, e: &toml::de::Error) -> Diagnostic {
    let at = e.span().and_then(|s| src.text.get(s)).unwrap_or("");
    let (message, help) = explain(e.message().trim(), at, key_path(e).as_deref());
    let d = match e.span() {
        Some(span) => src.error(span, message),
        None => Diagnostic::without_location(&src.path, message),
    };
    d.with_help(help.unwrap_or_else(|| FORMAT_HELP.to_string()))
}

/// The dotted keys leading to the error (`body.mass`). toml keeps them
/// private but prints them as a last line "in `…`" when it has no input.
fn key_path(e: &toml::de::Error) -> Option<String> {
    let mut e = e.clone();
    e.set_input(None);
    let text = e.to_string();
    let last = text.lines().last()?;
    let path = last.strip_prefix("in `")?.strip_suffix('`')?;
    Some(path.to_string())
}

/// The user's-words message, led by the key path, and a help where there is
/// a better one than the format pointer.
fn explain(message: &str, at: &str, key: Option<&str>) -> (String, Option<String>) {
    let (what, help) = rephrase(message, at);
    let message = match key {
        // "unknown field `x`" is under the key path of its table.
        Some(key) if what.starts_with("unknown field `") => {
            what.replacen("unknown field `", &format!("unknown field `{key}."), 1)
        }
        Some(key) if !what.starts_with("duplicate key") => format!("`{key}`: {what}"),
        _ => what,
    };
    (message, help)
}

/// serde's or toml's message in the file's words; `at` is the source text
/// the error points at.
fn rephrase(message: &str, at: &str) -> (String, Option<String>) {
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let (name, expected) = split_name(rest);
        if name == "$__toml_private_datetime" {
            return datetime();
        }
        let fields = backticked(expected);
        let help = did_you_mean(name, &fields, "`", "the fields here are");
        return (format!("unknown field `{name}`"), Some(help));
    }
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        let (name, expected) = split_name(rest);
        let values = backticked(expected);
        let help = did_you_mean(name, &values, "\"", "the values are");
        return (format!("unknown value \"{name}\""), Some(help));
    }
    if let Some(rest) = message.strip_prefix("invalid type: ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, "another type"));
        if is_datetime(at) {
            return datetime();
        }
        let expected = expected_words(expected);
        let help = (expected == "a whole number" && found.starts_with("floating point"))
            .then(|| "write the number without a decimal point or exponent, e.g. `10`".to_string());
        return (format!("expected {expected}, found {}", found_words(found)), help);
    }
    // schema::Fixed: "expected 3 numbers, found 4".
    if let Some((expected, found)) = message
        .strip_prefix("expected ")
        .and_then(|m| m.split_once(", found "))
        && let Some((n, _)) = expected.split_once(' ')
        && let (Ok(n), Ok(found)) = (n.parse::<usize>(), found.parse::<usize>())
    {
        let fix = if found > n {
            "remove the extra entries"
        } else {
            "add the missing entries"
        };
        return (
            message.to_string(),
            Some(format!("{fix}: give exactly {expected}")),
        );
    }
    if message == "wanted string or table" {
        // An enum-valued key given something other than a name.
        return (
            format!("expected a name in quotes, found `{at}`"),
            Some(
                "write one of the names mechanisms/README.md lists for this key, e.g. `kind = \"revolute\"`"
                    .into(),
            ),
        );
    }
    if message == "duplicate key" {
        return (
            format!("duplicate key `{at}`: it is already set in this table"),
            Some("give each key once".into()),
        );
    }
    if let Some(rest) = message.strip_prefix("missing field `") {
        let (name, _) = split_name(rest);
        return (
            format!("missing field `{name}`"),
            Some(format!("add `{name} = ...`; {FORMAT_HELP}")),
        );
    }
    // toml's syntax errors: "invalid float, expected nothing".
    (message.trim_end_matches(", expected nothing").to_string(), None)
}

fn datetime() -> (String, Option<String>) {
    (
        "a date/time is not a valid value here".into(),
        Some("mechanism files use numbers, strings, booleans, arrays and tables; quote the text if it is a name".into()),
    )
}

/// TOML dates and times (`1979-05-27`, `07:32:00`, …); toml hands them to
/// serde as a private one-key table.
fn is_datetime(text: &str) -> bool {
    text.parse::<toml::value::Datetime>().is_ok()
}

/// `name`, then what follows its closing backtick.
fn split_name(rest: &str) -> (&str, &str) {
    rest.split_once('`').unwrap_or((rest, ""))
}

/// The `quoted` names of "expected one of `a`, `b`" or "expected `a` or `b`".
fn backticked(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

fn did_you_mean(name: &str, candidates: &[&str], quote: &str, these: &str) -> String {
    let list: Vec<String> = candidates.iter().map(|c| format!("{quote}{c}{quote}")).collect();
    let list = if list.is_empty() {
        "none".to_string()
    } else {
        list.join(", ")
    };
    match suggest(name, candidates.iter().copied()) {
        Some(s) => format!("did you mean {quote}{s}{quote}? {these}: {list}"),
        None => format!("{these}: {list}"),
    }
}

/// serde's and the schema's expectations in the file's terms.
fn expected_words(expected: &str) -> String {
    match expected {
        "f64" | "f32" => "a number",
        "i64" | "i32" | "u64" | "u32" | "usize" => "a whole number",
        "a boolean" => "`true` or `false`",
        "a sequence" => "an array",
        "a map" => "a table",
        other => other,
    }
    .to_string()
}

/// serde's `Unexpected` in the file's terms.
fn found_words(found: &str) -> String {
    let value = |prefix: &str| {
        found
            .strip_prefix(prefix)
            .map(|v| v.trim_matches('`').to_string())
    };
    if let Some(v) = value("floating point ") {
        format!("the number {v}")
    } else if let Some(v) = value("integer ") {
        format!("the whole number {v}")
    } else if let Some(v) = value("boolean ") {
        format!("`{v}`")
    } else if let Some(v) = value("string ") {
        format!("the string {v}")
    } else {
        match found {
            "sequence" => "an array".into(),
            "map" => "a table".into(),
            other => other.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_messages_in_the_files_words() {
        let (m, h) = explain(
            "unknown field `stifness`, expected one of `stiffness`, `damping`, `rest`",
            "stifness",
            Some("joint.spring"),
        );
        assert_eq!(m, "unknown field `joint.spring.stifness`");
        assert_eq!(
            h.unwrap(),
            "did you mean `stiffness`? the fields here are: `stiffness`, `damping`, `rest`"
        );
        let (m, h) = explain(
            "unknown variant `exat`, expected `exact` or `paper`",
            "\"exat\"",
            Some("body.kinematics"),
        );
        assert_eq!(m, "`body.kinematics`: unknown value \"exat\"");
        assert_eq!(
            h.unwrap(),
            "did you mean \"exact\"? the values are: \"exact\", \"paper\""
        );
        let (m, h) = rephrase("invalid type: floating point `10.0`, expected i64", "10.0");
        assert_eq!(m, "expected a whole number, found the number 10.0");
        assert!(h.unwrap().contains("without a decimal point"));
        let (m, _) = rephrase("invalid type: map, expected f64", "1979-05-27");
        assert_eq!(m, "a date/time is not a valid value here");
        let (m, _) = rephrase(
            "unknown field `$__toml_private_datetime`, expected one of `a`",
            "07:32:00",
        );
        assert_eq!(m, "a date/time is not a valid value here");
        let (m, _) = rephrase("invalid type: string \"x\", expected f64", "\"x\"");
        assert_eq!(m, "expected a number, found the string \"x\"");
        let (m, h) = rephrase("expected 3 numbers, found 4", "[1, 2, 3, 4]");
        assert_eq!(m, "expected 3 numbers, found 4");
        assert_eq!(h.unwrap(), "remove the extra entries: give exactly 3 numbers");
    }
}
