//! The generator's Jacobian ∂(q̇, U̇, λ)/∂(q, U, inputs) (forward mode over
//! the traced graph, evaluated at generation time: the one `linearize`
//! uses) against central differences of the dense reference formulation
//! (`flexloop_testkit::differences`), at random states.

mod common;

use common::{CONDITIONING, Rng, random_point};
use flexloop_codegen::eval::Evaluator;
use flexloop_codegen::ir::Settings;
use flexloop_model::{Model, Plan, load};
use flexloop_reference::Reference;
use flexloop_testkit::differences::{At, TOLERANCE, errors};
use std::path::Path;

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn compare(model: &Model, name: &str, states: usize, seed: u64) {
    let plan = Plan::new(model);
    let reference = Reference::new(model.clone());
    let settings = Settings {
        jacobian: true,
        ..Settings::default()
    };
    let evaluator =
        Evaluator::with_settings(model, &plan, settings).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut rng = Rng(seed);
    let mut worst = [0.0f64; 3];
    let mut i = 0;
    while i < states {
        let p = random_point(model, &plan, &mut rng);
        if reference.constraint_conditioning(&p.q).unwrap() < CONDITIONING {
            continue;
        }
        i += 1;
        let j = evaluator.evaluate(&p).unwrap().jacobian.unwrap();
        let at = At {
            q: p.q.clone(),
            u: p.u.clone(),
            inputs: p.inputs.clone(),
            prescribed: p.prescribed.clone(),
        };
        let errs = errors(&reference, &j, &at);
        for (b, e) in errs.iter().enumerate() {
            worst[b] = worst[b].max(*e);
            assert!(
                *e < TOLERANCE,
                "{name} state {i}: block {} off by {e:e}",
                ["q̇", "U̇", "λ"][b]
            );
        }
    }
    eprintln!(
        "{name}: worst relative error q̇ {:.1e} U̇ {:.1e} λ {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn bundled_mechanisms() {
    for f in [
        "pendulum",
        "double_pendulum",
        "four_bar",
        "slider_crank",
        "flexible_arm",
        "satellite_boom",
    ] {
        let path = root().join(format!("mechanisms/{f}.toml"));
        compare(&load(&path).unwrap(), f, 5, 11);
    }
}

#[test]
fn test_mechanisms() {
    for f in [
        "zoo_rigid",
        "loop_spherical",
        "loop_revolute",
        "loop_hooke",
        "loop_weld",
        "loop_components_flexible",
        "zoo_flexible",
    ] {
        let path = root().join(format!("reference/tests/data/{f}.toml"));
        compare(&load(&path).unwrap(), f, 3, 11);
    }
}

/// The paper's mechanisms and the prescribed-motion beam, one state each
/// (their Jacobians have 10⁵–10⁶ nodes).
#[test]
fn paper_mechanisms() {
    for f in [
        "whirling_chain_4",
        "multiloop_4",
        "antenna_spacecraft",
        "spin_up_beam",
    ] {
        let path = root().join(format!("mechanisms/{f}.toml"));
        compare(&load(&path).unwrap(), f, 1, 5);
    }
}

/// Seeded random mechanisms (every joint and loop kind, 0–6 modes,
/// prescribed dofs; `flexloop-testkit`).
#[test]
fn random_mechanisms() {
    for seed in 0..30 {
        let text = flexloop_testkit::random_mechanism(seed);
        let model = flexloop_model::load_str(&text, format!("random_{seed}.toml")).unwrap();
        compare(&model, &format!("random mechanism seed {seed}"), 1, seed);
    }
}
