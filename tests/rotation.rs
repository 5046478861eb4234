//! Euler's equations (eq 2): rapier integrates a torque-free rod's rotation with the
//! gyroscopic term, so a symmetric rod spun about a tilted axis precesses in its body frame
//! at the analytic rate Ω = (I_z - I_x)/I_x ω_z, with energy and angular momentum conserved.

mod common;
use common::*;
use rapier_rods::prelude::*;

#[test]
fn torque_free_rod_precesses_at_the_analytic_rate() {
    let (mut w, _, brass, _) = world(0.0, 1.0);
    let shape = RodShape {
        radius: R,
        length: L,
    };
    let (ix, iz) = shape.principal_inertia(Material::BRASS.density);
    // 20 rad/s about the axis, 0.4 rad/s across it, at a DEM step (brass on brass is about
    // 2e-7 s): rapier's explicit, momentum-capped gyroscopic update loses energy as
    // (ω Δt)² per step, 3e-7 here over 1e5 steps, 1.3e-4 at 200 rad/s and 2e-7 s.
    let omega = Vector::new(0.4, 0.0, 20.0);
    let rod = w
        .insert_rod(RodBuilder::new(R, L, brass).angvel(omega))
        .unwrap();
    w.set_time_step(1e-7).unwrap();
    let body_omega = |w: &RodWorld| {
        let rb = w.rod_body(rod);
        rb.rotation().inverse() * rb.angvel()
    };
    let energy = |w: &RodWorld| {
        let b = body_omega(w);
        0.5 * (ix * (b.x * b.x + b.y * b.y) + iz * b.z * b.z)
    };
    let momentum = |w: &RodWorld| {
        let rb = w.rod_body(rod);
        let b = body_omega(w);
        *rb.rotation() * Vector::new(ix * b.x, ix * b.y, iz * b.z)
    };
    let (e0, l0) = (energy(&w), momentum(&w));
    let wz = body_omega(&w).z;
    let expected_rate = (iz - ix) / ix * wz;
    // unwrap the angle of the transverse body-frame angular velocity
    let mut angle = 0.0f64;
    let mut last = body_omega(&w).y.atan2(body_omega(&w).x);
    let steps = 100_000;
    for _ in 0..steps {
        w.step();
        let b = body_omega(&w);
        let a = b.y.atan2(b.x);
        let mut d = a - last;
        if d > std::f64::consts::PI {
            d -= 2.0 * std::f64::consts::PI;
        } else if d < -std::f64::consts::PI {
            d += 2.0 * std::f64::consts::PI;
        }
        angle += d;
        last = a;
    }
    let rate = angle / w.time();
    assert!(
        rel(rate, expected_rate) < 1e-5,
        "rate {rate} vs {expected_rate}"
    );
    let de = rel(energy(&w), e0);
    let dl = (momentum(&w) - l0).length() / l0.length();
    assert!(de < 1e-6, "energy drift {de}");
    assert!(dl < 1e-6, "angular momentum drift {dl}");
}
