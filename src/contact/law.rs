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

use super::damping::ContactEnd;
use super::geometry::{Contact, LinePart, LineSpring};
use super::pattern::ContactPattern;
use super::rolling::{rolling_resistance, Roll, RollingAxis};
use super::state::{rotate_into_plane, ContactState};
use super::stiffness::{line_contact_load, line_stiffness, line_stiffness_on_strip, LineLaw};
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
    /// The part of the normal force the line part carries (N).
    pub line_force: f64,
    /// Tangential force on the first body (N).
    pub tangential_force: Vector,
    /// Rolling-resistance torque on the first body (N m), a couple.
    pub rolling_torque: Vector,
    /// Total force on the first body (N); the second body gets its opposite.
    pub force: Vector,
    /// Total torque on the first body about its centre of mass (N m).
    pub torque1: Vector,
    /// Total torque on the second body about its centre of mass (N m).
    pub torque2: Vector,
    /// Approach speed of the two bodies' material points at the contact point (m/s,
    /// positive when closing), at the positions' time.
    pub approach_speed: f64,
    /// Effective mass of the contact point along the normal (kg).
    pub normal_mass: f64,
    /// Elastic energy stored in the contact: normal, tangential and rolling springs (J).
    pub elastic_energy: f64,
    /// The part of `elastic_energy` in the tangential (Mindlin) spring, `½ |F_s|²/k_t` (J).
    pub tangential_energy: f64,
    /// The part of `elastic_energy` in the rolling spring, `½ M_k²/k_r` (J).
    pub rolling_energy: f64,
    /// Rate at which the normal dashpots take energy (W).
    pub normal_dissipation: f64,
    /// Rate at which friction and the tangential and rolling dashpots take energy (W).
    pub tangential_dissipation: f64,
    /// Power the tangential force takes from the bodies, `-F_t·v_t` with the slip at the
    /// positions' time (W): what friction dissipates plus what the tangential spring stores.
    pub tangential_power: f64,
    /// Power the rolling torque takes from the bodies, `-M_r ω_r` at the positions' time (W).
    pub rolling_power: f64,
}

/// The loaded spots of a contact, at most four: the line's two Gauss points, then the points.
#[derive(Clone, Copy, Debug, Default)]
struct Spots {
    /// Offset of each spot from the contact point (m).
    offset: [Vector; 4],
    /// The direction of each spot's normal force: the contact's normal, or the line's own
    /// at its Gauss points (two skewed rods).
    normal: [Vector; 4],
    /// Whether any spot has a normal of its own.
    own_normals: bool,
    elastic: [f64; 4],
    /// `sqrt(elastic)` (N^0.5): the `sqrt(F_i)` of the spot's mass share `sqrt(m F_i/F)` in its
    /// damping (taken once for the line's two Gauss points, whose forces are equal).
    root_elastic: [f64; 4],
    /// `c` of eq 5 per unit `sqrt(m)` (linear), or `α sqrt(k) δ^(1/4)` of eq 8 (Hertz).
    damping_per_root_mass: [f64; 4],
    /// Tangent stiffness `dF/dδ` (N/m).
    tangent: [f64; 4],
    overlap: [f64; 4],
    /// Damping impulse since the onset per unit `c δ`: 1 linear, 4/5 Tsuji.
    onset_share: [f64; 4],
    count: usize,
    line_force: f64,
    energy: f64,
    /// The force-weighted contact point the offsets are from (m).
    point: Vector,
    /// The spots' elastic forces summed (N).
    total: f64,
}

/// Elastic force of a line contact whose stiffness per unit length is that of length
/// `length`, loaded with `integral` (m²) over `loaded` (m), and the spring it acts as there.
fn line_elastic(law: LineLaw, line: &LinePart, e_star: f64) -> (f64, f64) {
    let (length, radius) = (line.stiffness_length, line.effective_radius);
    let (integral, loaded) = (line.profile.integral, line.profile.loaded_length);
    match law {
        LineLaw::Fitted { max_line_load } => {
            let k = match line.spring {
                LineSpring::FitLogHalfWidth(strip) => {
                    line_stiffness_on_strip(length, strip, e_star)
                }
                _ => line_stiffness(length, radius, e_star, max_line_load),
            };
            (k * integral / length, k * loaded / length)
        }
        LineLaw::Exact => {
            let mean = integral / loaded;
            let p = line_contact_load(mean, length, radius, e_star) / length * loaded;
            (p, p / mean)
        }
    }
}

/// The loaded spots of a contact, their elastic forces and damping factors, with offsets
/// from the force-weighted contact point, into `s` (fresh: [`Spots::on`]). Filled in place,
/// not returned: it is large, and returning it is a copy in the per-contact path.
fn load_spots(s: &mut Spots, contact: &Contact, law: LineLaw, pair: &PairConstants) {
    let mut points = [Vector::ZERO; 4];
    let e_star = pair.e_star;
    if let Some(line) = &contact.line {
        let (elastic, k) = match line.spring {
            LineSpring::PerLength(kappa) if kappa.is_finite() => (
                kappa * line.profile.integral * line.weight,
                kappa * line.profile.loaded_length * line.weight,
            ),
            _ => {
                let (f, k) = line_elastic(law, line, e_star);
                (f * line.weight, k * line.weight)
            }
        };
        if elastic > 0.0 {
            let offset = line.direction * (line.profile.loaded_length / (2.0 * 3f64.sqrt()));
            let mean = line.profile.integral / line.profile.loaded_length;
            // each Gauss point: half the force and half the spring, and its share of the mass:
            // c_i = 2 ζ sqrt(m_i k/2), with m_i = m F_i/F applied by the caller
            let c = pair.damping_ratio * (2.0 * k).sqrt();
            let root_half = (0.5 * elastic).sqrt();
            for (gauss, sign) in [-1.0, 1.0].into_iter().enumerate() {
                let i = s.count;
                match line.spots {
                    Some(spots) => {
                        (points[i], s.normal[i]) = spots[gauss];
                        s.own_normals = true;
                    }
                    None => points[i] = line.center + offset * sign,
                }
                s.elastic[i] = 0.5 * elastic;
                s.root_elastic[i] = root_half;
                s.tangent[i] = 0.5 * k;
                s.damping_per_root_mass[i] = c;
                s.overlap[i] = mean;
                s.onset_share[i] = 1.0;
                s.count += 1;
            }
            s.line_force = elastic;
            s.energy += 0.5 * elastic * line.profile.integral_sq / line.profile.integral;
        }
    }
    for p in contact.points.iter().flatten() {
        let k = p.weight * e_star * p.stiffness_per_modulus;
        let root = p.overlap.sqrt();
        let elastic = k * p.overlap * root;
        let i = s.count;
        points[i] = p.point;
        if let Some(normal) = p.normal {
            s.normal[i] = normal;
            s.own_normals = true;
        }
        s.elastic[i] = elastic;
        s.root_elastic[i] = elastic.sqrt();
        s.tangent[i] = 1.5 * k * root;
        s.damping_per_root_mass[i] = pair.alpha * k.sqrt() * root.sqrt();
        s.overlap[i] = p.overlap;
        s.onset_share[i] = 0.8;
        s.count += 1;
        s.energy += 0.4 * elastic * p.overlap;
    }
    let total: f64 = s.elastic[..s.count].iter().sum();
    let mut point = Vector::ZERO;
    if total > 0.0 {
        for (p, e) in points.iter().zip(&s.elastic).take(s.count) {
            point += *p * (e / total);
        }
        for (o, p) in s.offset.iter_mut().zip(&points).take(s.count) {
            *o = *p - point;
        }
    }
    s.point = point;
    s.total = total;
}

impl Spots {
    /// No spots yet, on the contact's normal.
    fn on(normal: Vector) -> Self {
        Spots {
            normal: [normal; 4],
            ..Spots::default()
        }
    }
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
    let mut spots = Spots::on(n);
    load_spots(&mut spots, contact, settings.line_law, pair);
    let (point, total) = (spots.point, spots.total);
    if total <= 0.0 {
        return None;
    }
    let inv_normal = b1.inv_effective_mass(point, n) + b2.inv_effective_mass(point, n);
    if inv_normal <= 0.0 {
        return None;
    }
    let normal_mass = 1.0 / inv_normal;
    let dt = settings.dt;
    // relative velocity of the material points at the contact point, and the relative spin:
    // at a spot d away, v(d) = v + w × d
    let (r1, r2) = (point - b1.com, point - b2.com);
    let v = (b1.linvel + b1.angvel.cross(r1)) - (b2.linvel + b2.angvel.cross(r2));
    let v_now =
        (b1.linvel_now + b1.angvel_now.cross(r1)) - (b2.linvel_now + b2.angvel_now.cross(r2));
    let w_now = b1.angvel_now - b2.angvel_now;
    let approach_now = -v_now.dot(n);
    let root_mass_per_total = (normal_mass / total).sqrt();
    let (mut normal_force, mut normal_dissipation, mut normal_stiffness) = (0.0, 0.0, 0.0);
    let (mut moment, mut spot_forces) = (Vector::ZERO, Vector::ZERO);
    for i in 0..spots.count {
        let (elastic, overlap, d) = (spots.elastic[i], spots.overlap[i], spots.offset[i]);
        let spot_normal = spots.normal[i];
        // the spot's share of the contact point's mass, m × F_i/F, under the square root
        let c = spots.damping_per_root_mass[i] * root_mass_per_total * spots.root_elastic[i];
        let rate = -v_now.dot(spot_normal) - w_now.cross(d).dot(spot_normal);
        let mut damping = c * rate;
        // Onset correction. The dashpot force rises steeply when the contact begins, inside a
        // step (it jumps to c δ̇ for eq 5, and grows as δ^(1/4) for eq 8). The force at t_n
        // stands for [t_n - Δt/2, t_n + Δt/2], while the exact damping impulse since the
        // onset is `onset_share × c × δ_n`: a contact that began during the last step
        // (δ < δ̇ Δt) gets the difference.
        // `&`, not `&&`: at rest the rate's sign is noise, and a branch on it alone mispredicts
        if (rate > 0.0) & (overlap < rate * dt) {
            damping += c * (spots.onset_share[i] * overlap - 0.5 * rate * dt) / dt;
        }
        let mut force = elastic + damping;
        if pair.end == ContactEnd::NonTensile {
            force = force.max(0.0);
        }
        normal_force += force;
        normal_dissipation += (force - elastic) * rate;
        normal_stiffness += spots.tangent[i];
        moment += d.cross(spot_normal) * force;
        spot_forces += spot_normal * force;
    }

    let slip_velocity = v - n * v.dot(n);
    let slip_now = v_now - n * v_now.dot(n);
    // the slip's direction, else the spring's (turned into the plane only when needed: a
    // square root and a division), else any
    let direction = if slip_velocity.length_squared() > 0.0 {
        slip_velocity.normalize()
    } else {
        let spring = rotate_into_plane(state.tangential_force, n);
        if spring.length_squared() > 0.0 {
            spring.normalize()
        } else {
            super::geometry::any_perpendicular(n)
        }
    };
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
    // (no spring, no division: the Coulomb law keeps none)
    let stored_before = if shear_stiffness > 0.0 && state.tangential_force != Vector::ZERO {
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
    let mut elastic_energy = spots.energy + tangential.stored_energy;
    let mut tangential_dissipation =
        -tangential.force.dot(slip_now) - (tangential.stored_energy - stored_before) / dt;

    let (tangential_energy, tangential_power) =
        (tangential.stored_energy, -tangential.force.dot(slip_now));
    let (mut rolling_energy, mut rolling_power) = (0.0, 0.0);
    let mut rolling_torque = Vector::ZERO;
    match rolling {
        Some(axis) if pair.rolling_friction > 0.0 => {
            let u = axis.axis;
            let inv_inertia = b1.inv_inertia_about(u) + b2.inv_inertia_about(u);
            let roll = Roll {
                axis,
                rate: (b1.angvel - b2.angvel).dot(u),
                rate_now: w_now.dot(u),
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
            rolling_energy = stored;
            rolling_power = -torque.dot(u) * roll.rate_now;
            tangential_dissipation += rolling_power - (stored - before) / dt;
        }
        _ => state.rolling_torque = Vector::ZERO,
    }

    // the normal forces act at the spots (their moment about the contact point), the
    // tangential force at the contact point
    // (on one normal, the sum along it: the same bits as the spots' sum, cheaper)
    let normal_part = if spots.own_normals {
        spot_forces
    } else {
        n * normal_force
    };
    let force = normal_part + tangential.force;
    let torque1 = r1.cross(force) + moment + rolling_torque;
    let torque2 = -(r2.cross(force) + moment + rolling_torque);
    Some(ContactForces {
        pattern: contact.pattern,
        normal: n,
        overlap: contact.overlap,
        contact_length: contact.line_length(),
        point,
        normal_force,
        line_force: spots.line_force,
        tangential_force: tangential.force,
        rolling_torque,
        force,
        torque1,
        torque2,
        approach_speed: approach_now,
        normal_mass,
        elastic_energy,
        tangential_energy,
        rolling_energy,
        normal_dissipation,
        tangential_dissipation,
        tangential_power,
        rolling_power,
    })
}
