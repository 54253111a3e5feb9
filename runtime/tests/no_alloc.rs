//! No heap allocation per integrator step or projection, measured with a
//! counting global allocator (counts are per thread, so parallel tests in
//! other binaries or threads do not interfere).

mod common;

use common::{Circle, Oscillator, no_inputs};
use flexloop_runtime::{
    Adaptive, AdaptiveOptions, Embedded, NewtonOptions, RK4, State, Stats, Weighting, fixed_step,
    project_positions, project_velocities,
};
use nalgebra::{SVector, Vector1, Vector2};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn steps_and_projections_do_not_allocate() {
    let circle = Circle {
        radius: 1.0,
        second_circle: false,
        gravity: 9.81,
    };
    let osc = Oscillator { omega: 2.0 };
    let mut inputs = no_inputs();
    let mut y = State {
        q: Vector2::new(0.6, -0.8),
        u: Vector2::new(0.8, 0.6),
    };
    let mut stats = Stats::default();
    let n = allocations_in(|| {
        for i in 0..100 {
            fixed_step(
                &circle,
                &RK4,
                i as f64 * 1e-3,
                &mut y,
                1e-3,
                &mut inputs,
                &mut stats,
            )
            .unwrap();
        }
    });
    assert_eq!(n, 0, "RK4 steps allocated");
    for method in [Embedded::KuttaMerson, Embedded::DormandPrince] {
        let mut a = Adaptive::new(method, AdaptiveOptions::default());
        let mut z = State {
            q: Vector1::new(1.0),
            u: Vector1::new(0.0),
        };
        let n = allocations_in(|| {
            let mut t = 0.0;
            for _ in 0..100 {
                t = a.step(&osc, t, &mut z, 10.0, &mut no_inputs()).unwrap();
            }
        });
        assert_eq!(n, 0, "{method:?} steps allocated");
    }
    let free = SVector::<bool, 2>::repeat(true);
    let n = allocations_in(|| {
        for _ in 0..100 {
            y.q *= 1.001;
            let r = project_positions(
                &circle,
                &mut y.q,
                &free,
                Weighting::Euclidean,
                &NewtonOptions::default(),
            )
            .unwrap();
            assert!(r.converged);
            project_velocities(&circle, &mut y, &free, Weighting::Mass).unwrap();
        }
    });
    assert_eq!(n, 0, "projections allocated");
    let mut chord = flexloop_runtime::Chord::<1, 2>::default();
    let n = allocations_in(|| {
        for _ in 0..100 {
            y.q *= 1.001;
            y.u *= 1.001;
            let r = chord.project(&circle, &mut y, &NewtonOptions::default()).unwrap();
            assert!(r.converged);
        }
    });
    assert_eq!(n, 0, "chord projections allocated");
    // The counter works: a Vec allocates.
    assert_eq!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))), 1);
}
