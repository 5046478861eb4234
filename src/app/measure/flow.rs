//! Mass flow: counting rods across a plane ([`PlaneCounter`]), and a rate with its
//! uncertainty from a series of cumulative counts and masses ([`flow_rate`]).

use crate::world::RodWorld;
use rapier3d_f64::math::Vector;

/// Cumulative count and mass at a time (from a sink or a plane counter).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlowSample {
    /// Time (s).
    pub time: f64,
    /// Rods so far (net, for a plane).
    pub count: f64,
    /// Their mass (kg).
    pub mass: f64,
}

/// A flow rate over a window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowRate {
    /// Mass flow rate (kg/s): the finite difference of the cumulative mass.
    pub mass_rate: f64,
    /// Its standard uncertainty (kg/s), taking the rods' passages as a Poisson process: the
    /// rate over sqrt(rods counted). `None` when no rod passed (the rate is then 0 with an
    /// unknown uncertainty).
    pub mass_uncertainty: Option<f64>,
    /// Rods per second.
    pub count_rate: f64,
    /// Rods counted in the window.
    pub count: f64,
    /// The window actually used (s): from the first sample at or after `from` to the last
    /// at or before `to`.
    pub window: (f64, f64),
}

/// The flow rate between `from` and `to` (s) from cumulative samples sorted by time; `None`
/// when fewer than two samples fall in the window.
pub fn flow_rate(samples: &[FlowSample], from: f64, to: f64) -> Option<FlowRate> {
    let first = samples.iter().find(|s| s.time >= from)?;
    let last = samples.iter().rev().find(|s| s.time <= to)?;
    let dt = last.time - first.time;
    if dt.is_nan() || dt <= 0.0 {
        return None;
    }
    let (dn, dm) = (last.count - first.count, last.mass - first.mass);
    let mass_rate = dm / dt;
    Some(FlowRate {
        mass_rate,
        mass_uncertainty: (dn.abs() > 0.0).then(|| mass_rate.abs() / dn.abs().sqrt()),
        count_rate: dn / dt,
        count: dn,
        window: (first.time, last.time),
    })
}

/// Counts rods whose centre crosses a plane, net: +1 (and the rod's mass) for a crossing
/// along the normal, -1 against it. Rods seen for the first time only set their side.
/// Buffers grow with the number of rods only, so [`PlaneCounter::update`] does not allocate
/// in a steady run.
#[derive(Clone, Debug)]
pub struct PlaneCounter {
    point: Vector,
    normal: Vector,
    side: Vec<i8>,
    /// Net rods across so far.
    pub count: i64,
    /// Net mass across so far (kg).
    pub mass: f64,
}

impl PlaneCounter {
    /// A counter for the plane through `point` with normal `normal` (any non-zero length).
    pub fn new(point: Vector, normal: Vector) -> Self {
        PlaneCounter {
            point,
            normal: normal.normalize(),
            side: Vec::new(),
            count: 0,
            mass: 0.0,
        }
    }

    /// Reads the world's rods and counts the crossings since the last update.
    pub fn update(&mut self, world: &RodWorld) {
        let n = world.dem.rod_count();
        if self.side.len() < n {
            self.side.resize(n, 0);
        }
        for (h, shape, mat) in world.dem.present_rods() {
            let Some(rb) = world.physics.bodies.get(h.body) else {
                continue;
            };
            let d = (rb.position().translation - self.point).dot(self.normal);
            let now: i8 = if d >= 0.0 { 1 } else { -1 };
            let before = self.side[h.index];
            if before != 0 && before != now {
                let m = shape.mass(world.dem.materials()[mat].density);
                self.count += now as i64;
                self.mass += now as f64 * m;
            }
            self.side[h.index] = now;
        }
    }

    /// The running totals as a sample at `time`.
    pub fn sample(&self, time: f64) -> FlowSample {
        FlowSample {
            time,
            count: self.count as f64,
            mass: self.mass,
        }
    }
}
