//! Head-on impacts without gravity: momentum conserved, rebound ratio equal to e.

mod common;
use common::*;
use rapier_rods::prelude::*;

fn speed_ratio_two_rods(
    e: f64,
    place: impl Fn(f64) -> (RodBuilder, RodBuilder),
    v: f64,
) -> (f64, f64, ContactPattern) {
    let (mut w, _, _, _) = world(0.0, e);
    let (a, b) = place(v);
    let ha = w.insert_rod(a).unwrap();
    let hb = w.insert_rod(b).unwrap();
    w.use_auto_time_step().unwrap();
    let momentum = |w: &RodWorld| {
        let (ra, rb) = (w.rod_body(ha), w.rod_body(hb));
        ra.linvel() * ra.mass() + rb.linvel() * rb.mass()
    };
    let p0 = momentum(&w);
    let v0 = (w.rod_body(ha).linvel() - w.rod_body(hb).linvel()).length();
    let mut pattern = None;
    let mut touched = false;
    for _ in 0..2_000_000 {
        w.step();
        if let Some(c) = w.contacts().first() {
            pattern = Some(c.pattern());
            touched = true;
        } else if touched {
            break;
        }
    }
    let v1 = (w.rod_body(ha).linvel() - w.rod_body(hb).linvel()).length();
    let dp = (momentum(&w) - p0).length() / p0.length().max(1e-300);
    (v1 / v0, dp, pattern.expect("no contact"))
}

#[test]
fn cap_on_cap_and_parallel_impacts_rebound_at_e_and_conserve_momentum() {
    let (_, acrylic, brass, _) = world(0.0, 0.5);
    for e in [0.3, 0.6, 0.9] {
        // end to end along x, brass into acrylic, 0.2 mm gap
        let cap = |v: f64| {
            (
                RodBuilder::new(R, L, brass)
                    .axis(Vector::X)
                    .linvel(Vector::new(v, 0.0, 0.0)),
                RodBuilder::new(R, L, acrylic)
                    .axis(Vector::X)
                    .translation(Vector::new(L + 2.0 * R + 2e-4, 0.0, 0.0)),
            )
        };
        let (ratio, dp, pattern) = speed_ratio_two_rods(e, cap, 0.5);
        assert_eq!(pattern, ContactPattern::CapCap);
        assert!(rel(ratio, e) < 0.01, "cap-cap e = {e}: {ratio}");
        assert!(dp < 1e-9, "cap-cap momentum {dp}");
        // side by side, approaching along y
        let par = |v: f64| {
            (
                RodBuilder::new(R, L, brass)
                    .axis(Vector::X)
                    .linvel(Vector::new(0.0, v, 0.0)),
                RodBuilder::new(R, L, brass)
                    .axis(Vector::X)
                    .translation(Vector::new(0.0, 2.0 * R + 2e-5, 0.0)),
            )
        };
        let (ratio, dp, pattern) = speed_ratio_two_rods(e, par, 0.1);
        assert_eq!(pattern, ContactPattern::ParallelCylinders);
        assert!(rel(ratio, e) < 0.01, "parallel e = {e}: {ratio}");
        assert!(dp < 1e-9, "parallel momentum {dp}");
    }
}

#[test]
fn cap_on_wall_impact_rebounds_at_e() {
    for e in [0.3, 0.6, 0.9] {
        let (mut w, _, brass, abs) = world(0.0, e);
        w.insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
            .unwrap();
        // standing on end, falling onto its cap at 0.5 m/s
        let rod = w
            .insert_rod(
                RodBuilder::new(R, L, brass)
                    .translation(Vector::new(0.0, 0.0, 0.5 * L + R + 1e-4))
                    .linvel(Vector::new(0.0, 0.0, -0.5)),
            )
            .unwrap();
        w.use_auto_time_step().unwrap();
        let mut touched = false;
        let mut pattern = None;
        while w.time() < 0.05 {
            w.step();
            if let Some(c) = w.contacts().first() {
                touched = true;
                pattern = Some(c.pattern());
            } else if touched {
                break;
            }
        }
        assert_eq!(pattern, Some(ContactPattern::CapWall));
        let v = w.rod_body(rod).linvel();
        assert!(rel(v.z / 0.5, e) < 0.01, "cap-wall e = {e}: {}", v.z / 0.5);
        assert!(v.x.abs() + v.y.abs() < 1e-12);
    }
}
