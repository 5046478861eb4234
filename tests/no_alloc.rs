//! The DEM's per-step path allocates nothing once warm: a counting global allocator around
//! `DemPipeline::apply_forces` on a scene with contacts of several patterns.

mod common;
use common::*;
use rapier_rods::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn apply_forces_does_not_allocate() {
    let (mut w, _, brass, abs) = world(0.3, 0.6);
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
        .unwrap();
    // a pile: rods on the floor, crossing and parallel on top, one standing on its cap
    for i in 0..4 {
        w.insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 4.0 * R * i as f64, R)),
        )
        .unwrap();
    }
    w.insert_rod(
        RodBuilder::new(R, L, brass)
            .axis(Vector::Y)
            .translation(Vector::new(0.0, 0.0, 3.0 * R)),
    )
    .unwrap();
    w.insert_rod(RodBuilder::new(R, L, brass).translation(Vector::new(0.03, 0.03, 0.5 * L + R)))
        .unwrap();
    w.use_auto_time_step().unwrap();
    for _ in 0..2000 {
        w.step();
    }
    assert!(w.contacts().len() >= 5, "contacts {}", w.contacts().len());
    // one call on this state first: the contact list may grow to this state's count once
    let p = &mut w.physics;
    w.dem.apply_forces(
        &p.integration_parameters,
        &mut p.bodies,
        &mut p.colliders,
        &p.narrow_phase,
    );
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..1000 {
        let p = &mut w.physics;
        w.dem.apply_forces(
            &p.integration_parameters,
            &mut p.bodies,
            &mut p.colliders,
            &p.narrow_phase,
        );
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(
        after - before,
        0,
        "apply_forces allocated {} times in 1000 calls",
        after - before
    );
}
