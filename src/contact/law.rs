//! One contact's forces from its typed geometry ([`Contact`]), the pair's constants, the
//! contact's state and the two bodies' kinematics: the paper's section 3 put together. Pure
//! functions: no rapier sets, no handles.
//!
//! 1. **Elastic.** The line part follows eq 5 with the spring of eq 4 / eq 13 (or their exact
//!    inverse, [`LineLaw::Exact`]); each point part eq 8's `k δ^1.5` with `k = E* × (k/E*)`,
//!    the geometric factor of eqs 9, 10, 11, 14 that geometry has blended.
//! 2. **Effective mass at the contact point.** Restitution is defined at the contact point
//!    (Newton's rule), so the dashpots take the mass that the contact point presents along the
//!    normal, `1/m = Σ (1/m_i + (r_i × n)·I_i⁻¹(r_i × n))`, `r_i` from each centre of mass to
//!    the contact point (the force-weighted point of the parts); a head-on impact gives the
//!    reduced mass, a rod landing on one cap much less. The parts of one contact share that
//!    mass in proportion to their elastic forces, so together they damp the contact point as
//!    one contact would.
//! 3. **Damping.** Eq 6 (`c = 2 ζ sqrt(m k)`) for the line part, Tsuji's `α sqrt(m k) δ^(1/4)`
//!    for the points, ζ and α calibrated for the chosen contact end (see [`super::damping`]),
//!    acting on the normal velocity at the positions' time, with the onset correction.
//! 4. **Tangential** (eq 7 or the Mindlin spring, [`super::tangential`]) and **rolling**
//!    ([`super::rolling`]) once per contact, at the contact point, with the tangential
//!    effective mass there.
//!
//! A line part acts at the two Gauss points `±ℓ/(2√3)` of its loaded length around its
//! centroid, each with half the force and half the dashpot: the same force and moment as one
//! point, and a distributed dashpot's resistance to rocking about the centroid.

use super::damping::{linear_damping_coefficient, ContactEnd};
use super::geometry::{Contact, LinePart};
use super::pattern::ContactPattern;
use super::rolling::{rolling_resistance, Roll, RollingAxis};
use super::state::{rotate_into_plane, ContactState};
use super::stiffness::{line_contact_load, line_stiffness, LineLaw};
use super::tangential::{coulomb_tangential, mindlin_tangential, Slip, TangentialModel};
use super::Junctions;
use rapier3d_f64::math::{Matrix, Vector};

/// The constants of one pair of materials, computed once (the damping calibrations are not
/// free) and looked up per contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairConstants {
    /// Effective modulus E* (Pa).
    pub e_star: f64,
    /// Coulomb coefficient μ of eq 7.
    pub friction: f64,
    /// Coefficient of restitution e.
    pub restitution: f64,
    /// Damping ratio ζ of the linear laws (eq 6, `c = 2 ζ sqrt(m k)`), for the contact end.
    pub damping_ratio: f64,
    /// Tsuji's α of the Hertz laws (eq 8), for the contact end.
    pub alpha: f64,
    /// Whether the force may pull at the end of a contact.
    pub end: ContactEnd,
    /// The tangential law.
    pub tangential: TangentialModel,
    /// `4 G*/E*`: the Mindlin ratio of tangential to normal contact stiffness.
    pub shear_ratio: f64,
    /// Damping ratio of the tangential dashpot (eq 6's ζ for e).
    pub tangential_damping_ratio: f64,
    /// Rolling friction coefficient μ_r (0: none).
    pub rolling_friction: f64,
    /// Dashpot ratio η* of the rolling spring.
    pub rolling_damping: f64,
}

/// Settings shared by every contact of a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawSettings {
    /// How line contacts turn eq 4 / eq 13 into a force.
    pub line_law: LineLaw,
    /// How the point patterns meet.
    pub junctions: Junctions,
    /// The DEM time step (s).
    pub dt: f64,
}

/// What the contact law needs of a body: its centre of mass and velocities, and its inverse
/// mass and world inverse inertia (zero for a fixed body or a wall).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// World centre of mass (m).
    pub com: Vector,
    /// Linear velocity (m/s).
    pub linvel: Vector,
    /// Angular velocity (rad/s).
    pub angvel: Vector,
    /// Linear velocity at the time of the positions (m/s). Rapier's symplectic Euler is a
    /// leapfrog: positions at t_n, velocities at t_n - Δt/2. The dashpots of eqs 5 and 8
    /// want δ̇ at t_n; the pipeline extrapolates, `1.5 v_n - 0.5 v_(n-1)`. Acting on the
    /// lagging velocity instead is a first-order error in the rebound (+2.5% at e = 0.3 with
    /// 30 steps a contact); extrapolated, under 0.1%. At rest the two are equal, so the static
    /// overlap is untouched.
    pub linvel_now: Vector,
    /// Angular velocity at the time of the positions (rad/s), as `linvel_now`.
    pub angvel_now: Vector,
    /// 1/m (1/kg), 0 for an immovable body.
    pub inv_mass: f64,
    /// World inverse inertia tensor (1/(kg m²)), 0 for an immovable body.
    pub inv_inertia: Matrix,
}

impl Kinematics {
    /// An immovable body (a wall, a fixed rod) at rest.
    pub fn immovable(com: Vector) -> Self {
        Kinematics {
            com,
            linvel: Vector::ZERO,
            angvel: Vector::ZERO,
            linvel_now: Vector::ZERO,
            angvel_now: Vector::ZERO,
            inv_mass: 0.0,
            inv_inertia: Matrix::ZERO,
        }
    }

    /// Velocity of the body's material point at `p` (m/s).
    pub fn velocity_at(&self, p: Vector) -> Vector {
        self.linvel + self.angvel.cross(p - self.com)
    }

    /// Velocity at `p` at the time of the positions (m/s), see [`Kinematics::linvel_now`].
    pub fn velocity_now_at(&self, p: Vector) -> Vector {
        self.linvel_now + self.angvel_now.cross(p - self.com)
    }

    /// `1/m + (r × u)·I⁻¹(r × u)`: inverse effective mass at `p` along unit `u` (1/kg).
    pub fn inv_effective_mass(&self, p: Vector, u: Vector) -> f64 {
        if self.inv_mass == 0.0 {
            return 0.0; // an immovable body (its inverse inertia is zero too)
        }
        let ru = (p - self.com).cross(u);
        self.inv_mass + ru.dot(self.inv_inertia * ru)
    }

    /// `u·I⁻¹u`: inverse rotational inertia about unit `u` (1/(kg m²)).
    pub fn inv_inertia_about(&self, u: Vector) -> f64 {
        u.dot(self.inv_inertia * u)
    }
}

/// A force acting at one point: on the first body, its opposite on the second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointForce {
    /// Application point (m).
    pub point: Vector,
    /// Force on the first body (N).
    pub force: Vector,
}

/// The outcome of one contact between two bodies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForces {
    /// The pattern that carries most of the load.
    pub pattern: ContactPattern,
    /// Unit normal, from the second body towards the first.
    pub normal: Vector,
    /// Largest overlap of the contact (m).
    pub overlap: f64,
    /// Loaded length of the line part (m), 0 for a point contact.
    pub contact_length: f64,
    /// The contact point: where the tangential force acts (m).
    pub point: Vector,
    /// Normal force (N, positive when pushing the bodies apart).
    pub normal_force: f64,
    /// Tangential force on the first body (N).
    pub tangential_force: Vector,
    /// Rolling-resistance torque on the first body (N m), a couple.
    pub rolling_torque: Vector,
    /// Approach speed of the two bodies' material points at the contact point (m/s,
    /// positive when closing), at the positions' time.
    pub approach_speed: f64,
    /// Effective mass of the contact point along the normal (kg).
    pub normal_mass: f64,
    /// Elastic energy stored in the contact: normal, tangential and rolling springs (J).
    pub elastic_energy: f64,
    /// Rate at which the normal dashpots take energy (W).
    pub normal_dissipation: f64,
    /// Rate at which friction and the tangential and rolling dashpots take energy (W).
    pub tangential_dissipation: f64,
    /// The forces: the normal force at up to four points (a line acts at two, a wall adds
    /// two caps), the tangential force at the contact point.
    pub parts: [Option<PointForce>; 5],
}

/// One loaded spot: its elastic force and the stiffness and form its damping takes.
#[derive(Clone, Copy, Debug)]
struct Spot {
    point: Vector,
    elastic: f64,
    /// The spot's spring: `k` of eq 5 (N/m) for a linear spot, the Hertz constant of eq 8
    /// (N/m^1.5) for a point.
    stiffness: f64,
    /// The spot's overlap (m).
    overlap: f64,
    linear: bool,
}

impl Spot {
    /// The tangent stiffness `dF/dδ` (N/m).
    fn tangent_stiffness(&self) -> f64 {
        if self.linear {
            self.stiffness
        } else {
            1.5 * self.elastic / self.overlap
        }
    }
}

/// Elastic force of a line contact whose stiffness per unit length is that of length
/// `length`, loaded with `integral` (m²) over `loaded` (m), and the spring it acts as there.
fn line_elastic(law: LineLaw, line: &LinePart, e_star: f64) -> (f64, f64) {
    let (length, radius) = (line.stiffness_length, line.effective_radius);
    let (integral, loaded) = (line.profile.integral, line.profile.loaded_length);
    match law {
        LineLaw::Fitted { max_line_load } => {
            let k = line_stiffness(length, radius, e_star, max_line_load);
            (k * integral / length, k * loaded / length)
        }
        LineLaw::Exact => {
            let mean = integral / loaded;
            let p = line_contact_load(mean, length, radius, e_star) / length * loaded;
            (p, p / mean)
        }
    }
}

/// The loaded spots of a contact: the line's two Gauss points, then the points.
fn spots(contact: &Contact, law: LineLaw, e_star: f64) -> ([Option<Spot>; 4], f64) {
    let mut out = [None; 4];
    let mut energy = 0.0;
    if let Some(line) = contact.line {
        let (elastic, k) = line_elastic(law, &line, e_star);
        let (elastic, k) = (elastic * line.weight, k * line.weight);
        if elastic > 0.0 {
            let offset = line.direction * (line.profile.loaded_length / (2.0 * 3f64.sqrt()));
            let mean = line.profile.integral / line.profile.loaded_length;
            for (i, sign) in [-1.0, 1.0].into_iter().enumerate() {
                out[i] = Some(Spot {
                    point: line.center + offset * sign,
                    elastic: 0.5 * elastic,
                    stiffness: 0.5 * k,
                    overlap: mean,
                    linear: true,
                });
            }
            energy += 0.5 * elastic * line.profile.integral_sq / line.profile.integral;
        }
    }
    for (slot, part) in out[2..].iter_mut().zip(contact.points.iter()) {
        if let Some(p) = part {
            let k = p.weight * e_star * p.stiffness_per_modulus;
            let elastic = k * p.overlap * p.overlap.sqrt();
            *slot = Some(Spot {
                point: p.point,
                elastic,
                stiffness: k,
                overlap: p.overlap,
                linear: false,
            });
            energy += 0.4 * elastic * p.overlap;
        }
    }
    (out, energy)
}

/// The forces of one contact of body 1 on body 2, updating the contact's `state`; `None` if
/// neither body can move. `rolling` is the contact's rolling axis, if it has one.
pub fn contact_forces(
    contact: &Contact,
    b1: &Kinematics,
    b2: &Kinematics,
    pair: &PairConstants,
    settings: &LawSettings,
    rolling: Option<RollingAxis>,
    state: &mut ContactState,
) -> Option<ContactForces> {
    let n = contact.normal;
    let (spots, mut elastic_energy) = spots(contact, settings.line_law, pair.e_star);
    let total: f64 = spots.iter().flatten().map(|s| s.elastic).sum();
    if total <= 0.0 {
        return None;
    }
    let point = spots
        .iter()
        .flatten()
        .fold(Vector::ZERO, |acc, s| acc + s.point * (s.elastic / total));
    let inv_normal = b1.inv_effective_mass(point, n) + b2.inv_effective_mass(point, n);
    if inv_normal <= 0.0 {
        return None;
    }
    let normal_mass = 1.0 / inv_normal;
    let dt = settings.dt;
    let mut parts = [None; 5];
    let (mut normal_force, mut normal_dissipation, mut normal_stiffness) = (0.0, 0.0, 0.0);
    for (part, spot) in parts.iter_mut().zip(&spots) {
        let Some(spot) = spot else { continue };
        let mass = normal_mass * spot.elastic / total;
        let rate = -(b1.velocity_now_at(spot.point) - b2.velocity_now_at(spot.point)).dot(n);
        // `c` of eq 5 or `α sqrt(m k) δ^(1/4)` of eq 8, and the damping impulse since the
        // onset per unit `c × δ`: 1 for the linear dashpot, 4/5 for Tsuji's.
        let (c, onset_share) = if spot.linear {
            (
                linear_damping_coefficient(mass, spot.stiffness, pair.damping_ratio),
                1.0,
            )
        } else {
            (
                pair.alpha * (mass * spot.stiffness).sqrt() * spot.overlap.sqrt().sqrt(),
                0.8,
            )
        };
        let mut damping = c * rate;
        // Onset correction. The dashpot force rises steeply when the contact begins, inside a
        // step (it jumps to c δ̇ for eq 5, and grows as δ^(1/4) for eq 8). The force at t_n
        // stands for [t_n - Δt/2, t_n + Δt/2], while the exact damping impulse since the
        // onset is `onset_share × c × δ_n`: a contact that began during the last step
        // (δ < δ̇ Δt) gets the difference.
        if rate > 0.0 && spot.overlap < rate * dt {
            damping += c * (onset_share * spot.overlap - 0.5 * rate * dt) / dt;
        }
        let mut force = spot.elastic + damping;
        if pair.end == ContactEnd::NonTensile {
            force = force.max(0.0);
        }
        normal_force += force;
        normal_dissipation += (force - spot.elastic) * rate;
        normal_stiffness += spot.tangent_stiffness();
        *part = Some(PointForce {
            point: spot.point,
            force: n * force,
        });
    }

    let v = b1.velocity_at(point) - b2.velocity_at(point);
    let v_now = b1.velocity_now_at(point) - b2.velocity_now_at(point);
    let slip_velocity = v - n * v.dot(n);
    let slip_now = v_now - n * v_now.dot(n);
    let direction = [slip_velocity, rotate_into_plane(state.tangential_force, n)]
        .into_iter()
        .find(|d| d.length_squared() > 0.0)
        .map_or_else(|| super::geometry::any_perpendicular(n), Vector::normalize);
    let inv_tangential =
        b1.inv_effective_mass(point, direction) + b2.inv_effective_mass(point, direction);
    let slip = Slip {
        normal: n,
        velocity: slip_velocity,
        velocity_now: slip_now,
        mass: 1.0 / inv_tangential,
        normal_force,
        friction: pair.friction,
        dt,
    };
    let shear_stiffness = pair.shear_ratio * normal_stiffness;
    let stored_before = if shear_stiffness > 0.0 {
        0.5 * state.tangential_force.length_squared() / shear_stiffness
    } else {
        0.0
    };
    let tangential = match pair.tangential {
        TangentialModel::Coulomb => {
            state.tangential_force = Vector::ZERO;
            coulomb_tangential(&slip)
        }
        TangentialModel::Mindlin => mindlin_tangential(
            &slip,
            &mut state.tangential_force,
            shear_stiffness,
            pair.tangential_damping_ratio,
        ),
    };
    elastic_energy += tangential.stored_energy;
    let mut tangential_dissipation =
        -tangential.force.dot(slip_now) - (tangential.stored_energy - stored_before) / dt;
    parts[4] = Some(PointForce {
        point,
        force: tangential.force,
    });

    let mut rolling_torque = Vector::ZERO;
    match rolling {
        Some(axis) if pair.rolling_friction > 0.0 => {
            let u = axis.axis;
            let inv_inertia = b1.inv_inertia_about(u) + b2.inv_inertia_about(u);
            let roll = Roll {
                axis,
                rate: (b1.angvel - b2.angvel).dot(u),
                rate_now: (b1.angvel_now - b2.angvel_now).dot(u),
                inertia: if inv_inertia > 0.0 {
                    1.0 / inv_inertia
                } else {
                    0.0
                },
                normal_stiffness,
                normal_force,
                friction: pair.rolling_friction,
                damping_ratio: pair.rolling_damping,
                dt,
            };
            let k = 2.25 * normal_stiffness * (pair.rolling_friction * axis.radius).powi(2);
            let before = 0.5 * state.rolling_torque.length_squared() / k;
            let (torque, stored) = rolling_resistance(&roll, &mut state.rolling_torque);
            rolling_torque = torque;
            elastic_energy += stored;
            tangential_dissipation += -torque.dot(u) * roll.rate_now - (stored - before) / dt;
        }
        _ => state.rolling_torque = Vector::ZERO,
    }

    Some(ContactForces {
        pattern: contact.pattern,
        normal: n,
        overlap: contact.overlap,
        contact_length: contact.line_length(),
        point,
        normal_force,
        tangential_force: tangential.force,
        rolling_torque,
        approach_speed: -v_now.dot(n),
        normal_mass,
        elastic_energy,
        normal_dissipation,
        tangential_dissipation,
        parts,
    })
}
