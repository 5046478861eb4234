//! The per-step contact stage: rod poses from rapier, the candidate list, the typed contact of
//! each listed pair, its forces, and the forces and torques written onto the bodies. Nothing
//! here allocates once its buffers are warm.

use super::{CandidateSource, ContactOther, ContactRecord, RodEntry, WallEntry};
use crate::contact::geometry::{rod_rod_contact, Contact, RodAxis};
use crate::contact::stiffness::line_fit_half_width;
use crate::contact::{
    contact_forces, ContactState, Kinematics, LawSettings, PairConstants, RollingAxis,
};
use crate::neighbors::{to_local, ListedWall, NeighborList, RodsView};
use crate::registry::{EntityKind, Registry};
use rapier3d_f64::dynamics::{RigidBody, RigidBodySet};
use rapier3d_f64::geometry::{ColliderSet, NarrowPhase};
use rapier3d_f64::math::{Matrix, Pose, Vector};

/// What the stage reads of the pipeline.
pub(crate) struct StageContext<'a> {
    pub rods: &'a [RodEntry],
    pub walls: &'a mut [WallEntry],
    pub constants: &'a [PairConstants],
    pub materials: usize,
    pub registry: &'a Registry,
    pub settings: LawSettings,
}

/// The stage's buffers, one entry per rod or wall, kept between steps.
#[derive(Clone, Debug, Default)]
pub(crate) struct ContactStage {
    pub list: NeighborList,
    pub records: Vec<ContactRecord>,
    axes: Vec<RodAxis>,
    /// Each rod's velocities at the last call, for the centred velocities of the dashpots.
    previous_velocity: Vec<(Vector, Vector)>,
    accumulated: Vec<(Vector, Vector)>,
    had_force: Vec<bool>,
    movable: Vec<bool>,
    present: Vec<bool>,
    wall_poses: Vec<Pose>,
    wall_moved: Vec<f64>,
    rod_candidates: Vec<(u32, u32)>,
    wall_candidates: Vec<(u32, u32)>,
}

impl ContactStage {
    /// Makes room for one more rod.
    pub fn add_rod(&mut self, axis: RodAxis, velocity: (Vector, Vector)) {
        self.axes.push(axis);
        self.previous_velocity.push(velocity);
        self.accumulated.push((Vector::ZERO, Vector::ZERO));
        self.had_force.push(false);
        self.movable.push(true);
        self.present.push(true);
    }

    /// Takes rod `index` out: it is absent from the next list build (forced now) and from the
    /// last step's records.
    pub fn remove_rod(&mut self, index: usize) {
        self.present[index] = false;
        let i = index as u32;
        self.records
            .retain(|r| r.rod1 != i && r.other != ContactOther::Rod(i));
        self.list.invalidate();
    }

    /// One step's contacts and forces.
    pub fn run(
        &mut self,
        ctx: StageContext,
        skin: f64,
        source: CandidateSource,
        bodies: &mut RigidBodySet,
        colliders: &ColliderSet,
        narrow_phase: &NarrowPhase,
    ) {
        self.records.clear();
        for acc in &mut self.accumulated {
            *acc = (Vector::ZERO, Vector::ZERO);
        }
        self.read_rods(ctx.rods, bodies);
        self.read_walls(ctx.walls, colliders);
        if self.list.skin() != skin {
            self.list.set_skin(skin);
        }
        let rebuilt = match source {
            CandidateSource::NeighborList => self.update_list(ctx.walls),
            CandidateSource::NarrowPhase => {
                self.collect_narrow_phase(ctx.registry, narrow_phase);
                let rods = RodsView {
                    axes: &self.axes,
                    movable: &self.movable,
                    present: &self.present,
                };
                self.list.rebuild_from(
                    &rods,
                    ctx.walls,
                    &self.wall_poses,
                    &self.rod_candidates,
                    &self.wall_candidates,
                );
                true
            }
        };
        if rebuilt {
            for (wall, pose) in ctx.walls.iter_mut().zip(&self.wall_poses) {
                wall.built_pose = *pose;
            }
        }
        self.rod_contacts(&ctx, bodies);
        self.wall_contacts(&ctx, bodies);
        self.write_forces(ctx.rods, bodies);
    }

    fn read_rods(&mut self, rods: &[RodEntry], bodies: &RigidBodySet) {
        for (i, rod) in rods.iter().enumerate() {
            match bodies.get(rod.handle.body) {
                Some(rb) => {
                    let pose = rb.position();
                    let axis = &mut self.axes[i];
                    axis.center = pose.translation;
                    axis.axis = pose.rotation * Vector::Z;
                    self.movable[i] = rb.is_dynamic();
                    self.present[i] = true;
                }
                None => self.present[i] = false,
            }
        }
    }

    fn read_walls(&mut self, walls: &[WallEntry], colliders: &ColliderSet) {
        self.wall_poses.resize(walls.len(), Pose::IDENTITY);
        self.wall_moved.resize(walls.len(), 0.0);
        for (k, wall) in walls.iter().enumerate() {
            let pose = colliders
                .get(wall.handle.collider)
                .map_or(wall.built_pose, |c| *c.position());
            self.wall_poses[k] = pose;
            self.wall_moved[k] = if pose == wall.built_pose {
                0.0
            } else {
                let reach = if wall.radius > 0.0 {
                    wall.radius
                } else {
                    // an unbounded plane: how far it moved where the rods are
                    self.axes
                        .iter()
                        .map(|a| (a.center - pose.translation).length() + a.half_length + a.radius)
                        .fold(0.0, f64::max)
                };
                displacement_bound(&wall.built_pose, &pose, reach)
            };
        }
    }

    /// Rebuilds the list if the displacement bound requires it; whether it did.
    fn update_list(&mut self, walls: &[WallEntry]) -> bool {
        let rods = RodsView {
            axes: &self.axes,
            movable: &self.movable,
            present: &self.present,
        };
        let moved = self.wall_moved.iter().copied().fold(0.0, f64::max);
        if self.list.needs_rebuild(&rods, moved) {
            self.list.rebuild(&rods, walls, &self.wall_poses);
            true
        } else {
            false
        }
    }

    fn collect_narrow_phase(&mut self, registry: &Registry, narrow_phase: &NarrowPhase) {
        self.rod_candidates.clear();
        self.wall_candidates.clear();
        for pair in narrow_phase.contact_pairs() {
            let (Some(e1), Some(e2)) = (registry.get(pair.collider1), registry.get(pair.collider2))
            else {
                continue;
            };
            match (e1.kind, e2.kind) {
                (EntityKind::Rod { index: i, .. }, EntityKind::Rod { index: j, .. }) => {
                    self.rod_candidates.push((i.min(j), i.max(j)))
                }
                (EntityKind::Rod { index, .. }, EntityKind::Wall { index: w })
                | (EntityKind::Wall { index: w }, EntityKind::Rod { index, .. }) => {
                    self.wall_candidates.push((index, w))
                }
                _ => {}
            }
        }
    }

    fn rod_contacts(&mut self, ctx: &StageContext, bodies: &RigidBodySet) {
        let ContactStage {
            list,
            records,
            axes,
            previous_velocity,
            accumulated,
            present,
            ..
        } = self;
        for pair in list.rod_pairs_mut() {
            let (i, j) = (pair.i as usize, pair.j as usize);
            let (a, b) = (&axes[i], &axes[j]);
            let reach = a.half_length + a.radius + b.half_length + b.radius;
            if !(present[i] && present[j])
                || (a.center - b.center).length_squared() >= reach * reach
            {
                pair.state = ContactState::default();
                continue;
            }
            let (ri, rj) = (&ctx.rods[i], &ctx.rods[j]);
            let constants = &ctx.constants[ri.material.0 * ctx.materials + rj.material.0];
            let reduced = a.radius * b.radius / (a.radius + b.radius);
            let width = line_fit_half_width(reduced, constants.e_star, ctx.settings.line_law);
            let Some(contact) = rod_rod_contact(a, b, ctx.settings.junctions, width) else {
                pair.state = ContactState::default();
                continue;
            };
            let (Some(bi), Some(bj)) = (bodies.get(ri.handle.body), bodies.get(rj.handle.body))
            else {
                continue;
            };
            let (ki, kj) = (
                kinematics(bi, previous_velocity[i]),
                kinematics(bj, previous_velocity[j]),
            );
            let rolling = RollingAxis::of(a.axis, Some(b.axis), contact.normal, reduced);
            let age = pair.state.steps;
            let Some(forces) = contact_forces(
                &contact,
                &ki,
                &kj,
                constants,
                &ctx.settings,
                rolling,
                &mut pair.state,
            ) else {
                pair.state = ContactState::default();
                continue;
            };
            pair.state.steps = age.saturating_add(1);
            accumulate(accumulated, i, ki.com, &forces, 1.0);
            accumulate(accumulated, j, kj.com, &forces, -1.0);
            records.push(ContactRecord {
                collider1: ri.handle.collider,
                collider2: rj.handle.collider,
                body1: ri.handle.body,
                body2: Some(rj.handle.body),
                rod1: pair.i,
                other: ContactOther::Rod(pair.j),
                age,
                forces,
            });
        }
    }

    fn wall_contacts(&mut self, ctx: &StageContext, bodies: &RigidBodySet) {
        let ContactStage {
            list,
            records,
            axes,
            previous_velocity,
            accumulated,
            present,
            wall_poses,
            ..
        } = self;
        for pair in list.wall_pairs_mut() {
            let (i, w) = (pair.rod as usize, pair.wall as usize);
            let wall = &ctx.walls[w];
            let rod = &ctx.rods[i];
            let axis = &axes[i];
            let pose = &wall_poses[w];
            let constants = &ctx.constants[rod.material.0 * ctx.materials + wall.material.0];
            let width = line_fit_half_width(axis.radius, constants.e_star, ctx.settings.line_law);
            let local = to_local(axis, pose, 0.0);
            let contact = if present[i] {
                wall.geometry.contact(pair.feature, &local, width)
            } else {
                None
            };
            let Some(contact) = contact.map(|c| c.transformed(pose)) else {
                pair.state = ContactState::default();
                continue;
            };
            let Some(rb) = bodies.get(rod.handle.body) else {
                continue;
            };
            let kr = kinematics(rb, previous_velocity[i]);
            let kw = match wall.handle.body.and_then(|b| bodies.get(b)) {
                Some(body) => kinematics(body, (body.linvel(), body.angvel())),
                None => Kinematics::immovable(pose.translation),
            };
            let rolling = RollingAxis::of(axis.axis, None, contact.normal, axis.radius);
            let age = pair.state.steps;
            let Some(forces) = contact_forces(
                &contact,
                &kr,
                &kw,
                constants,
                &ctx.settings,
                rolling,
                &mut pair.state,
            ) else {
                pair.state = ContactState::default();
                continue;
            };
            pair.state.steps = age.saturating_add(1);
            accumulate(accumulated, i, kr.com, &forces, 1.0);
            records.push(ContactRecord {
                collider1: rod.handle.collider,
                collider2: wall.handle.collider,
                body1: rod.handle.body,
                body2: wall.handle.body,
                rod1: pair.rod,
                other: ContactOther::Wall(pair.wall, pair.feature),
                age,
                forces,
            });
        }
    }

    fn write_forces(&mut self, rods: &[RodEntry], bodies: &mut RigidBodySet) {
        for (rod, previous) in rods.iter().zip(self.previous_velocity.iter_mut()) {
            if let Some(rb) = bodies.get(rod.handle.body) {
                *previous = (rb.linvel(), rb.angvel());
            }
        }
        for (rod, (acc, had)) in rods
            .iter()
            .zip(self.accumulated.iter().zip(self.had_force.iter_mut()))
        {
            let has = acc.0 != Vector::ZERO || acc.1 != Vector::ZERO;
            if !has && !*had {
                continue;
            }
            *had = has;
            if let Some(rb) = bodies.get_mut(rod.handle.body) {
                rb.reset_forces(false);
                rb.reset_torques(false);
                rb.add_force(acc.0, false);
                rb.add_torque(acc.1, false);
            }
        }
    }
}

/// Adds a contact's forces and torques to rod `i`'s accumulator, with `sign` +1 for the first
/// body and -1 for the second.
fn accumulate(
    accumulated: &mut [(Vector, Vector)],
    i: usize,
    com: Vector,
    forces: &crate::contact::ContactForces,
    sign: f64,
) {
    let acc = &mut accumulated[i];
    for part in forces.parts.iter().flatten() {
        acc.0 += part.force * sign;
        acc.1 += (part.point - com).cross(part.force) * sign;
    }
    acc.1 += forces.rolling_torque * sign;
}

impl ListedWall for WallEntry {
    fn geometry(&self) -> &crate::wall::WallGeometry {
        &self.geometry
    }

    fn tree(&self) -> Option<&rapier3d_f64::parry::partitioning::Bvh> {
        self.tree.as_ref()
    }
}

/// Largest displacement (m) of a point within `reach` of a frame's origin when the frame moves
/// from `from` to `to`: the translation plus the chord `2 sin(θ/2) reach` of the turn.
fn displacement_bound(from: &Pose, to: &Pose, reach: f64) -> f64 {
    let turn = (to.rotation * from.rotation.inverse())
        .to_axis_angle()
        .1
        .abs();
    (to.translation - from.translation).length() + 2.0 * (0.5 * turn).sin() * reach
}

/// The law's view of a body: dynamic bodies with their inverse mass and inertia, all others
/// immovable but with their velocity (a kinematic wall moves). `previous` is the body's
/// velocity one step ago, for the velocities at the positions' time (see
/// [`Kinematics::linvel_now`]).
fn kinematics(rb: &RigidBody, previous: (Vector, Vector)) -> Kinematics {
    let mp = rb.mass_properties();
    let (v, w) = (rb.linvel(), rb.angvel());
    let linvel_now = 1.5 * v - 0.5 * previous.0;
    let angvel_now = 1.5 * w - 0.5 * previous.1;
    if rb.is_dynamic() {
        let i = mp.effective_world_inv_inertia;
        Kinematics {
            com: mp.world_com,
            linvel: v,
            angvel: w,
            linvel_now,
            angvel_now,
            inv_mass: 1.0 / rb.mass(),
            inv_inertia: Matrix::from_cols(
                Vector::new(i.m11, i.m12, i.m13),
                Vector::new(i.m12, i.m22, i.m23),
                Vector::new(i.m13, i.m23, i.m33),
            ),
        }
    } else {
        Kinematics {
            linvel: v,
            angvel: w,
            linvel_now: v,
            angvel_now: w,
            ..Kinematics::immovable(mp.world_com)
        }
    }
}

impl Contact {
    /// The contact moved from a wall's frame into the world by the wall's `pose`.
    pub fn transformed(mut self, pose: &Pose) -> Contact {
        self.normal = pose.rotation * self.normal;
        if let Some(line) = &mut self.line {
            line.center = pose.transform_point(line.center);
            line.direction = pose.rotation * line.direction;
        }
        for p in self.points.iter_mut().flatten() {
            p.point = pose.transform_point(p.point);
        }
        self
    }
}
