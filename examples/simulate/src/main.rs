//! A user's own mechanism simulated in a few lines (`cargo run -p
//! flexloop-example-simulate`): 5 s of `bar.toml` to `bar.csv`.

use flexloop_example_simulate::bar;
use flexloop_runtime::Inputs;
use flexloop_runtime::driver::{Columns, Options, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let columns = Columns::named(
        &bar::COORDINATES,
        &bar::SPEEDS,
        &bar::CONSTRAINTS,
        &bar::PRESCRIBED,
    );
    let options = Options {
        t_end: 5.0,
        ..Options::default()
    };
    let mut csv = std::io::BufWriter::new(std::fs::File::create("bar.csv")?);
    let no_inputs = |_: f64, _: &bar::State| Inputs::zeros();
    let run = simulate(
        &bar::Solver,
        bar::INITIAL,
        no_inputs,
        &options,
        &columns,
        &mut csv,
        |_| {},
    )?;
    let summary = run.summary;
    println!(
        "bar.csv: {} samples, {} steps, energy drift {:.1e} J; at t = {} s the angle is {:.6} rad",
        summary.samples, summary.stats.accepted, summary.max_energy_drift, run.t, run.state.q[0]
    );
    Ok(())
}
