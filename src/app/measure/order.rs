//! Orientational order: the nematic order tensor and the angle to a direction.

use super::RodState;
use crate::app::region::Region;
use rapier3d_f64::math::Vector;
use rapier3d_f64::na::{Matrix3, SymmetricEigen};

/// The nematic order of a set of axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NematicOrder {
    /// S2: the largest eigenvalue of `Q = <(3 u u - I)/2>`: 1 when all axes are parallel,
    /// 0 for an isotropic set (up to its sampling error, about 1/sqrt(N)), 1/4 for axes
    /// spread evenly in a plane (whose normal is then the eigenvector of -1/2).
    pub s2: f64,
    /// The eigenvector of S2 (sign arbitrary); ill-defined when S2 is degenerate.
    pub director: Vector,
    /// The three eigenvalues, largest first (they sum to 0).
    pub eigenvalues: [f64; 3],
    /// Their eigenvectors, in the same order.
    pub eigenvectors: [Vector; 3],
    /// Axes counted.
    pub rods: usize,
}

/// Q and its eigen-decomposition for the axes of the rods whose centre is in the region
/// (`None` when there is none). Q is symmetric, so nalgebra's symmetric eigen-solver gives
/// real eigenvalues and orthonormal eigenvectors. A rod and its reverse give the same Q.
pub fn nematic_order(rods: &[RodState], region: &Region) -> Option<NematicOrder> {
    let mut m = Matrix3::<f64>::zeros();
    let mut n = 0usize;
    for r in rods.iter().filter(|r| region.contains(r.axis.center)) {
        let u = r.axis.axis;
        let u = rapier3d_f64::na::Vector3::new(u.x, u.y, u.z);
        m += u * u.transpose();
        n += 1;
    }
    if n == 0 {
        return None;
    }
    let q = (m * (1.5 / n as f64)) - Matrix3::identity() * 0.5;
    let eig = SymmetricEigen::new(q);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let vec = |k: usize| {
        let c = eig.eigenvectors.column(k);
        Vector::new(c[0], c[1], c[2])
    };
    Some(NematicOrder {
        s2: eig.eigenvalues[order[0]],
        director: vec(order[0]),
        eigenvalues: order.map(|k| eig.eigenvalues[k]),
        eigenvectors: order.map(vec),
        rods: n,
    })
}

/// Mean angle (degrees, in [0, 90]) between the axes of the rods whose centre is in the
/// region and `direction` (any length): `acos |u · d|`, so a rod and its reverse count
/// alike. `None` when no rod is inside or the direction is zero.
pub fn mean_angle_deg(rods: &[RodState], region: &Region, direction: Vector) -> Option<f64> {
    let len = direction.length();
    if !(len > 0.0 && len.is_finite()) {
        return None;
    }
    let d = direction / len;
    let (mut sum, mut n) = (0.0, 0usize);
    for r in rods.iter().filter(|r| region.contains(r.axis.center)) {
        sum += r.axis.axis.dot(d).abs().min(1.0).acos();
        n += 1;
    }
    (n > 0).then(|| (sum / n as f64).to_degrees())
}

/// The rods with their axes written in the cylindrical frame about the line through `point`
/// along unit `axis`: components (radial, azimuthal, axial) at each rod's centre, with
/// `e_φ = axis × e_r`, so that a flow turning about `axis` (right-handed) runs along +e_φ.
/// Centres are kept as they are (regions still apply in the world frame). A rod centred on
/// the line has no radial direction: its axis is kept in world components. Fills `out`.
pub fn in_azimuthal_frame(rods: &[RodState], point: Vector, axis: Vector, out: &mut Vec<RodState>) {
    out.clear();
    out.extend(rods.iter().map(|r| {
        let off = r.axis.center - point;
        let radial = off - axis * off.dot(axis);
        let len = radial.length();
        let mut local = *r;
        if len > 0.0 {
            let e_r = radial / len;
            let e_phi = axis.cross(e_r);
            let u = r.axis.axis;
            local.axis.axis = Vector::new(u.dot(e_r), u.dot(e_phi), u.dot(axis));
        }
        local
    }));
}
