//! The loop system's solve (paper Eq. 115) alone: the rank-revealing
//! elimination the generated solvers call (complete pivoting, minimum-norm
//! λ) beside the LU with partial pivoting they called before, on symmetric
//! positive definite systems of the sizes of the bundled mechanisms (2 rows:
//! four_bar, 5: a revolute loop, 9: multiloop_*, 12), and on a rank-deficient
//! one (9 rows of rank 6) that only the rank-revealing solve accepts.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use flexloop_runtime::linalg::{solve, solve_rank_revealing};
use std::hint::black_box;

/// J Jᵀ + shift I for a fixed pseudo-random J (N×K): rank K when shift = 0.
fn system<const N: usize>(k: usize, shift: f64) -> ([[f64; N]; N], [[f64; 1]; N]) {
    let j = |i: usize, c: usize| (((i * 7 + c * 3) % 5) as f64 - 2.0) + 0.1 * (i + 2 * c) as f64;
    let mut a = [[0.0; N]; N];
    for (r, row) in a.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = (0..k).map(|m| j(r, m) * j(c, m)).sum::<f64>() + if r == c { shift } else { 0.0 };
        }
    }
    let mut b = [[0.0; 1]; N];
    for (r, x) in b.iter_mut().enumerate() {
        x[0] = (0..N).map(|c| a[r][c] * (1.0 + c as f64)).sum();
    }
    (a, b)
}

fn sizes<const N: usize>(c: &mut Criterion) {
    let mut g = c.benchmark_group("loop_solve");
    let (a, b) = system::<N>(N, 1.0);
    g.bench_function(BenchmarkId::new("lu", N), |bench| {
        bench.iter(|| solve(black_box(a), black_box(b)))
    });
    g.bench_function(BenchmarkId::new("rank_revealing", N), |bench| {
        bench.iter(|| solve_rank_revealing(black_box(a), black_box(b)))
    });
    g.finish();
}

fn deficient(c: &mut Criterion) {
    let (a, b) = system::<9>(6, 0.0);
    assert_eq!(solve_rank_revealing(a, b).map(|(_, r)| r), Some(6.0));
    c.bench_function("loop_solve/rank_revealing_rank_6_of/9", |bench| {
        bench.iter(|| solve_rank_revealing(black_box(a), black_box(b)))
    });
}

criterion_group!(
    benches,
    sizes::<2>,
    sizes::<5>,
    sizes::<9>,
    sizes::<12>,
    deficient
);
criterion_main!(benches);
