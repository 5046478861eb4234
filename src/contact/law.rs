//! One contact's forces from its geometry, the pair's constants and the bodies' velocities:
//! the paper's section 3 put together. Pure functions: no rapier sets, no handles.

use super::damping::{linear_damping_coefficient, ContactEnd};
use super::friction::coulomb_friction;
use super::geometry::{
    axis_overlap, line_profile_3, rod_rod_contact, rod_wall_contact, RodAxis, RodRodParts,
};
use super::pattern::ContactPattern;
use super::stiffness::{
    cap_cap_stiffness, cap_cylinder_stiffness, cap_wall_stiffness,
    crossed_cylinder_major_semi_axis, inclined_cylinder_stiffness, line_contact_load,
    line_stiffness, LineLaw,
};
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
    /// Damping ratio ζ of the linear laws (eq 6, `c = 2 ζ sqrt(m k)`).
    pub damping_ratio: f64,
    /// Tsuji's α of the Hertz laws (eq 8).
    pub alpha: f64,
    /// Whether the force may pull at the end of a contact.
    pub end: ContactEnd,
}

/// Settings shared by every contact of a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawSettings {
    /// How line contacts turn eq 4 / eq 13 into a force.
    pub line_law: LineLaw,
    /// The DEM time step (s), for the stick limit of friction.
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

    /// `1/m + (r × u)·I⁻¹(r × u)`: inverse effective mass at `p` along unit `u`.
    pub fn inv_effective_mass(&self, p: Vector, u: Vector) -> f64 {
        if self.inv_mass == 0.0 {
            return 0.0; // an immovable body (its inverse inertia is zero too)
        }
        let ru = (p - self.com).cross(u);
        self.inv_mass + ru.dot(self.inv_inertia * ru)
    }
}

/// A force acting at one point: on the first body, its opposite on the second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointForce {
    /// Application point (m).
    pub point: Vector,
    /// Force on the first body (N), normal and tangential parts together.
    pub force: Vector,
}

/// The outcome of one contact between two bodies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForces {
    /// The pattern: for a rod on a wall the part (line or caps) that carries more of the load.
    pub pattern: ContactPattern,
    /// Unit normal, from the second body towards the first.
    pub normal: Vector,
    /// Largest overlap of the contact (m).
    pub overlap: f64,
    /// Loaded length of a line contact (m), 0 for a point contact.
    pub contact_length: f64,
    /// Sum of the normal force magnitudes (N, positive when pushing the bodies apart).
    pub normal_force: f64,
    /// Sum of the tangential forces on the first body (N).
    pub tangential_force: Vector,
    /// Elastic energy stored in the contact (J).
    pub elastic_energy: f64,
    /// The forces, up to four (a line contact acts at two points; a wall adds two caps).
    pub parts: [Option<PointForce>; 4],
}

impl ContactForces {
    /// Force-weighted contact point (the point of the single part for rod-rod contacts).
    pub fn point(&self) -> Vector {
        let (mut sum, mut w) = (Vector::ZERO, 0.0);
        for p in self.parts.iter().flatten() {
            let f = p.force.length();
            sum += p.point * f;
            w += f;
        }
        if w > 0.0 {
            sum / w
        } else {
            self.parts
                .iter()
                .flatten()
                .next()
                .map_or(Vector::ZERO, |p| p.point)
        }
    }
}

/// One loaded spot: its elastic force and the stiffness and form its damping takes.
struct Spot {
    point: Vector,
    normal: Vector,
    elastic: f64,
    /// `c` of eq 5 (N s/m) for a linear spot, or `α sqrt(m k) δ^(1/4)` of eq 8 for Hertz.
    damping: f64,
    /// The spot's overlap (m), for the onset correction.
    overlap: f64,
    /// The damping impulse since the onset per unit `damping × overlap`: 1 for the linear
    /// dashpot (`∫ c δ̇ dt = c δ`), 4/5 for Tsuji's (`∫ c₀ δ^(1/4) δ̇ dt = (4/5) c₀ δ^(5/4)`).
    onset_share: f64,
}

/// Normal and friction force of one spot on body 1; `None` if nothing pushes.
fn spot_force(
    spot: &Spot,
    b1: &Kinematics,
    b2: &Kinematics,
    pair: &PairConstants,
    settings: &LawSettings,
) -> (f64, Vector) {
    let v_rel = b1.velocity_at(spot.point) - b2.velocity_at(spot.point);
    let vn = v_rel.dot(spot.normal);
    // The dashpot acts on δ̇ at t_n, from the velocities extrapolated to t_n (see
    // [`Kinematics::linvel_now`]); friction acts on rapier's velocities, the ones the step
    // will update.
    let rate_now =
        -(b1.velocity_now_at(spot.point) - b2.velocity_now_at(spot.point)).dot(spot.normal);
    let mut damping_force = spot.damping * rate_now;
    // Onset correction. The dashpot force rises steeply when the contact begins, inside a
    // step (it jumps to c δ̇ for eq 5, and grows as δ^(1/4) for eq 8). The force at t_n stands
    // for [t_n - Δt/2, t_n + Δt/2], while the exact damping impulse since the onset is
    // `onset_share × damping × δ_n`: a contact that began during the last step (δ < δ̇ Δt)
    // gets the difference. Without it the linear rebound is off by up to c v Δt / (m v e).
    if spot.overlap > 0.0 && rate_now > 0.0 && spot.overlap < rate_now * settings.dt {
        damping_force += spot.damping
            * (spot.onset_share * spot.overlap - 0.5 * rate_now * settings.dt)
            / settings.dt;
    }
    let mut fn_ = spot.elastic + damping_force;
    if pair.end == ContactEnd::NonTensile {
        fn_ = fn_.max(0.0);
    }
    let vt = v_rel - spot.normal * vn;
    let ft = if vt == Vector::ZERO {
        Vector::ZERO
    } else {
        let t = vt.normalize();
        let inv_mt = b1.inv_effective_mass(spot.point, t) + b2.inv_effective_mass(spot.point, t);
        coulomb_friction(fn_, pair.friction, vt, 1.0 / inv_mt, settings.dt)
    };
    (fn_, ft)
}

fn effective_mass(b1: &Kinematics, b2: &Kinematics) -> f64 {
    1.0 / (b1.inv_mass + b2.inv_mass)
}

/// Hertz spot of eq 8 with constant `k` (N/m^1.5) at overlap `delta`.
fn hertz_spot(point: Vector, normal: Vector, k: f64, delta: f64, m: f64, alpha: f64) -> Spot {
    Spot {
        point,
        normal,
        elastic: k * delta * delta.sqrt(),
        damping: alpha * (m * k).sqrt() * delta.sqrt().sqrt(),
        overlap: delta,
        onset_share: 0.8,
    }
}

/// Elastic force of a line contact whose stiffness per unit length is that of length
/// `length`, loaded with `integral` (m²) over `loaded` (m), and the spring it acts as there.
fn line_elastic(
    law: LineLaw,
    length: f64,
    effective_radius: f64,
    e_star: f64,
    integral: f64,
    loaded: f64,
) -> (f64, f64) {
    match law {
        LineLaw::Fitted { max_line_load } => {
            let k = line_stiffness(length, effective_radius, e_star, max_line_load);
            (k * integral / length, k * loaded / length)
        }
        LineLaw::Exact => {
            let mean = integral / loaded;
            let p = line_contact_load(mean, length, effective_radius, e_star) / length * loaded;
            (p, p / mean)
        }
    }
}

/// The two bodies of a contact and the constants they share.
struct Pair<'a> {
    b1: &'a Kinematics,
    b2: &'a Kinematics,
    constants: &'a PairConstants,
    settings: &'a LawSettings,
}

impl Pair<'_> {
    /// The forces of the loaded spots, summed into `contact` (whose force fields are zero).
    fn finish(&self, mut contact: ContactForces, spots: &[Option<Spot>; 4]) -> ContactForces {
        for (part, spot) in contact.parts.iter_mut().zip(spots) {
            if let Some(spot) = spot {
                let (fn_, ft) = spot_force(spot, self.b1, self.b2, self.constants, self.settings);
                contact.normal_force += fn_;
                contact.tangential_force += ft;
                *part = Some(PointForce {
                    point: spot.point,
                    force: spot.normal * fn_ + ft,
                });
            }
        }
        contact
    }
}

/// A contact's description before its forces are computed.
fn described(
    pattern: ContactPattern,
    normal: Vector,
    overlap: f64,
    contact_length: f64,
    elastic_energy: f64,
) -> ContactForces {
    ContactForces {
        pattern,
        normal,
        overlap,
        contact_length,
        normal_force: 0.0,
        tangential_force: Vector::ZERO,
        elastic_energy,
        parts: [None; 4],
    }
}

/// Shortest common stretch (in radii of the thinner rod) over which a contact whose closest
/// points involve a cap may still be a line contact: shorter, the caps are what touch.
const MIN_LINE_FOR_CAPS: f64 = 2.0;

/// Contact of rod A (body 1) on rod B (body 2), or `None` if they do not touch.
///
/// The closest points of the axes give the point pattern (cap on cap, eq 10; cap on cylinder,
/// eq 11; inclined cylinders, eq 14 at the crossing angle). **Switch rule** (parallel or
/// not): the contact is the parallel line contact (eqs 12-13, 5) when the Hertz contact
/// ellipse of two cylinders crossing at this angle and overlap would be at least as long as
/// the common stretch of the two axes (the `L` of eq 13): its major axis
/// `2 sqrt(δ/(2A))` (see [`crossed_cylinder_major_semi_axis`]) reaches the whole overlap, and
/// an ellipse cannot be longer than the cylinders it lies on. At the switch eq 14 and the
/// line law give forces of the same order (the jump is measured in `tests/switches.rs`); below
/// it eq 14, which grows without bound as the angle closes, is never used. A contact whose
/// closest points involve a cap becomes a line contact only over a stretch of at least two
/// radii. The line law's overlap varies piecewise linearly through the stretch's ends and the
/// closest point.
pub fn rod_rod_forces(
    a: &RodAxis,
    ka: &Kinematics,
    b: &RodAxis,
    kb: &Kinematics,
    pair: &PairConstants,
    settings: &LawSettings,
) -> Option<ContactForces> {
    let c = rod_rod_contact(a, b)?;
    let m = effective_mass(ka, kb);
    let bodies = Pair {
        b1: ka,
        b2: kb,
        constants: pair,
        settings,
    };
    let es = pair.e_star;
    let reach = a.radius + b.radius;
    let angle = a.axis.dot(b.axis).abs().min(1.0).acos();
    let (lo, hi) = axis_overlap(a, b);
    let stretch = hi - lo;
    let is_cylinders = matches!(c.parts, RodRodParts::Cylinders { .. });
    let line_possible = stretch > 0.0
        && (is_cylinders || stretch >= MIN_LINE_FOR_CAPS * a.radius.min(b.radius))
        && 2.0 * crossed_cylinder_major_semi_axis(a.radius, b.radius, angle, c.overlap) >= stretch;
    if line_possible {
        let depth = |s: f64| {
            let p = a.point(s);
            let t = (p - b.center)
                .dot(b.axis)
                .clamp(-b.half_length, b.half_length);
            reach - (p - b.point(t)).length()
        };
        let sc = c.s.clamp(lo, hi);
        let profile = line_profile_3((lo, depth(lo)), (sc, depth(sc)), (hi, depth(hi)));
        let re = a.radius * b.radius / reach;
        if let Some(profile) = profile {
            let (elastic, k_line) = line_elastic(
                settings.line_law,
                stretch,
                re,
                es,
                profile.integral,
                profile.loaded_length,
            );
            if k_line > 0.0 {
                let pa = a.point(lo + profile.centroid);
                let t = (pa - b.center)
                    .dot(b.axis)
                    .clamp(-b.half_length, b.half_length);
                let gap = pa - b.point(t);
                let normal = if gap.length() > 0.0 {
                    gap.normalize()
                } else {
                    c.normal
                };
                let delta = reach - gap.length();
                let spots = line_spots(
                    b.point(t) + normal * (b.radius - 0.5 * delta),
                    a.axis,
                    normal,
                    profile.loaded_length,
                    elastic,
                    linear_damping_coefficient(m, k_line, pair.damping_ratio),
                    profile.integral / profile.loaded_length,
                );
                let energy = 0.5 * elastic * profile.integral_sq / profile.integral;
                let contact = described(
                    ContactPattern::ParallelCylinders,
                    normal,
                    c.overlap,
                    profile.loaded_length,
                    energy,
                );
                return Some(bodies.finish(contact, &[Some(spots.0), Some(spots.1), None, None]));
            }
        }
    }
    let (pattern, k) = match c.parts {
        RodRodParts::CapCap => (
            ContactPattern::CapCap,
            cap_cap_stiffness(a.radius, b.radius, es),
        ),
        RodRodParts::CapOfACylinderOfB => (
            ContactPattern::CapCylinder,
            cap_cylinder_stiffness(a.radius, b.radius, es),
        ),
        RodRodParts::CapOfBCylinderOfA => (
            ContactPattern::CapCylinder,
            cap_cylinder_stiffness(b.radius, a.radius, es),
        ),
        RodRodParts::Cylinders { angle } => (
            ContactPattern::InclinedCylinders,
            inclined_cylinder_stiffness(a.radius, b.radius, es, angle),
        ),
    };
    let point = hertz_spot(c.point, c.normal, k, c.overlap, m, pair.alpha);
    let energy = 0.4 * point.elastic * c.overlap;
    let contact = described(pattern, c.normal, c.overlap, 0.0, energy);
    Some(bodies.finish(contact, &[Some(point), None, None, None]))
}

/// A line contact as two spots at the Gauss points `±ℓ/(2√3)` of its loaded length `length`
/// around its centroid `center`, along `direction`, each with half the force and half the
/// dashpot: the same force and moment as one spot, and a distributed dashpot's resistance to
/// rocking about the centroid (`c ℓ²/12` times the rocking rate), which a single spot lacks.
fn line_spots(
    center: Vector,
    direction: Vector,
    normal: Vector,
    length: f64,
    elastic: f64,
    damping: f64,
    mean_overlap: f64,
) -> (Spot, Spot) {
    let offset = direction * (length / (2.0 * 3f64.sqrt()));
    let spot = |point| Spot {
        point,
        normal,
        elastic: 0.5 * elastic,
        damping: 0.5 * damping,
        overlap: mean_overlap,
        onset_share: 1.0,
    };
    (spot(center - offset), spot(center + offset))
}

/// Contact of a rod (body 1) with the plane wall through `plane_point` with outward normal
/// `normal` (body 2), or `None` if clear.
///
/// The line part along the cylinder's lowest generator follows eqs 3-5 with the rod's
/// cylinder length as L; each cap carries the penetration beyond the generator with eqs 8-9
/// (see [`rod_wall_contact`] for why that makes the force continuous from lying flat to
/// standing on a cap). The reported pattern is the part with the larger elastic force.
pub fn rod_wall_forces(
    rod: &RodAxis,
    kr: &Kinematics,
    plane_point: Vector,
    normal: Vector,
    kw: &Kinematics,
    pair: &PairConstants,
    settings: &LawSettings,
) -> Option<ContactForces> {
    let c = rod_wall_contact(rod, plane_point, normal)?;
    let m = effective_mass(kr, kw);
    let length = 2.0 * rod.half_length;
    let mut spots: [Option<Spot>; 4] = [None, None, None, None];
    let (mut line_elastic_force, mut cap_elastic_force) = (0.0, 0.0f64);
    let (mut overlap, mut contact_length, mut energy) = (0.0f64, 0.0, 0.0);
    // Elastic forces first: the parts of one contact share the body's mass in proportion to
    // them, so that their dashpots together damp the body as one contact would (each part
    // calibrated with the whole mass would over-damp a rod lying on its line and its ends).
    let line = c.line.and_then(|line| {
        let (elastic, k_line) = line_elastic(
            settings.line_law,
            length,
            rod.radius,
            pair.e_star,
            line.profile.integral,
            line.profile.loaded_length,
        );
        (k_line > 0.0).then_some((line, elastic, k_line))
    });
    let k_cap = cap_wall_stiffness(rod.radius, pair.e_star);
    let cap_elastic = c
        .caps
        .map(|cap| cap.map_or(0.0, |cap| k_cap * cap.overlap * cap.overlap.sqrt()));
    let total = line.map_or(0.0, |l| l.1) + cap_elastic[0] + cap_elastic[1];
    let share = |f: f64| if total > 0.0 { f / total } else { 0.0 };
    if let Some((line, elastic, k_line)) = line {
        line_elastic_force = elastic;
        overlap = line.max_overlap;
        contact_length = line.profile.loaded_length;
        energy += 0.5 * elastic * line.profile.integral_sq / line.profile.integral;
        let (s1, s2) = line_spots(
            line.point,
            rod.axis,
            normal,
            line.profile.loaded_length,
            elastic,
            linear_damping_coefficient(m * share(elastic), k_line, pair.damping_ratio),
            line.profile.integral / line.profile.loaded_length,
        );
        spots[0] = Some(s1);
        spots[1] = Some(s2);
    }
    for (i, cap) in c.caps.iter().enumerate() {
        if let Some(cap) = cap {
            let mass = m * share(cap_elastic[i]);
            let spot = hertz_spot(cap.point, normal, k_cap, cap.overlap, mass, pair.alpha);
            cap_elastic_force = cap_elastic_force.max(spot.elastic);
            overlap = overlap.max(cap.overlap);
            energy += 0.4 * spot.elastic * cap.overlap;
            spots[2 + i] = Some(spot);
        }
    }
    let pattern = if line_elastic_force >= cap_elastic_force {
        ContactPattern::CylinderWall
    } else {
        ContactPattern::CapWall
    };
    let bodies = Pair {
        b1: kr,
        b2: kw,
        constants: pair,
        settings,
    };
    let contact = described(pattern, normal, overlap, contact_length, energy);
    Some(bodies.finish(contact, &spots))
}
