//! The stack one call of each solver method takes, optimized: what a
//! `no_std` controller must leave its task for it.
//!
//! `cargo run --release -p flexloop-benches --features stiff --bin stack`
//!
//! Each probe runs one call on a thread with a given stack in a child
//! process (an overflow aborts it); a bisection finds the least stack that
//! runs the call, less the thread's own use (found the same way for a
//! call of known size, a 32 kB array). Smaller stacks than the platform's
//! least thread (16 kB on Linux) round up to it: calls that fit there
//! print as `fits`. The integrators' structs are boxed, so a step counts
//! only what the call itself holds; the Rosenbrock method's struct keeps a
//! Jacobian (8 (NQ+NU)² bytes and more) that a controller holds in a
//! `static` or its own state.

use flexloop_benches::with_jacobian as solvers;
use flexloop_runtime::{Adaptive, AdaptiveOptions, Embedded, Inputs, Jacobian, Rosenbrock, Solver, State};
use std::hint::black_box;
use std::process::Command;

/// What a probe calls once.
const METHODS: [&str; 4] = [
    "derivatives",
    "jacobian",
    "dormand_prince_step",
    "rosenbrock_step",
];

/// Runs `method` of `solver` once, from `state`, on a thread of `bytes`;
/// what the call works on is made before, outside that thread.
fn run<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: S,
    state: State<NQ, NU>,
    method: &str,
    bytes: usize,
) -> bool
where
    S: Solver<NQ, NU, NC, NI, NP> + Send + 'static,
{
    let inputs = Inputs::<NI, NP>::zeros();
    let options = AdaptiveOptions::default();
    let mut y = Box::new(state);
    let thread = std::thread::Builder::new().stack_size(bytes);
    let spawned = match method {
        "derivatives" => thread.spawn(move || {
            black_box(solver.derivatives(black_box(&y), &inputs).is_ok());
        }),
        "jacobian" => {
            let mut out = Box::new(Jacobian::<NQ, NU, NC, NI>::zeros());
            thread.spawn(move || {
                black_box(solver.jacobian(black_box(&y), &inputs, &mut out).is_ok());
                black_box(&out);
            })
        }
        "dormand_prince_step" => {
            let mut dp = Box::new(Adaptive::<NQ, NU, NI, NP>::new(Embedded::DormandPrince, options));
            thread.spawn(move || {
                black_box(dp.step(&solver, 0.0, &mut y, 1e-3, &mut |_, _| inputs).is_ok());
            })
        }
        "rosenbrock_step" => {
            let mut ros = Box::new(Rosenbrock::<NQ, NU, NC, NI>::new(options));
            thread.spawn(move || {
                black_box(ros.step(&solver, 0.0, &mut y, 1e-3, &mut |_, _| inputs).is_ok());
            })
        }
        "known" => thread.spawn(known),
        other => panic!("no method `{other}`"),
    };
    spawned.expect("a thread").join().is_ok()
}

/// The call of known size.
const KNOWN: usize = 32 << 10;

#[inline(never)]
fn known() {
    let a = [1u8; KNOWN];
    black_box(&a);
}

/// A thread's least stack: smaller requests round up to it.
const LEAST_THREAD: usize = 16 << 10;

/// Runs `method` of the solver named `name` on a thread of `bytes`.
fn dispatch(name: &str, method: &str, bytes: usize) -> bool {
    macro_rules! by_name {
        ($($m:ident),*) => {
            match name {
                $(stringify!($m) => run(solvers::$m::Solver, solvers::$m::INITIAL, method, bytes),)*
                other => panic!("no solver `{other}`"),
            }
        };
    }
    by_name!(
        chain_8_jacobian,
        chain_16_jacobian,
        chain_32_jacobian,
        whirling_chain_4_jacobian,
        whirling_chain_12_jacobian,
        multiloop_4_jacobian,
        multiloop_12_jacobian
    )
}

/// Whether a child process runs `method` of `name` on a thread of `bytes`.
fn fits(name: &str, method: &str, bytes: usize) -> bool {
    let me = std::env::current_exe().expect("the tool's own path");
    Command::new(me)
        .args(["probe", name, method, &bytes.to_string()])
        .stderr(std::process::Stdio::null())
        .status()
        .expect("the tool runs itself")
        .success()
}

/// The least thread stack (bytes, to 256) that runs the call.
fn least(name: &str, method: &str) -> usize {
    let (mut lo, mut hi) = (0usize, 1usize << 26);
    while hi - lo > 256 {
        let mid = (lo + hi) / 2;
        if fits(name, method, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let [_, probe, name, method, bytes] = &args[..]
        && probe == "probe"
    {
        let bytes: usize = bytes.parse().expect("a size in bytes");
        std::process::exit(if dispatch(name, method, bytes) { 0 } else { 1 });
    }
    let own = least("chain_8_jacobian", "known").saturating_sub(KNOWN);
    println!(
        "stack per call, kB (optimized; the thread's own use, {:.1} kB, taken off)",
        own as f64 / 1024.0
    );
    println!("{:<28}{}", "solver", METHODS.map(|m| format!("{m:>22}")).concat());
    for name in [
        "chain_8_jacobian",
        "chain_16_jacobian",
        "chain_32_jacobian",
        "whirling_chain_4_jacobian",
        "whirling_chain_12_jacobian",
        "multiloop_4_jacobian",
        "multiloop_12_jacobian",
    ] {
        let cells = METHODS.map(|m| {
            let needs = least(name, m);
            if needs < LEAST_THREAD {
                format!(
                    "{:>22}",
                    format!("fits {:.0}", (LEAST_THREAD - own) as f64 / 1024.0)
                )
            } else {
                format!("{:>22.1}", needs.saturating_sub(own) as f64 / 1024.0)
            }
        });
        println!("{name:<28}{}", cells.concat());
    }
}
