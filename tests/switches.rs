//! How much the normal force jumps when a contact changes pattern, at a fixed geometry
//! sweep (bodies at rest, so only the elastic force). Run with `--nocapture` for the table.
//!
//! - parallel <-> inclined and cylinder-on-wall <-> cap-on-wall: continuous by construction
//!   (the larger of the two laws on rod pairs; shared load on a wall); the largest step
//!   between neighbouring samples across a switch is compared with the steps around it.
//! - inclined -> cap on cylinder -> cap on cap: the paper's own laws differ there; the jump is
//!   the ratio of eq 11 to eq 14 and of eq 10 to eq 11, checked against those ratios.

use rapier_rods::contact::geometry::RodAxis;
use rapier_rods::contact::law::{rod_rod_forces, rod_wall_forces};
use rapier_rods::contact::stiffness::{effective_modulus, inclined_cylinder_factor};
use rapier_rods::contact::{
    ContactEnd, ContactPattern, Kinematics, LawSettings, LineLaw, PairConstants,
};
use rapier_rods::prelude::Vector;

const R: f64 = 1.98e-3;
const H: f64 = 0.5 * 117.04e-3;

fn pair() -> PairConstants {
    PairConstants {
        e_star: effective_modulus(103e9, 0.35, 103e9, 0.35),
        friction: 0.0,
        restitution: 0.6,
        damping_ratio: 0.0,
        alpha: 0.0,
        end: ContactEnd::NonTensile,
    }
}

fn body(c: Vector) -> Kinematics {
    Kinematics {
        inv_mass: 1.0 / 0.0126,
        ..Kinematics::immovable(c)
    }
}

const SETTINGS: LawSettings = LawSettings {
    line_law: LineLaw::Fitted {
        max_line_load: 10.0,
    },
    dt: 1e-7,
};

fn rod(center: Vector, axis: Vector) -> RodAxis {
    RodAxis {
        center,
        axis: axis.normalize(),
        half_length: H,
        radius: R,
    }
}

/// The relative jump of the force across the pattern switch between parameters `lo` and `hi`
/// (where the patterns differ), located by bisection to 1e-14 of the interval: a continuous
/// force gives a jump that vanishes with the bracket, a discontinuous one a finite ratio.
fn jump(f: impl Fn(f64) -> (ContactPattern, f64), mut lo: f64, mut hi: f64) -> (f64, f64, f64) {
    let p_lo = f(lo).0;
    assert_ne!(p_lo, f(hi).0, "no switch in the interval");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid).0 == p_lo {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-14 * hi.abs().max(1e-300) {
            break;
        }
    }
    let (a, b) = (f(lo).1, f(hi).1);
    (0.5 * (lo + hi), (b - a).abs() / a.max(b), b / a)
}

/// The parallel/inclined switch (the Hertz ellipse spans the common stretch): eq 14 and the
/// line law are of the same order there. Measured, for full and partial overlap of the axes.
#[test]
fn parallel_to_inclined_jump_is_bounded() {
    for shift in [0.0, 0.5 * H] {
        let a = rod(Vector::ZERO, Vector::X);
        for delta in [1e-8, 1e-7, 1e-6] {
            // B turned about the contact normal by t (rad), shifted along A by `shift`
            let f = |t: f64| {
                let b = rod(
                    Vector::new(shift, 0.0, 2.0 * R - delta),
                    Vector::new(t.cos(), t.sin(), 0.0),
                );
                let f =
                    rod_rod_forces(&a, &body(a.center), &b, &body(b.center), &pair(), &SETTINGS)
                        .unwrap();
                (f.pattern, f.normal_force)
            };
            assert_eq!(f(0.0).0, ContactPattern::ParallelCylinders);
            assert_eq!(f(2f64.to_radians()).0, ContactPattern::InclinedCylinders);
            let (at, rel, ratio) = jump(f, 0.0, 2f64.to_radians());
            println!(
                "parallel->inclined, stretch {:.1} mm, delta {delta:e} m: switch at {:.4} deg, inclined/parallel force {ratio:.3} (jump {rel:.2})",
                (2.0 * H - shift) * 1e3,
                at.to_degrees()
            );
            assert!(ratio > 0.5 && ratio < 2.0, "ratio {ratio}");
        }
    }
}

#[test]
fn line_to_cap_on_a_wall_is_continuous() {
    let wall = Kinematics::immovable(Vector::ZERO);
    for delta in [1e-9, 1e-8, 1e-7] {
        // tilted by t (rad) about the lower cap, whose deepest point stays at depth delta
        let f = |t: f64| {
            let axis = Vector::new(t.cos(), 0.0, t.sin());
            let center = Vector::new(0.0, 0.0, R - delta + H * t.sin());
            let r = rod(center, axis);
            let f = rod_wall_forces(
                &r,
                &body(center),
                Vector::ZERO,
                Vector::Z,
                &wall,
                &pair(),
                &SETTINGS,
            )
            .unwrap();
            (f.pattern, f.normal_force)
        };
        assert_eq!(f(0.0).0, ContactPattern::CylinderWall);
        assert_eq!(f(1f64.to_radians()).0, ContactPattern::CapWall);
        let (at, rel, _) = jump(f, 0.0, 1f64.to_radians());
        println!(
            "cylinder->cap on wall, delta {delta:e} m: switch at {:.5} deg, jump {rel:.2e}",
            at.to_degrees()
        );
        assert!(rel < 1e-6, "jump {rel}");
    }
}

#[test]
fn jumps_between_point_patterns_are_the_papers_stiffness_ratios() {
    let delta = 1e-6;
    let a = rod(Vector::ZERO, Vector::X);
    for deg in [90.0f64, 45.0] {
        let t = deg.to_radians();
        // B, crossing at `deg`, slid along A's axis past A's end
        let f = |x: f64| {
            let b = rod(
                Vector::new(x, 0.0, 2.0 * R - delta),
                Vector::new(t.cos(), t.sin(), 0.0),
            );
            let f = rod_rod_forces(&a, &body(a.center), &b, &body(b.center), &pair(), &SETTINGS)
                .unwrap();
            (f.pattern, f.normal_force)
        };
        assert_eq!(f(H - 1e-3).0, ContactPattern::InclinedCylinders);
        let (_, _, ratio) = jump(f, H - 1e-3, H + 5e-5);
        let paper = 0.974f64.powf(-1.5) * (8.0f64 / 27.0).sqrt()
            / (2.0 / 3.0 * inclined_cylinder_factor(t));
        println!(
            "inclined({deg} deg)->cap_cylinder: force ratio {ratio:.4}, eq11/eq14 = {paper:.4}"
        );
        assert!((ratio / paper - 1.0).abs() < 1e-6);
    }
    // cap on cylinder -> cap on cap: a T sliding off A's end
    let f = |x: f64| {
        let b = rod(Vector::new(x, 0.0, H + 2.0 * R - delta), Vector::Z);
        let f =
            rod_rod_forces(&a, &body(a.center), &b, &body(b.center), &pair(), &SETTINGS).unwrap();
        (f.pattern, f.normal_force)
    };
    let (_, _, ratio) = jump(f, H - 1e-4, H + 1e-6);
    let paper = (2.0f64).sqrt() / 3.0 / (0.974f64.powf(-1.5) * (8.0f64 / 27.0).sqrt());
    println!("cap_cylinder->cap_cap: force ratio {ratio:.4}, eq10/eq11 = {paper:.4}");
    assert!((ratio / paper - 1.0).abs() < 1e-6);
}
