//! The reference impact speed of the automatic step: the fastest approach the scene can make
//! from its initial state, unless the user gives one.
//!
//! Hertz contact durations shorten with the approach speed (`t ∝ v^(-1/5)`), so a step chosen
//! for 1 m/s under-resolves a faster impact. With no speed given, the step takes the larger
//! of [`DEFAULT_IMPACT_SPEED`] and `v0 + sqrt(2 |g| h)`: `v0` the fastest point of any rod now
//! (`|v| + |ω| (L/2 + r)`), `h` the height along gravity of everything bounded in the scene
//! (the rods with their caps, the bounded walls, and the region of [`RodWorld::set_region`]),
//! the speed a rod gains by falling over all of it. Friction and contacts only take energy
//! out, so no rod of a passive scene goes faster than that (a driven scene, e.g. a moving
//! wall, must give its speed).

use super::RodWorld;
use crate::timestep::DEFAULT_IMPACT_SPEED;
use rapier3d_f64::math::Vector;

/// The reference impact speed and where it comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactSpeed {
    /// The speed the step is judged at (m/s).
    pub speed: f64,
    /// The speed given by [`RodWorld::set_impact_speed`], if any (m/s).
    pub given: Option<f64>,
    /// The estimate `v0 + sqrt(2 |g| h)` (m/s).
    pub estimate: f64,
    /// `v0`: the fastest point of a rod now (m/s).
    pub initial_speed: f64,
    /// `h`: the height of the scene along gravity (m).
    pub fall_height: f64,
    /// `|g|` (m/s²).
    pub gravity: f64,
}

impl ImpactSpeed {
    /// The speed with its origin, for messages.
    pub fn describe(&self) -> String {
        match self.given {
            Some(v) => format!("{} m/s (impact_speed, as given)", num(v)),
            None if self.speed == DEFAULT_IMPACT_SPEED && self.estimate < self.speed => {
                format!("{DEFAULT_IMPACT_SPEED} m/s (the default)")
            }
            None => format!(
                "{} m/s (the fastest rod's {} m/s plus free fall over the scene's height {} m \
                 at |g| = {} m/s²)",
                num(self.speed),
                num(self.initial_speed),
                num(self.fall_height),
                num(self.gravity)
            ),
        }
    }

    /// Whether a given speed is below the estimate (the step may then under-resolve the
    /// fastest impacts).
    pub fn given_below_estimate(&self) -> bool {
        self.given.is_some_and(|v| v < self.estimate)
    }
}

/// A number for messages: as it is within 1e-3..1e6, else 4 digits in exponent form.
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-3..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:.3e}")
    }
}

impl RodWorld {
    /// The impact speed the automatic step is judged at: the given one
    /// ([`RodWorld::set_impact_speed`]), else the larger of 1 m/s and the fastest rod's
    /// speed plus free fall over the scene's height (see the module doc of
    /// `world::impact`).
    pub fn reference_impact_speed(&self) -> ImpactSpeed {
        let g = self.physics.gravity;
        // |g| without overflow for huge components (1e200 squared is infinite)
        let largest = g.abs().max_element();
        let g_len = if largest > 0.0 && largest.is_finite() {
            largest * (g / largest).length()
        } else {
            g.length()
        };
        let down = if g_len > 0.0 { g / g_len } else { Vector::ZERO };
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut include = |p: Vector, grow: f64| {
            let d = p.dot(down);
            low = low.min(d - grow);
            high = high.max(d + grow);
        };
        let mut v0 = 0.0f64;
        for (h, shape, _) in self.dem.present_rods() {
            let Some(rb) = self.physics.bodies.get(h.body) else {
                continue;
            };
            let half = 0.5 * shape.length;
            if rb.is_dynamic() {
                v0 = v0.max(rb.linvel().length() + rb.angvel().length() * (half + shape.radius));
            }
            let axis = *rb.rotation() * Vector::Z;
            include(rb.translation() - axis * half, shape.radius);
            include(rb.translation() + axis * half, shape.radius);
        }
        for k in 0..self.dem.walls().len() {
            let entry = self.dem.wall_entry(k);
            if !entry.geometry.is_bounded() {
                continue; // a half-space bounds nothing
            }
            if let Some(co) = self.physics.colliders.get(entry.handle.collider) {
                for corner in co.compute_aabb().vertices() {
                    include(corner, 0.0);
                }
            }
        }
        if let Some([min, max]) = self.region {
            for k in 0..8 {
                let pick = |axis: usize| if k >> axis & 1 == 0 { min } else { max };
                include(Vector::new(pick(0).x, pick(1).y, pick(2).z), 0.0);
            }
        }
        let fall_height = if high > low { high - low } else { 0.0 };
        // √(2 g h) as √(2h) √g: no overflow of the product for huge g
        let estimate = v0 + (2.0 * fall_height).sqrt() * g_len.sqrt();
        // an overflow (NaN from inf * 0) must not fall back to the default
        let estimate = if estimate.is_nan() {
            f64::INFINITY
        } else {
            estimate
        };
        ImpactSpeed {
            speed: self
                .impact_speed
                .unwrap_or_else(|| DEFAULT_IMPACT_SPEED.max(estimate)),
            given: self.impact_speed,
            estimate,
            initial_speed: v0,
            fall_height,
            gravity: g_len,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::MaterialSet;
    use crate::rod::RodBuilder;

    /// A rod at rest whose lowest and highest points are `h` apart along gravity `g`.
    fn world(g: Vector) -> (RodWorld, f64) {
        let mut w = RodWorld::new(MaterialSet::paper());
        let brass = w.dem.materials().id("brass").unwrap();
        w.set_gravity(g).unwrap();
        let (r, l) = (2e-3, 0.1);
        // standing along z: its extent along any gravity on z is L + 2r
        w.insert_rod(RodBuilder::new(r, l, brass).axis(Vector::Z))
            .unwrap();
        (w, l + 2.0 * r)
    }

    #[test]
    fn free_fall_of_huge_gravity_does_not_overflow() {
        for g in [9.81, 1e30, 1e200, 1e308] {
            let (w, h) = world(Vector::new(0.0, 0.0, -g));
            let speed = w.reference_impact_speed();
            assert_eq!(speed.gravity, g);
            assert!((speed.fall_height - h).abs() < 1e-12, "{g}");
            // √(2 g h), computed here in logarithms
            let expected = (0.5 * ((2.0 * h).ln() + g.ln())).exp();
            assert!(
                (speed.estimate - expected).abs() <= 1e-12 * expected,
                "{g}: {} against {expected}",
                speed.estimate
            );
        }
    }
}
