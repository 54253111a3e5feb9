//! `flexloop bench-report`: criterion's measurements of the `derivatives`
//! bench as a table of times and ratios (reference / generated, dense
//! ablation / generated), all measured in one run; with `--paper`, the
//! formulations bench beside the paper's CPU-time tables ([`paper`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct BenchReportArgs {
    /// Criterion's output folder.
    #[arg(long, default_value = "target/criterion")]
    criterion: PathBuf,
    /// The benchmark group.
    #[arg(long, default_value = "derivatives")]
    group: String,
    /// The paper's CPU-time tables beside ours, from the formulations bench
    /// (`cargo bench -p flexloop-benches --features formulations --bench
    /// formulations`); `--group` is then ignored.
    #[arg(long)]
    paper: bool,
    /// With `--paper`: the peer benchmark's folder, whose Pinocchio timings
    /// (`benches/peers/run.sh`) join the rigid-chain sweep when present.
    #[arg(long, default_value = "target/peers")]
    peers: PathBuf,
}

mod paper;

/// Mean time (ns) of criterion's latest run of one benchmark.
fn mean_ns(estimates: &Path) -> Result<f64, String> {
    let text = std::fs::read_to_string(estimates)
        .map_err(|e| format!("error: cannot read {}: {e}", estimates.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("error: {}: {e}", estimates.display()))?;
    v["mean"]["point_estimate"]
        .as_f64()
        .ok_or_else(|| format!("error: {}: no mean.point_estimate", estimates.display()))
}

/// function → parameter → mean time (ns).
type Times = BTreeMap<String, BTreeMap<String, f64>>;

fn read(dir: &Path, hint: &str) -> Result<Times, String> {
    let list = |d: &Path| -> Result<Vec<PathBuf>, String> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|e| format!("error: cannot read {}: {e} (run `{hint}` first)", d.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir() && p.file_name().is_some_and(|n| n != "report"))
            .collect();
        v.sort();
        Ok(v)
    };
    let mut times = Times::new();
    for function in list(dir)? {
        for param in list(&function)? {
            let estimates = param.join("new/estimates.json");
            if estimates.exists() {
                let name = |p: &Path| {
                    p.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default()
                };
                times
                    .entry(name(&function))
                    .or_default()
                    .insert(name(&param), mean_ns(&estimates)?);
            }
        }
    }
    Ok(times)
}

pub(crate) fn format_time(ns: f64) -> String {
    if ns >= 1e6 {
        format!("{:.2} ms", ns / 1e6)
    } else if ns >= 1e3 {
        format!("{:.2} µs", ns / 1e3)
    } else {
        format!("{ns:.0} ns")
    }
}

pub fn run(args: &BenchReportArgs) -> crate::Outcome {
    if args.paper {
        let text = paper::report(&args.criterion, &args.peers)?;
        return crate::output::print(&text);
    }
    let times = read(
        &args.criterion.join(&args.group),
        "cargo bench -p flexloop-benches --features ablation --bench solvers",
    )?;
    let get = |f: &str, p: &str| times.get(f).and_then(|m| m.get(p)).copied();
    let params: Vec<&String> = times
        .get("generated")
        .map(|m| m.keys().collect())
        .unwrap_or_default();
    if params.is_empty() {
        return Err(format!(
            "error: no `generated` measurements in {}; run `cargo bench -p flexloop-benches --features ablation --bench solvers`",
            args.criterion.join(&args.group).display()
        )
        .into());
    }
    let mut table = String::from(
        "| mechanism | reference | generated | dense ablation | reference / generated | dense / generated |\n\
         |---|---:|---:|---:|---:|---:|\n",
    );
    for p in params {
        let cell = |f: &str| get(f, p).map_or("–".to_string(), format_time);
        let ratio = |f: &str| match (get(f, p), get("generated", p)) {
            (Some(a), Some(b)) => format!("{:.1}", a / b),
            _ => "–".to_string(),
        };
        table.push_str(&format!(
            "| {p} | {} | {} | {} | {} | {} |\n",
            cell("reference"),
            cell("generated"),
            cell("generated_dense"),
            ratio("reference"),
            ratio("generated_dense")
        ));
    }
    crate::output::print(&table)
}
