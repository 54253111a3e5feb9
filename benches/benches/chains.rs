//! The peer benchmark (`benches/peers/README.md`): one `derivatives` call
//! of the generated solver of a rigid chain of N spherical links, N = 8,
//! 16, 32, 64, the chain `benches/peers/pinocchio_chain.cpp` times
//! Pinocchio's `aba` on. With `FLEXLOOP_PINOCCHIO_STATES` set to the states
//! file that program writes, it first prints, at those states, how far
//! flexloop's and Pinocchio's accelerations are from each other and from
//! the dense reference formulation's (the independent arbiter).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use flexloop_runtime::nalgebra::SVector;
use flexloop_runtime::{Inputs, Solver, State};
use flexloop_testkit::Rng;
use flexloop_testkit::check::{random_state, reference};
use std::hint::black_box;

macro_rules! include_solvers {
    ($($m:ident),*) => {
        $(include!(concat!(env!("OUT_DIR"), "/", stringify!($m), ".rs"));)*
    };
}

include_solvers!(chain_8, chain_16, chain_32, chain_64);

/// The states file's record for an `n`-link chain: q, u and Pinocchio's U̇
/// by `aba` in the LOCAL and WORLD conventions.
fn pinocchio_state(text: &str, n: usize) -> Option<[Vec<f64>; 4]> {
    let mut lines = text.lines();
    while let Some(l) = lines.next() {
        if l.trim() == n.to_string() {
            let mut next = |tag: &str| -> Option<Vec<f64>> {
                let l = lines.next()?;
                let rest = l.strip_prefix(tag)?;
                rest.split_whitespace().map(|x| x.parse().ok()).collect()
            };
            return Some([next("q ")?, next("u ")?, next("udot ")?, next("udot_world ")?]);
        }
    }
    None
}

/// max |a − b| / max |b|.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// The three pairwise differences of flexloop's, Pinocchio's and the
/// reference's U̇ at Pinocchio's state.
fn accuracy<S: Solver<NQ, NU, 0, 0, 0>, const NQ: usize, const NU: usize>(solver: &S, text: &str, n: usize) {
    let Some([q, u, local, world]) = pinocchio_state(text, n) else {
        eprintln!("chain_{n}: no state in the file");
        return;
    };
    let state = State::<NQ, NU> {
        q: SVector::from_column_slice(&q),
        u: SVector::from_column_slice(&u),
    };
    let file = std::path::Path::new(env!("OUT_DIR")).join(format!("chain_{n}.toml"));
    let dense = reference::<NQ, NU, 0, 0, 0>(&file);
    match (
        solver.derivatives(&state, &Inputs::zeros()),
        dense.derivatives(&state, &Inputs::zeros()),
    ) {
        (Ok(d), Ok(r)) => {
            let (ours, theirs) = (d.rate.u.as_slice(), r.rate.u.as_slice());
            println!(
                "accuracy chain_{n}: max |ΔU̇| / max |U̇|: flexloop − reference {:.1e}; Pinocchio aba − reference \
                 {:.1e} (LOCAL), {:.1e} (WORLD); flexloop − Pinocchio {:.1e} (LOCAL), {:.1e} (WORLD)",
                rel(ours, theirs),
                rel(&local, theirs),
                rel(&world, theirs),
                rel(ours, &local),
                rel(ours, &world)
            );
        }
        (a, b) => println!("accuracy chain_{n}: {:?} {:?}", a.err(), b.err()),
    }
}

fn one<S: Solver<NQ, NU, 0, 0, 0>, const NQ: usize, const NU: usize>(
    c: &mut Criterion,
    solver: &S,
    n: usize,
    coordinates: &[&str],
) {
    if let Some(path) = std::env::var_os("FLEXLOOP_PINOCCHIO_STATES")
        && let Ok(text) = std::fs::read_to_string(&path)
    {
        accuracy(solver, &text, n);
    }
    let (state, inputs): (State<NQ, NU>, Inputs<0, 0>) =
        random_state(&mut Rng::new(1), coordinates, solver.quaternions());
    c.benchmark_group("chains")
        .bench_function(BenchmarkId::new("generated", n), |b| {
            b.iter(|| solver.derivatives(black_box(&state), black_box(&inputs)).unwrap())
        });
}

fn chains(c: &mut Criterion) {
    one(c, &chain_8::Solver, 8, &chain_8::COORDINATES);
    one(c, &chain_16::Solver, 16, &chain_16::COORDINATES);
    one(c, &chain_32::Solver, 32, &chain_32::COORDINATES);
    one(c, &chain_64::Solver, 64, &chain_64::COORDINATES);
}

criterion_group!(benches, chains);
criterion_main!(benches);
