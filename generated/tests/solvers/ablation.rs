//! The ablation build (no structure exploitation: zero blocks of spherical
//! and Hooke joints computed, constants not folded) computes the same
//! numbers with strictly more operations.

use flexloop_runtime::Solver;
use flexloop_testkit::Rng;
use flexloop_testkit::check::random_state;

/// Both builds perform the same algorithm; the dense one adds products with
/// exact zeros and ones, and sums in a different order inside dense
/// products, so results differ by rounding only (relative ~1e-15; 1e-12
/// allows for the conditioning of the loop solve).
const TOL: f64 = 1e-12;

fn same<A, B, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    a: &A,
    b: &B,
    coordinates: &[&str],
) where
    A: Solver<NQ, NU, NC, NI, NP>,
    B: Solver<NQ, NU, NC, NI, NP>,
{
    let mut rng = Rng::new(0xab1a7e);
    for _ in 0..20 {
        let (s, i) = random_state::<NQ, NU, NI, NP>(&mut rng, coordinates, a.quaternions());
        let (x, y) = (a.derivatives(&s, &i).unwrap(), b.derivatives(&s, &i).unwrap());
        let e = (x.rate.u - y.rate.u).norm() / y.rate.u.norm().max(1e-12);
        let l = (x.lambda - y.lambda).norm() / y.lambda.norm().max(1e-12);
        assert!(e < TOL && l < TOL, "U̇ {e:e}, λ {l:e}");
    }
}

macro_rules! ablation_test {
    ($name:ident, $fast:path, $dense:path) => {
        #[test]
        fn $name() {
            use $dense as d;
            use $fast as m;
            same::<_, _, { m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
                &m::Solver,
                &d::Solver,
                &m::COORDINATES,
            );
            eprintln!(
                "{}: {} flops specialized, {} dense ({:.2}x)",
                stringify!($name),
                m::FLOPS,
                d::FLOPS,
                d::FLOPS as f64 / m::FLOPS as f64
            );
            assert!(m::FLOPS < d::FLOPS);
        }
    };
}

ablation_test!(all_joint_kinds, crate::zoo_rigid, crate::zoo_rigid_dense);
ablation_test!(
    all_joint_kinds_flexible,
    crate::zoo_flexible,
    crate::zoo_flexible_dense
);
ablation_test!(spherical_loop, crate::loop_spherical, crate::loop_spherical_dense);
ablation_test!(hooke_loop, crate::loop_hooke, crate::loop_hooke_dense);
ablation_test!(
    hooke_loop_flexible,
    crate::loop_hooke_flexible,
    crate::loop_hooke_flexible_dense
);
