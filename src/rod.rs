//! Rods: spherocylinders of radius r and cylinder length L, their exact mass and inertia,
//! and [`RodBuilder`], which makes the rapier body and capsule collider of one rod.

use crate::error::{self, DemError, Problem};
use crate::material::MaterialId;
use rapier3d_f64::dynamics::{RigidBodyBuilder, RigidBodyType};
use rapier3d_f64::geometry::ColliderBuilder;
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::parry::mass_properties::MassProperties;
use rapier3d_f64::pipeline::ActiveHooks;
use std::f64::consts::PI;

/// The shape of a rod: a cylinder of length `length` capped by two hemispheres of radius
/// `radius` (m). Its axis is the body's local z axis.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RodShape {
    /// Radius r of the cylinder and the caps (m).
    pub radius: f64,
    /// Length L of the cylindrical part (m), caps excluded; 0 makes a sphere.
    pub length: f64,
}

impl RodShape {
    /// A checked shape: r > 0 (normal), L >= 0, both finite.
    pub fn new(radius: f64, length: f64) -> Result<Self, DemError> {
        error::positive("RodShape::new(radius)", radius)?;
        if !(length >= 0.0 && length.is_finite()) {
            return Err(DemError::argument(
                "RodShape::new(length)",
                length,
                Problem::Negative,
            ));
        }
        Ok(RodShape { radius, length })
    }

    /// Checks the ranges; `what` names the rod in the error.
    pub fn validate(&self, what: &str) -> Result<(), DemError> {
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.radius"),
                self.radius,
                "must be a positive length in metres",
            ));
        }
        if !(self.length >= 0.0 && self.length.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.length"),
                self.length,
                "must be a length >= 0 in metres",
            ));
        }
        Ok(())
    }

    /// Volume `π r² L + 4/3 π r³` (m³).
    pub fn volume(&self) -> f64 {
        let r = self.radius;
        PI * r * r * self.length + 4.0 / 3.0 * PI * r * r * r
    }

    /// Mass (kg) at density `density` (kg/m³).
    pub fn mass(&self, density: f64) -> f64 {
        density * self.volume()
    }

    /// Principal moments `(I_x = I_y, I_z)` (kg m²) about the centre, z along the axis:
    ///
    /// - `I_z = m_c r²/2 + (2/5) m_s r²`,
    /// - `I_x = m_c (L²/12 + r²/4) + m_s (2r²/5 + L²/4 + 3Lr/8)`,
    ///
    /// with `m_c = ρ π r² L` the cylinder and `m_s = ρ 4/3 π r³` the two caps together. The cap
    /// term is each hemisphere's moment about its own centroid (`83/320 m r²`, at `3r/8` from
    /// its flat face) carried to the rod's centre by parallel axes.
    pub fn principal_inertia(&self, density: f64) -> (f64, f64) {
        let (r, l) = (self.radius, self.length);
        let mc = density * PI * r * r * l;
        let ms = density * 4.0 / 3.0 * PI * r * r * r;
        let iz = 0.5 * mc * r * r + 0.4 * ms * r * r;
        let ix = mc * (l * l / 12.0 + r * r / 4.0)
            + ms * (0.4 * r * r + l * l / 4.0 + 3.0 * l * r / 8.0);
        (ix, iz)
    }
}

/// Builds one rod: a rapier rigid body (dynamic or fixed) with a capsule collider along the
/// body's local z axis, the exact mass properties of [`RodShape`], gyroscopic forces on (so
/// rapier integrates Euler's equations, eq 2), sleeping off (a sleeping body ignores the
/// DEM's forces), and the hook flag that lets [`crate::DemHooks`] take the rod's contacts.
///
/// ```
/// use rapier_rods::prelude::*;
/// let mut materials = MaterialSet::paper();
/// let brass = materials.id("brass").unwrap();
/// let rod = RodBuilder::new(1.98e-3, 117.04e-3, brass)
///     .translation(Vector::new(0.0, 0.0, 0.01))
///     .linvel(Vector::new(0.1, 0.0, 0.0));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct RodBuilder {
    /// The shape.
    pub shape: RodShape,
    /// The material.
    pub material: MaterialId,
    /// Pose of the centre; the axis is the local z axis.
    pub pose: Pose,
    /// Initial linear velocity (m/s).
    pub linvel: Vector,
    /// Initial angular velocity (rad/s, world frame).
    pub angvel: Vector,
    /// Whether the rod is fixed in place.
    pub fixed: bool,
    /// The first bad argument given to a builder method, reported by [`RodBuilder::check`]
    /// (the methods chain, so they cannot return it).
    fault: Option<DemError>,
}

impl RodBuilder {
    /// A free rod of radius `radius` (m, > 0) and cylinder length `length` (m, >= 0) at the
    /// origin, axis along z. Bad values are reported when the rod is inserted
    /// ([`RodBuilder::check`]).
    pub fn new(radius: f64, length: f64, material: MaterialId) -> Self {
        let mut b = RodBuilder {
            shape: RodShape { radius, length },
            material,
            pose: Pose::IDENTITY,
            linvel: Vector::ZERO,
            angvel: Vector::ZERO,
            fixed: false,
            fault: None,
        };
        b.note(error::positive("RodBuilder::new(radius)", radius).map(drop));
        if !(length >= 0.0 && length.is_finite()) {
            b.note(Err(DemError::argument(
                "RodBuilder::new(length)",
                length,
                Problem::Negative,
            )));
        }
        b
    }

    /// Keeps the first error of a builder method.
    fn note(&mut self, result: Result<(), DemError>) {
        if let (None, Err(e)) = (&self.fault, result) {
            self.fault = Some(e);
        }
    }

    /// Position of the centre (m), finite.
    pub fn translation(mut self, t: Vector) -> Self {
        self.note(error::finite_vector("RodBuilder::translation", t).map(drop));
        self.pose.translation = t;
        self
    }

    /// Orientation: the rotation that takes the local z axis onto the rod's axis (a finite
    /// unit quaternion).
    pub fn rotation(mut self, r: Rotation) -> Self {
        self.note(error::unit_rotation("RodBuilder::rotation", r).map(drop));
        self.pose.rotation = r;
        self
    }

    /// Orients the axis along `axis` (any finite non-zero length), by the shortest rotation
    /// from z.
    pub fn axis(mut self, axis: Vector) -> Self {
        match error::direction("RodBuilder::axis", axis) {
            Ok(unit) => self.pose.rotation = Rotation::from_rotation_arc(Vector::Z, unit),
            Err(e) => self.note(Err(e)),
        }
        self
    }

    /// Initial linear velocity (m/s), finite.
    pub fn linvel(mut self, v: Vector) -> Self {
        self.note(error::finite_vector("RodBuilder::linvel", v).map(drop));
        self.linvel = v;
        self
    }

    /// Initial angular velocity (rad/s), finite.
    pub fn angvel(mut self, w: Vector) -> Self {
        self.note(error::finite_vector("RodBuilder::angvel", w).map(drop));
        self.angvel = w;
        self
    }

    /// Fixes the rod in place (the paper fixes two rods to the chute).
    pub fn fixed(mut self, fixed: bool) -> Self {
        self.fixed = fixed;
        self
    }

    /// The first bad argument given to the builder's methods, then the fields as they are
    /// (they are public): a positive normal radius, a length >= 0, a finite position, a unit
    /// rotation, finite velocities. [`crate::DemPipeline::insert_rod`] calls it.
    pub fn check(&self) -> Result<(), DemError> {
        if let Some(e) = &self.fault {
            return Err(e.clone());
        }
        error::positive("RodBuilder.shape.radius", self.shape.radius)?;
        if !(self.shape.length >= 0.0 && self.shape.length.is_finite()) {
            return Err(DemError::argument(
                "RodBuilder.shape.length",
                self.shape.length,
                Problem::Negative,
            ));
        }
        error::finite_vector("RodBuilder.pose.translation", self.pose.translation)?;
        error::unit_rotation("RodBuilder.pose.rotation", self.pose.rotation)?;
        error::finite_vector("RodBuilder.linvel", self.linvel)?;
        error::finite_vector("RodBuilder.angvel", self.angvel)?;
        Ok(())
    }

    /// Checks the shape, pose and velocities: finite numbers, a unit rotation; `what` names
    /// the rod in the error.
    pub fn validate(&self, what: &str) -> Result<(), DemError> {
        if let Some(e) = &self.fault {
            return Err(e.clone());
        }
        self.shape.validate(what)?;
        let t = self.pose.translation;
        if !t.is_finite() {
            return Err(DemError::invalid(
                format!("{what}.position"),
                format!("{t:?}"),
                "must be finite (m)",
            ));
        }
        let q = self.pose.rotation;
        if !(q.is_finite() && (q.length() - 1.0).abs() < 1e-9) {
            return Err(DemError::invalid(
                format!("{what}.rotation"),
                format!("{q:?}"),
                "must be a finite unit quaternion",
            ));
        }
        for (name, v, unit) in [
            ("velocity", self.linvel, "m/s"),
            ("angular_velocity", self.angvel, "rad/s"),
        ] {
            if !v.is_finite() {
                return Err(DemError::invalid(
                    format!("{what}.{name}"),
                    format!("{v:?}"),
                    &format!("must be finite ({unit})"),
                ));
            }
        }
        Ok(())
    }

    /// The rapier body builder, carrying the rod's exact mass properties at `density` (the
    /// collider is massless: the DEM may detach it from the body and attach it again, see
    /// [`crate::DemPipeline`], without changing the body's mass).
    pub fn body(&self, density: f64) -> RigidBodyBuilder {
        let kind = if self.fixed {
            RigidBodyType::Fixed
        } else {
            RigidBodyType::Dynamic
        };
        let (ix, iz) = self.shape.principal_inertia(density);
        let mprops = MassProperties::new(
            Vector::ZERO,
            self.shape.mass(density),
            Vector::new(ix, ix, iz),
        );
        RigidBodyBuilder::new(kind)
            .pose(self.pose)
            .linvel(self.linvel)
            .angvel(self.angvel)
            .additional_mass_properties(mprops)
            .gyroscopic_forces_enabled(true)
            .can_sleep(false)
            .linear_damping(0.0)
            .angular_damping(0.0)
    }

    /// The rapier collider builder: a massless capsule along the local z axis (the body
    /// carries the mass, see [`RodBuilder::body`]), with the hook flags of [`crate::DemHooks`].
    pub fn collider(&self) -> ColliderBuilder {
        ColliderBuilder::capsule_z(0.5 * self.shape.length, self.shape.radius)
            .density(0.0)
            .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS | ActiveHooks::MODIFY_SOLVER_CONTACTS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent check: integrate ρ(x² + y²) and ρ(y² + z²) over the solid on a fine grid.
    #[test]
    fn inertia_matches_numerical_integration() {
        let s = RodShape {
            radius: 1.0,
            length: 3.0,
        };
        let n = 240;
        let (r, h) = (s.radius, 0.5 * s.length);
        let ext = h + r;
        let (dx, dz) = (2.0 * r / n as f64, 2.0 * ext / n as f64);
        let (mut m, mut iz, mut ix) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let x = -r + (i as f64 + 0.5) * dx;
            for j in 0..n {
                let y = -r + (j as f64 + 0.5) * dx;
                if x * x + y * y > r * r {
                    continue;
                }
                for k in 0..n {
                    let z = -ext + (k as f64 + 0.5) * dz;
                    let zc = z.abs() - h;
                    if zc > 0.0 && x * x + y * y + zc * zc > r * r {
                        continue;
                    }
                    let dv = dx * dx * dz;
                    m += dv;
                    iz += (x * x + y * y) * dv;
                    ix += (y * y + z * z) * dv;
                }
            }
        }
        let (ix_f, iz_f) = s.principal_inertia(1.0);
        assert!((m / s.mass(1.0) - 1.0).abs() < 2e-3, "mass {m}");
        assert!((iz / iz_f - 1.0).abs() < 3e-3, "I_z {iz} vs {iz_f}");
        assert!((ix / ix_f - 1.0).abs() < 3e-3, "I_x {ix} vs {ix_f}");
    }

    /// Second independent source: parry's capsule mass properties.
    #[test]
    fn inertia_matches_parry_capsule() {
        let s = RodShape {
            radius: 1.98e-3,
            length: 117.04e-3,
        };
        let capsule = rapier3d_f64::parry::shape::Capsule::new_z(0.5 * s.length, s.radius);
        let mp = rapier3d_f64::geometry::Shape::mass_properties(&capsule, 8530.0);
        let (ix, iz) = s.principal_inertia(8530.0);
        assert!((mp.mass() / s.mass(8530.0) - 1.0).abs() < 1e-12);
        let p = mp.principal_inertia();
        let mut moments = [p.x, p.y, p.z];
        moments.sort_by(f64::total_cmp);
        assert!((moments[0] / iz - 1.0).abs() < 1e-9, "{moments:?} vs {iz}");
        assert!((moments[2] / ix - 1.0).abs() < 1e-9, "{moments:?} vs {ix}");
    }
}
