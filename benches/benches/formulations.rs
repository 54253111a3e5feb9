//! The paper's CPU-time comparison (Sec. VII, Tables 1–2) at equal
//! code-generation quality: the standard formulation (Eq. 117: dense M,
//! LDLᵀ, multipliers), the recursive one in customary speeds (relative
//! rates, modal q̇) and in efficient ones, all generated, with the
//! reference (the oracle, not a baseline) alongside:
//! - `formulations`: one `derivatives` call on the paper mechanisms;
//! - `formulation_runs`: whole runs from the same assembled start with the
//!   same integrator and tolerances (`flexloop_benches::whole_run`);
//! - `formulation_modes`: the multiloop topology at 0–16 modes per link;
//! - `formulation_chains`: spherical chains of rigid and of 4-mode links.
//!
//! `cargo bench -p flexloop-benches --features formulations --bench
//! formulations`, then `flexloop bench-report --paper` prints the tables
//! beside the paper's.

use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, criterion_group, criterion_main, measurement::WallTime,
};
use flexloop_benches::{in_customary_speeds, simulate, start, whole_run};
use flexloop_runtime::{Inputs, Solver, State};
use flexloop_testkit::Rng;
use flexloop_testkit::check::{random_state, reference};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

macro_rules! include_solvers {
    ($($m:ident),*) => {
        $(include!(concat!(env!("OUT_DIR"), "/", stringify!($m), ".rs"));)*
    };
}

include_solvers!(
    antenna_unprescribed,
    antenna_unprescribed_standard,
    antenna_unprescribed_customary,
    solar_sail_standard,
    solar_sail_customary,
    antenna_spacecraft_standard,
    antenna_spacecraft_customary,
    whirling_chain_4_standard,
    whirling_chain_4_customary,
    whirling_chain_12_standard,
    whirling_chain_12_customary,
    multiloop_0_standard,
    multiloop_0_customary,
    multiloop_4_standard,
    multiloop_4_customary,
    multiloop_8_standard,
    multiloop_8_customary,
    multiloop_12_standard,
    multiloop_12_customary,
    multiloop_2,
    multiloop_2_standard,
    multiloop_2_customary,
    multiloop_16,
    multiloop_16_standard,
    multiloop_16_customary,
    chain_4,
    chain_8,
    chain_16,
    chain_32,
    chain_64,
    chain_4_standard,
    chain_8_standard,
    chain_16_standard,
    chain_32_standard,
    chain_4_customary,
    chain_8_customary,
    chain_16_customary,
    chain_32_customary,
    chain_64_customary,
    flexible_chain_4,
    flexible_chain_8,
    flexible_chain_16,
    flexible_chain_32,
    flexible_chain_4_standard,
    flexible_chain_8_standard,
    flexible_chain_4_customary,
    flexible_chain_8_customary,
    flexible_chain_16_customary,
    flexible_chain_32_customary
);

/// One `derivatives` call of `solver` at a random state (the same for every
/// solver of a mechanism: the seed is fixed), as `function/param`.
fn call<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    (function, param): (&str, &str),
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let (state, inputs): (State<NQ, NU>, Inputs<NI, NP>) =
        random_state(&mut Rng::new(1), coordinates, solver.quaternions());
    g.bench_function(BenchmarkId::new(function, param), |b| {
        b.iter(|| solver.derivatives(black_box(&state), black_box(&inputs)).unwrap())
    });
}

/// `call` for a generated module.
macro_rules! call {
    ($g:ident, $function:expr, $param:expr, $m:path) => {{
        use $m as m;
        call::<_, { m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
            &mut $g,
            ($function, $param),
            &m::Solver,
            &m::COORDINATES,
        );
    }};
}

/// The reference's `derivatives` on a bundled mechanism, as `reference/name`.
macro_rules! reference_call {
    ($g:ident, $name:ident) => {{
        use flexloop_generated::$name as m;
        let file =
            Path::new(env!("CARGO_MANIFEST_DIR")).join(concat!("../mechanisms/", stringify!($name), ".toml"));
        let slow = reference::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(&file);
        call(&mut $g, ("reference", stringify!($name)), &slow, &m::COORDINATES);
    }};
}

macro_rules! paper {
    ($g:ident, $name:ident, $standard:ident, $customary:ident) => {{
        reference_call!($g, $name);
        call!($g, "standard", stringify!($name), $standard);
        call!($g, "customary", stringify!($name), $customary);
        call!($g, "recursive", stringify!($name), flexloop_generated::$name);
    }};
}

fn per_call(c: &mut Criterion) {
    let mut g = c.benchmark_group("formulations");
    g.warm_up_time(Duration::from_millis(500));
    paper!(g, solar_sail, solar_sail_standard, solar_sail_customary);
    paper!(
        g,
        antenna_spacecraft,
        antenna_spacecraft_standard,
        antenna_spacecraft_customary
    );
    // Without the prescribed absolute rate, which costs the efficient
    // solver its symmetric 𝕄 (customary speeds prescribe relative rates).
    call!(
        g,
        "standard",
        "antenna_unprescribed",
        antenna_unprescribed_standard
    );
    call!(
        g,
        "customary",
        "antenna_unprescribed",
        antenna_unprescribed_customary
    );
    call!(g, "recursive", "antenna_unprescribed", antenna_unprescribed);
    paper!(
        g,
        whirling_chain_4,
        whirling_chain_4_standard,
        whirling_chain_4_customary
    );
    paper!(
        g,
        whirling_chain_12,
        whirling_chain_12_standard,
        whirling_chain_12_customary
    );
    paper!(g, multiloop_0, multiloop_0_standard, multiloop_0_customary);
    paper!(g, multiloop_4, multiloop_4_standard, multiloop_4_customary);
    paper!(g, multiloop_8, multiloop_8_standard, multiloop_8_customary);
    paper!(g, multiloop_12, multiloop_12_standard, multiloop_12_customary);
    g.finish();
}

/// Whole runs of one paper mechanism by the reference and the three
/// generated formulations, from the recursive solver's assembled start
/// (in customary speeds for the customary solver).
fn runs<F, T, K, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    span: f64,
    (recursive, standard, customary): (&F, &T, &K),
) where
    F: Solver<NQ, NU, NC, NI, NP>,
    T: Solver<NQ, NU, NC, NI, NP>,
    K: Solver<NQ, NU, NC, NI, NP>,
{
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../mechanisms/{name}.toml"));
    let slow = reference::<NQ, NU, NC, NI, NP>(&file);
    let (state, inputs) = start(recursive, &slow);
    let customary_state = in_customary_speeds(&slow, state);
    let options = whole_run(span);
    g.bench_function(BenchmarkId::new("reference", name), |b| {
        b.iter(|| simulate(&slow, black_box(state), inputs, &options))
    });
    g.bench_function(BenchmarkId::new("standard", name), |b| {
        b.iter(|| simulate(standard, black_box(state), inputs, &options))
    });
    g.bench_function(BenchmarkId::new("customary", name), |b| {
        b.iter(|| simulate(customary, black_box(customary_state), inputs, &options))
    });
    g.bench_function(BenchmarkId::new("recursive", name), |b| {
        b.iter(|| simulate(recursive, black_box(state), inputs, &options))
    });
}

macro_rules! run {
    ($g:ident, $name:ident, $standard:ident, $customary:ident, $span:expr) => {{
        use flexloop_generated::$name as m;
        runs::<_, _, _, { m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
            &mut $g,
            stringify!($name),
            $span,
            (&m::Solver, &$standard::Solver, &$customary::Solver),
        );
    }};
}

fn whole_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("formulation_runs");
    g.sample_size(10).warm_up_time(Duration::from_millis(500));
    // The spans of the simulation bench: short on the stiff mechanisms.
    run!(g, solar_sail, solar_sail_standard, solar_sail_customary, 10.0);
    run!(
        g,
        antenna_spacecraft,
        antenna_spacecraft_standard,
        antenna_spacecraft_customary,
        0.1
    );
    run!(
        g,
        whirling_chain_4,
        whirling_chain_4_standard,
        whirling_chain_4_customary,
        0.01
    );
    run!(
        g,
        whirling_chain_12,
        whirling_chain_12_standard,
        whirling_chain_12_customary,
        0.01
    );
    run!(g, multiloop_0, multiloop_0_standard, multiloop_0_customary, 0.1);
    run!(g, multiloop_4, multiloop_4_standard, multiloop_4_customary, 0.005);
    run!(g, multiloop_8, multiloop_8_standard, multiloop_8_customary, 0.005);
    run!(
        g,
        multiloop_12,
        multiloop_12_standard,
        multiloop_12_customary,
        0.005
    );
    g.finish();
}

fn modes(c: &mut Criterion) {
    let mut g = c.benchmark_group("formulation_modes");
    g.warm_up_time(Duration::from_millis(500));
    use flexloop_generated as bundled;
    call!(g, "standard", "0", multiloop_0_standard);
    call!(g, "customary", "0", multiloop_0_customary);
    call!(g, "recursive", "0", bundled::multiloop_0);
    call!(g, "standard", "2", multiloop_2_standard);
    call!(g, "customary", "2", multiloop_2_customary);
    call!(g, "recursive", "2", multiloop_2);
    call!(g, "standard", "4", multiloop_4_standard);
    call!(g, "customary", "4", multiloop_4_customary);
    call!(g, "recursive", "4", bundled::multiloop_4);
    call!(g, "standard", "8", multiloop_8_standard);
    call!(g, "customary", "8", multiloop_8_customary);
    call!(g, "recursive", "8", bundled::multiloop_8);
    call!(g, "standard", "12", multiloop_12_standard);
    call!(g, "customary", "12", multiloop_12_customary);
    call!(g, "recursive", "12", bundled::multiloop_12);
    call!(g, "standard", "16", multiloop_16_standard);
    call!(g, "customary", "16", multiloop_16_customary);
    call!(g, "recursive", "16", multiloop_16);
    g.finish();
}

fn chains(c: &mut Criterion) {
    let mut g = c.benchmark_group("formulation_chains");
    g.warm_up_time(Duration::from_millis(500));
    call!(g, "standard", "rigid_4", chain_4_standard);
    call!(g, "standard", "rigid_8", chain_8_standard);
    call!(g, "standard", "rigid_16", chain_16_standard);
    call!(g, "standard", "rigid_32", chain_32_standard);
    call!(g, "recursive", "rigid_4", chain_4);
    call!(g, "recursive", "rigid_8", chain_8);
    call!(g, "recursive", "rigid_16", chain_16);
    call!(g, "recursive", "rigid_32", chain_32);
    call!(g, "recursive", "rigid_64", chain_64);
    call!(g, "customary", "rigid_4", chain_4_customary);
    call!(g, "customary", "rigid_8", chain_8_customary);
    call!(g, "customary", "rigid_16", chain_16_customary);
    call!(g, "customary", "rigid_32", chain_32_customary);
    call!(g, "customary", "rigid_64", chain_64_customary);
    call!(g, "standard", "flexible_4", flexible_chain_4_standard);
    call!(g, "standard", "flexible_8", flexible_chain_8_standard);
    call!(g, "recursive", "flexible_4", flexible_chain_4);
    call!(g, "recursive", "flexible_8", flexible_chain_8);
    call!(g, "recursive", "flexible_16", flexible_chain_16);
    call!(g, "recursive", "flexible_32", flexible_chain_32);
    call!(g, "customary", "flexible_4", flexible_chain_4_customary);
    call!(g, "customary", "flexible_8", flexible_chain_8_customary);
    call!(g, "customary", "flexible_16", flexible_chain_16_customary);
    call!(g, "customary", "flexible_32", flexible_chain_32_customary);
    g.finish();
}

criterion_group!(benches, per_call, whole_runs, modes, chains);
criterion_main!(benches);
