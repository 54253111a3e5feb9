//! TOML value text.

/// A float that reads back exactly.
pub fn num(x: f64) -> String {
    format!("{x:?}")
}

pub fn vec3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

pub fn list(vs: &[[f64; 3]]) -> String {
    let items: Vec<String> = vs.iter().map(|v| vec3(*v)).collect();
    format!("[{}]", items.join(", "))
}

pub fn strings(items: &[&str]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("\"{s}\"")).collect();
    format!("[{}]", quoted.join(", "))
}
