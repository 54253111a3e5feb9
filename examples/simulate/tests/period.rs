//! The example's run against a closed form: the small-amplitude period of
//! a uniform bar on a pin at its end, T = 2π √(2L / 3g).

use flexloop_example_simulate::bar;
use flexloop_runtime::Inputs;
use flexloop_runtime::driver::{Columns, Options, simulate};

#[test]
fn the_bar_swings_with_the_pendulum_period() {
    let columns = Columns::named(
        &bar::COORDINATES,
        &bar::SPEEDS,
        &bar::CONSTRAINTS,
        &bar::PRESCRIBED,
    );
    let options = Options {
        t_end: 5.0,
        output_interval: 1e-3,
        ..Options::default()
    };
    // Upward crossings of hanging-straight-down, interpolated between samples.
    let down = -core::f64::consts::FRAC_PI_2;
    let mut last: Option<(f64, f64)> = None;
    let mut crossings = Vec::new();
    let observe = |s: &flexloop_runtime::driver::Sample<'_, 1, 1, 0, 0>| {
        let x = s.state.q[0] - down;
        if let Some((t0, x0)) = last
            && x0 < 0.0
            && x >= 0.0
        {
            crossings.push(t0 + (s.t - t0) * x0 / (x0 - x));
        }
        last = Some((s.t, x));
    };
    let mut csv = Vec::new();
    let no_inputs = |_: f64, _: &bar::State| Inputs::zeros();
    simulate(
        &bar::Solver,
        bar::INITIAL,
        no_inputs,
        &options,
        &columns,
        &mut csv,
        observe,
    )
    .unwrap();
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    // The closed form with the first amplitude correction (θ₀ = 0.01 rad:
    // T₀ (1 + θ₀²/16), the next term is 11θ₀⁴/3072 ≈ 4e-11). Linear
    // interpolation across a 1 ms sample at the crossing, where θ is
    // nearly linear in t, and rtol 1e-8 stay below 1e-9 (seen: 4e-11).
    let theta0 = 0.01_f64;
    let exact =
        2.0 * core::f64::consts::PI * (2.0 * 0.8 / (3.0 * 9.81_f64)).sqrt() * (1.0 + theta0 * theta0 / 16.0);
    assert!(
        ((period - exact) / exact).abs() < 1e-9,
        "period {period} s, closed form {exact} s"
    );
    // The CSV has the slot names as columns.
    let header = String::from_utf8(csv)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(
        header.starts_with("t,pin.") && header.contains(",energy,"),
        "{header}"
    );
}
