//! `flexloop bench-report --paper` on criterion output written here with
//! known times: the ratios, the paper's numbers beside them, the fitted
//! exponents and the crossover are those the times imply.

mod common;

use common::{flexloop, temp};
use std::path::Path;

/// Writes criterion's `estimates.json` for `group/function/param`.
fn estimate(root: &Path, group: &str, function: &str, param: &str, ns: f64) {
    let dir = root.join(group).join(function).join(param).join("new");
    std::fs::create_dir_all(&dir).unwrap();
    let json =
        format!("{{\"mean\": {{\"point_estimate\": {ns}}}, \"median\": {{\"point_estimate\": {ns}}}}}");
    std::fs::write(dir.join("estimates.json"), json).unwrap();
}

#[test]
fn the_paper_report_shows_the_ratios_exponents_and_crossover_of_the_times() {
    let root = temp("bench-report", "criterion");
    let _ = std::fs::remove_dir_all(&root);
    for group in ["formulations", "formulation_runs"] {
        // multiloop_8: standard 3× recursive, customary 1.5×; reference 30×.
        estimate(&root, group, "reference", "multiloop_8", 3.0e6);
        estimate(&root, group, "standard", "multiloop_8", 3.0e5);
        estimate(&root, group, "customary", "multiloop_8", 1.5e5);
        estimate(&root, group, "recursive", "multiloop_8", 1.0e5);
    }
    // Modes sweep: ratios 2 and 1.25 at 4 modes.
    estimate(&root, "formulation_modes", "standard", "4", 2.0e4);
    estimate(&root, "formulation_modes", "customary", "4", 1.25e4);
    estimate(&root, "formulation_modes", "recursive", "4", 1.0e4);
    // Chains: standard ∝ n³, customary ∝ n², recursive ∝ n, equal at n = 8.
    for n in [4usize, 8, 16, 32] {
        let x = n as f64;
        estimate(
            &root,
            "formulation_chains",
            "standard",
            &format!("rigid_{n}"),
            x.powi(3),
        );
        estimate(
            &root,
            "formulation_chains",
            "customary",
            &format!("rigid_{n}"),
            8.0 * x * x,
        );
        estimate(
            &root,
            "formulation_chains",
            "recursive",
            &format!("rigid_{n}"),
            64.0 * x,
        );
    }
    let peers = temp("bench-report", "no-peers");
    let out = flexloop(&[
        "bench-report",
        "--paper",
        "--criterion",
        root.to_str().unwrap(),
        "--peers",
        peers.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // Both mechanism tables: 3.00 and 1.50 ours, 3.05 the paper's (Table 2).
    let row = "| multiloop_8 | 3.00 ms | 300.00 µs | 150.00 µs | 100.00 µs | 3.00 | 1.50 | 3.05 | – |";
    assert_eq!(text.matches(row).count(), 2, "{text}");
    // Unmeasured mechanisms show dashes, not numbers.
    assert!(
        text.contains("| solar_sail | – | – | – | – | – | – | 4.99 | 4.76 |"),
        "{text}"
    );
    assert!(
        text.contains("| 4 | 56 | 20.00 µs | 12.50 µs | 10.00 µs | 2.00 | 1.25 | 1.516 |"),
        "{text}"
    );
    // n³, n² and n fit exactly; 64n < n³ from n = 16 on (equal at 8).
    assert!(
        text.contains("standard p = 3.00, customary p = 2.00, efficient p = 1.00"),
        "{text}"
    );
    assert!(text.contains("standard one from 16 links"), "{text}");
    assert!(!text.contains("Pinocchio"), "no peer timings were given: {text}");
}

#[test]
fn the_paper_report_without_measurements_says_which_bench_to_run() {
    let root = temp("bench-report", "empty");
    let out = flexloop(&["bench-report", "--paper", "--criterion", root.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--features formulations --bench formulations"),
        "{err}"
    );
}
