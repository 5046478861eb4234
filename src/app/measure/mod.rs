//! Bulk measurements over a [`Region`], as pure functions of the rods' states
//! ([`RodState`], taken from a world by [`rod_states`]) and the contact list
//! ([`RodWorld::contacts`]):
//!
//! - [`volume_fraction`]: the rods' exact volume inside the region over its volume;
//! - [`coordination`]: contacts per rod over the rods whose centre is inside;
//! - [`nematic_order`]: S2 and the director, from the eigen-decomposition of Q;
//! - [`mean_angle_deg`]: mean angle between the rods' axes and a direction, in [0°, 90°];
//! - [`kinetic_energy`]: translational and rotational kinetic energy of the rods inside;
//! - [`flow_rate`]: a mass flow rate with its uncertainty from a series of cumulative
//!   counts and masses (e.g. from a [`crate::app::sink::Sink`] or a [`PlaneCounter`]);
//! - [`Recorder`]: these sampled at an interval into a CSV file.
//!
//! "Inside" is by centre for counts, order and energy; the volume fraction takes each rod's
//! exact part inside.

mod contacts;
mod flow;
mod order;
pub mod quadrature;
mod recorder;
mod roots;
mod volume;

pub use contacts::{coordination, Coordination};
pub use flow::{flow_rate, FlowRate, FlowSample, PlaneCounter};
pub use order::{in_azimuthal_frame, mean_angle_deg, nematic_order, NematicOrder};
pub use recorder::{FlowDirection, MeasureRow, MeasureSpec, MeasureState, Recorder, COLUMNS};
pub use volume::{volume_fraction, volume_inside};

use crate::app::region::Region;
use crate::contact::geometry::RodAxis;
use crate::world::RodWorld;
use rapier3d_f64::math::Vector;

/// One rod's state, as the measurements need it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodState {
    /// The rod's index in the world.
    pub index: usize,
    /// Axis segment and radius.
    pub axis: RodAxis,
    /// Mass (kg).
    pub mass: f64,
    /// Principal moments of inertia `(I_x = I_y, I_z)` about the centre (kg m²), z along
    /// the axis.
    pub inertia: (f64, f64),
    /// Linear velocity (m/s).
    pub linvel: Vector,
    /// Angular velocity (rad/s, world frame).
    pub angvel: Vector,
}

/// The states of the world's rods still present, in index order.
pub fn rod_states(world: &RodWorld) -> Vec<RodState> {
    let mut out = Vec::with_capacity(world.dem.rod_count());
    for (h, shape, mat) in world.dem.present_rods() {
        let Some(rb) = world.physics.bodies.get(h.body) else {
            continue;
        };
        let density = world.dem.materials()[mat].density;
        let pose = rb.position();
        out.push(RodState {
            index: h.index,
            axis: RodAxis {
                center: pose.translation,
                axis: pose.rotation * Vector::Z,
                half_length: 0.5 * shape.length,
                radius: shape.radius,
            },
            mass: shape.mass(density),
            inertia: shape.principal_inertia(density),
            linvel: rb.linvel(),
            angvel: rb.angvel(),
        });
    }
    out
}

/// Kinetic energy of the rods whose centre is inside (J).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KineticEnergy {
    /// `Σ m v² / 2`.
    pub translational: f64,
    /// `Σ ω·I ω / 2`, with `I = I_x (1 - u u) + I_z u u` in the world frame.
    pub rotational: f64,
    /// Rods counted.
    pub rods: usize,
}

/// The kinetic energy of the rods whose centre is in the region.
pub fn kinetic_energy(rods: &[RodState], region: &Region) -> KineticEnergy {
    let mut e = KineticEnergy::default();
    for r in rods.iter().filter(|r| region.contains(r.axis.center)) {
        let (ix, iz) = r.inertia;
        let w = r.angvel;
        let wu = w.dot(r.axis.axis);
        e.translational += 0.5 * r.mass * r.linvel.length_squared();
        e.rotational += 0.5 * (ix * w.length_squared() + (iz - ix) * wu * wu);
        e.rods += 1;
    }
    e
}

/// Mean and sample standard deviation of repeated measurements (runs of a bulk case over
/// seeds); the deviation is 0 for one value, and both are NaN for none.
pub fn mean_sd(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = if xs.len() > 1 {
        xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}
