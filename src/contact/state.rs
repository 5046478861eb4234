//! The state one contact keeps between steps: its tangential spring (Mindlin), its rolling
//! spring (Ai et al. 2011) and how long it has lasted.
//!
//! One state per touching pair of bodies (per wall feature for walls), created when they
//! start to touch, carried through every change of pattern while they stay in contact, and
//! dropped when they separate (the springs of a contact that opens are gone: a new contact
//! starts unloaded). The pipeline stores it beside the pair in its neighbour list, so a warm
//! step allocates nothing, and it goes into checkpoints.

use rapier3d_f64::math::Vector;

/// The history of one contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactState {
    /// The elastic tangential force on body 1 (N), stored as a force rather than a
    /// displacement so that it stays right when the tangential stiffness changes during the
    /// contact (the lesson of LAMMPS's `mindlin_force` style); in the tangent plane.
    #[serde(with = "crate::serde_vec")]
    pub tangential_force: Vector,
    /// The elastic rolling torque on body 1 (N m), about the contact's rolling axis.
    #[serde(with = "crate::serde_vec")]
    pub rolling_torque: Vector,
    /// Steps the contact has lasted (0: it begins in this step).
    pub steps: u32,
}

impl ContactState {
    /// Whether the contact began in the current step.
    pub fn is_new(&self) -> bool {
        self.steps == 0
    }
}

/// `v` turned into the plane normal to the unit `normal`, keeping its length (the frame
/// update of a history vector when the contact plane rotates; LAMMPS `rotate_rescale_vec`,
/// Luding 2008 eq 17).
pub fn rotate_into_plane(v: Vector, normal: Vector) -> Vector {
    let length_sq = v.length_squared();
    if length_sq == 0.0 {
        return v;
    }
    let projected = v - normal * v.dot(normal);
    let projected_sq = projected.length_squared();
    if projected_sq == 0.0 {
        return Vector::ZERO;
    }
    projected * (length_sq / projected_sq).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_keeps_the_length_and_leaves_the_plane() {
        let n = Vector::new(0.0, 0.6, 0.8);
        let v = Vector::new(1.0, 2.0, -0.5);
        let w = rotate_into_plane(v, n);
        assert!(w.dot(n).abs() < 1e-15);
        assert!((w.length() - v.length()).abs() < 1e-14);
        assert_eq!(rotate_into_plane(Vector::ZERO, n), Vector::ZERO);
    }
}
