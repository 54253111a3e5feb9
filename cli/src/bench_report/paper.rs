//! `bench-report --paper`: the formulations bench beside the paper's CPU
//! times (Sec. VII, Tables 1–2). Per mechanism, the standard formulation
//! and the recursive one in customary speeds over the recursive one in
//! efficient speeds ("recursive" in the bench), per whole run and per call,
//! against the paper's standard / efficient and customary / efficient
//! ratios; the modes sweep;
//! the chain sweeps with fitted exponents and the crossover; Pinocchio's
//! timings when the peer benchmark has run.

use super::{Times, format_time, read};
use std::path::Path;

const HINT: &str = "cargo bench -p flexloop-benches --features formulations --bench formulations";

/// The paper's CPU times: mechanism, what was timed (standard / customary /
/// efficient), the standard / efficient ratio and the customary / efficient one.
const PAPER: [(&str, &str, f64, Option<f64>); 9] = [
    (
        "solar_sail",
        "300 s: 699 / 667 / 140 s",
        699.0 / 140.0,
        Some(667.0 / 140.0),
    ),
    (
        "antenna_spacecraft",
        "10 s: 10.2 / 7.6 / 5.2 s",
        10.2 / 5.2,
        Some(7.6 / 5.2),
    ),
    (
        "antenna_unprescribed",
        "the antenna spacecraft, `wz` free",
        10.2 / 5.2,
        Some(7.6 / 5.2),
    ),
    ("whirling_chain_4", "Table 1: 40.75 s standard", 1.01, None),
    ("whirling_chain_12", "Table 1: 128.61 s standard", 2.49, None),
    ("multiloop_0", "Table 2: 6.28 s standard", 0.969, None),
    ("multiloop_4", "Table 2: 57.57 s standard", 1.516, None),
    ("multiloop_8", "Table 2: 909.29 s standard", 3.053, None),
    ("multiloop_12", "Table 2: 2484.3 s standard", 4.455, None),
];

fn get(t: &Times, function: &str, param: &str) -> Option<f64> {
    t.get(function).and_then(|m| m.get(param)).copied()
}

fn cell(x: Option<f64>) -> String {
    x.map_or("–".into(), format_time)
}

fn ratio(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) => format!("{:.2}", a / b),
        _ => "–".into(),
    }
}

/// The paper mechanisms' table from one group (`formulations` per call,
/// `formulation_runs` per whole run).
fn mechanisms(t: &Times, title: &str) -> String {
    let mut s = format!(
        "### {title}\n\n| mechanism | reference | standard | customary | efficient | standard / efficient | customary / efficient | paper: standard / efficient | paper: customary / efficient | paper's times |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n"
    );
    for (m, what, std_eff, cust_eff) in PAPER {
        let (r, st, cu, rec) = (
            get(t, "reference", m),
            get(t, "standard", m),
            get(t, "customary", m),
            get(t, "recursive", m),
        );
        s += &format!(
            "| {m} | {} | {} | {} | {} | {} | {} | {std_eff:.2} | {} | {what} |\n",
            cell(r),
            cell(st),
            cell(cu),
            cell(rec),
            ratio(st, rec),
            ratio(cu, rec),
            cust_eff.map_or("–".into(), |c| format!("{c:.2}")),
        );
    }
    s
}

/// The multiloop at each number of modes per link.
fn modes(t: &Times) -> String {
    let paper = |k: &str| {
        PAPER
            .iter()
            .find(|p| p.0 == format!("multiloop_{k}"))
            .map(|p| p.2)
    };
    let mut ks: Vec<&String> = t.get("recursive").map(|m| m.keys().collect()).unwrap_or_default();
    ks.sort_by_key(|k| k.parse::<u32>().unwrap_or(u32::MAX));
    let mut s = String::from(
        "### Modes per link (multiloop topology, per call)\n\n| modes | speeds | standard | customary | efficient | standard / efficient | customary / efficient | paper: standard / efficient (Table 2) |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for k in ks {
        let (st, cu, rec) = (
            get(t, "standard", k),
            get(t, "customary", k),
            get(t, "recursive", k),
        );
        let speeds = k
            .parse::<usize>()
            .map_or("–".into(), |m| (8 * (3 + m)).to_string());
        s += &format!(
            "| {k} | {speeds} | {} | {} | {} | {} | {} | {} |\n",
            cell(st),
            cell(cu),
            cell(rec),
            ratio(st, rec),
            ratio(cu, rec),
            paper(k).map_or("–".into(), |p| format!("{p:.3}"))
        );
    }
    s
}

/// The least-squares slope of ln t against ln n: t ∝ n^p.
pub fn exponent(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let k = points.len() as f64;
    let (xs, ys): (Vec<f64>, Vec<f64>) = points.iter().map(|&(n, t)| (n.ln(), t.ln())).unzip();
    let (mx, my) = (xs.iter().sum::<f64>() / k, ys.iter().sum::<f64>() / k);
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Pinocchio's times per chain length from the peer benchmark's first
/// run (`N aba_local_ns aba_world_ns dense_ns` per line), if present.
fn pinocchio(peers: &Path) -> Vec<(usize, f64, f64)> {
    let Ok(text) = std::fs::read_to_string(peers.join("pinocchio_1.txt")) else {
        return Vec::new();
    };
    text.lines()
        .filter_map(|l| {
            let w: Vec<f64> = l.split_whitespace().filter_map(|x| x.parse().ok()).collect();
            (w.len() == 4).then(|| (w[0] as usize, w[1], w[3]))
        })
        .collect()
}

/// The chain sweeps: times, ratios, fitted exponents and the crossover.
fn chains(t: &Times, peers: &Path) -> String {
    let lengths = |kind: &str| -> Vec<usize> {
        let mut v: Vec<usize> = t
            .values()
            .flat_map(|m| m.keys())
            .filter_map(|p| p.strip_prefix(kind)?.strip_prefix('_')?.parse().ok())
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let peer = pinocchio(peers);
    let mut s = String::new();
    for (kind, title) in [("rigid", "rigid links"), ("flexible", "4-mode links")] {
        let with_peer = kind == "rigid" && !peer.is_empty();
        s += &format!(
            "### Spherical chains of {title} (per call)\n\n| links | standard | customary | efficient | standard / efficient | customary / efficient |"
        );
        s += if with_peer {
            " Pinocchio aba | Pinocchio crba + Cholesky |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n"
        } else {
            "\n|---:|---:|---:|---:|---:|---:|\n"
        };
        let mut fits: [Vec<(f64, f64)>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        let mut crossover = None;
        for n in lengths(kind) {
            let p = format!("{kind}_{n}");
            let (st, cu, rec) = (
                get(t, "standard", &p),
                get(t, "customary", &p),
                get(t, "recursive", &p),
            );
            for (fit, x) in fits.iter_mut().zip([st, cu, rec]) {
                if let Some(x) = x {
                    fit.push((n as f64, x));
                }
            }
            if let (Some(a), Some(b), None) = (st, rec, crossover)
                && b < a
            {
                crossover = Some(n);
            }
            s += &format!(
                "| {n} | {} | {} | {} | {} | {} |",
                cell(st),
                cell(cu),
                cell(rec),
                ratio(st, rec),
                ratio(cu, rec)
            );
            if with_peer {
                let pin = peer.iter().find(|x| x.0 == n);
                s += &format!(" {} | {} |", cell(pin.map(|x| x.1)), cell(pin.map(|x| x.2)));
            }
            s += "\n";
        }
        let fit = |f: &[(f64, f64)]| exponent(f).map_or("–".into(), |p| format!("{p:.2}"));
        s += &format!(
            "\nFitted time ∝ n^p: standard p = {}, customary p = {}, efficient p = {}. ",
            fit(&fits[0]),
            fit(&fits[1]),
            fit(&fits[2])
        );
        s += &match crossover {
            Some(n) => format!(
                "The recursive solver (efficient) is faster than the standard one from {n} links of those measured.\n\n"
            ),
            None => "The recursive solver (efficient) is not faster than the standard one at any length measured.\n\n".into(),
        };
    }
    s
}

/// The report: every table whose group has been measured.
pub fn report(criterion: &Path, peers: &Path) -> Result<String, String> {
    let runs = read(&criterion.join("formulation_runs"), HINT)?;
    let calls = read(&criterion.join("formulations"), HINT)?;
    let mut s = format!(
        "## The paper's CPU-time comparison\n\n{}\n\n",
        machine(&criterion.join("formulations"))
    );
    s += &mechanisms(
        &runs,
        "Whole runs (same start, integrator and tolerances; spans of the simulation bench)",
    );
    s += "\n";
    s += &mechanisms(&calls, "One `derivatives` call");
    s += "\n";
    if let Ok(t) = read(&criterion.join("formulation_modes"), HINT) {
        s += &modes(&t);
        s += "\n";
    }
    if let Ok(t) = read(&criterion.join("formulation_chains"), HINT) {
        s += &chains(&t, peers);
    }
    Ok(s)
}

/// The civil date (UTC) of a time.
fn date(t: std::time::SystemTime) -> Option<String> {
    let days = t.duration_since(std::time::UNIX_EPOCH).ok()?.as_secs() as i64 / 86_400;
    // Days since 1970-01-01 to year, month, day (Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    Some(format!("{y}-{m:02}-{d:02}"))
}

/// When the group at `dir` was measured, this machine's CPU and core
/// count, and the command that measured.
fn machine(dir: &Path) -> String {
    let when = std::fs::metadata(dir)
        .and_then(|m| m.modified())
        .ok()
        .and_then(date)
        .unwrap_or_else(|| "an unknown date".into());
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("Measured {when} on {cpu} ({cores} cores) by `{HINT}`.")
}

#[cfg(test)]
mod tests {
    use super::{date, exponent};
    use std::time::{Duration, UNIX_EPOCH};

    #[test]
    fn dates_are_civil() {
        // 2000-03-01 is day 11 017; 2026-12-18 is day 20 805.
        assert_eq!(date(UNIX_EPOCH).unwrap(), "1970-01-01");
        assert_eq!(
            date(UNIX_EPOCH + Duration::from_secs(11_017 * 86_400)).unwrap(),
            "2000-03-01"
        );
        assert_eq!(
            date(UNIX_EPOCH + Duration::from_secs(20_805 * 86_400 + 3600)).unwrap(),
            "2026-12-18"
        );
    }

    #[test]
    fn the_fitted_exponent_of_a_power_law_is_its_power() {
        let points: Vec<(f64, f64)> = [4.0, 8.0, 16.0, 32.0]
            .iter()
            .map(|&n: &f64| (n, 3e-7 * n.powf(2.7)))
            .collect();
        assert!((exponent(&points).unwrap() - 2.7).abs() < 1e-12);
        assert_eq!(exponent(&points[..1]), None);
    }
}
