//! The per-step contact stage: rod poses from rapier, the candidate list, the typed contact of
//! each listed pair, its forces, and the forces and torques written onto the bodies. Nothing
//! here allocates once its buffers are warm.

use super::{CandidateSource, ContactOther, ContactRecord, RodEntry, WallEntry};
use crate::contact::geometry::{rod_rod_contact, RodAxis};
use crate::contact::stiffness::line_fit_half_width;
use crate::contact::{
    contact_forces, ContactState, Kinematics, LawSettings, PairConstants, RollingAxis,
};
use crate::neighbors::{ListedWall, NeighborList, RodsView};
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
    /// Each rod's kinematics, computed at its first contact of the step.
    kinematics: Vec<Kinematics>,
    /// The step at which each `kinematics` entry was computed.
    kinematics_step: Vec<u64>,
    step: u64,
    /// The line spring per unit length (N/m²) of each rod on each wall material (NaN: not yet
    /// computed), `rod × materials + material`: constant, so computed once.
    wall_springs: Vec<f64>,
    pub proxies: super::proxies::Proxies,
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
        self.kinematics.push(Kinematics::immovable(Vector::ZERO));
        self.kinematics_step.push(u64::MAX);
        self.proxies
            .add_rod([axis.point(-axis.half_length), axis.point(axis.half_length)]);
    }

    /// What rod `i` carries from one step to the next besides its body: its velocities at
    /// the last call (the dashpots' centred velocities) and whether the DEM wrote a force on
    /// it (the next call must then reset it). Saved in world snapshots.
    pub fn rod_memory(&self, i: usize) -> ((Vector, Vector), bool) {
        (self.previous_velocity[i], self.had_force[i])
    }

    /// Restores [`ContactStage::rod_memory`] from a snapshot.
    pub fn set_rod_memory(&mut self, i: usize, velocity: (Vector, Vector), had_force: bool) {
        self.previous_velocity[i] = velocity;
        self.had_force[i] = had_force;
    }

    /// Rod `i`'s velocities (linear, angular) as the last call read them: the half step
    /// before the positions of its contacts (for the energy ledger's kinetic energy).
    pub fn previous_velocity(&self, i: usize) -> (Vector, Vector) {
        self.previous_velocity[i]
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

    /// One step's contacts and forces; with `use_proxies`, the rod colliders' proxies are
    /// kept up to date (see [`super::proxies`]).
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &mut self,
        ctx: StageContext,
        skin: f64,
        source: CandidateSource,
        use_proxies: bool,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        narrow_phase: &NarrowPhase,
    ) {
        self.records.clear();
        self.step += 1;
        let cells = ctx.rods.len() * ctx.materials;
        if self.wall_springs.len() != cells {
            self.wall_springs.clear();
            self.wall_springs.resize(cells, f64::NAN);
        }
        for acc in &mut self.accumulated {
            *acc = (Vector::ZERO, Vector::ZERO);
        }
        self.read_rods(ctx.rods, bodies);
        self.read_walls(&mut *ctx.walls, colliders);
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
        if use_proxies {
            let half = 0.5 * skin;
            if rebuilt || self.proxies.app_changed(colliders, half) {
                let reach = 2.0 * skin;
                self.proxies.update_attachments(
                    ctx.rods,
                    ctx.registry,
                    &self.list,
                    bodies,
                    colliders,
                    reach,
                );
            }
            let ends = self
                .axes
                .iter()
                .map(|a| [a.point(-a.half_length), a.point(a.half_length)]);
            self.proxies.sync(ctx.rods, ends, bodies, colliders, half);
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

    fn read_walls(&mut self, walls: &mut [WallEntry], colliders: &ColliderSet) {
        self.wall_poses.resize(walls.len(), Pose::IDENTITY);
        self.wall_moved.resize(walls.len(), 0.0);
        for (k, wall) in walls.iter_mut().enumerate() {
            let pose = colliders
                .get(wall.handle.collider)
                .map_or(wall.built_pose, |c| *c.position());
            if wall.world_pose != Some(pose) {
                wall.geometry.transform_into(&pose, &mut wall.world);
                wall.world_pose = Some(pose);
            }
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
            kinematics: kin,
            kinematics_step: kin_step,
            step,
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
            if !(cache_kinematics(kin, kin_step, *step, i, ri, bodies, previous_velocity)
                && cache_kinematics(kin, kin_step, *step, j, rj, bodies, previous_velocity))
            {
                continue;
            }
            let (ki, kj) = (&kin[i], &kin[j]);
            let rolling = (constants.rolling_friction > 0.0)
                .then(|| RollingAxis::of(a.axis, Some(b.axis), contact.normal, reduced))
                .flatten();
            let age = pair.state.steps;
            let Some(forces) = contact_forces(
                &contact,
                ki,
                kj,
                constants,
                &ctx.settings,
                rolling,
                &mut pair.state,
            ) else {
                pair.state = ContactState::default();
                continue;
            };
            pair.state.steps = age.saturating_add(1);
            accumulate(accumulated, i, &forces, true);
            accumulate(accumulated, j, &forces, false);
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
            kinematics: kin,
            kinematics_step: kin_step,
            step,
            wall_springs,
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
            let contact = if present[i] {
                wall.world.contact(pair.feature, axis, width)
            } else {
                None
            };
            let Some(mut contact) = contact else {
                pair.state = ContactState::default();
                continue;
            };
            if let Some(line) = &mut contact.line {
                let cell = &mut wall_springs[i * ctx.materials + wall.material.0];
                if cell.is_nan() {
                    *cell = wall_line_spring(ctx.settings.line_law, line, constants.e_star);
                }
                line.spring_per_length = Some(*cell);
            }
            if !cache_kinematics(kin, kin_step, *step, i, rod, bodies, previous_velocity) {
                continue;
            }
            let kr = &kin[i];
            let kw = match wall.handle.body.and_then(|b| bodies.get(b)) {
                Some(body) => kinematics(body, (body.linvel(), body.angvel())),
                None => Kinematics::immovable(pose.translation),
            };
            let rolling = (constants.rolling_friction > 0.0)
                .then(|| RollingAxis::of(axis.axis, None, contact.normal, axis.radius))
                .flatten();
            let age = pair.state.steps;
            let Some(forces) = contact_forces(
                &contact,
                kr,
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
            accumulate(accumulated, i, &forces, true);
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

/// Adds a contact's force and torque to rod `i`'s accumulator: as the first body
/// (`first`) or the second.
fn accumulate(
    accumulated: &mut [(Vector, Vector)],
    i: usize,
    forces: &crate::contact::ContactForces,
    first: bool,
) {
    let acc = &mut accumulated[i];
    if first {
        acc.0 += forces.force;
        acc.1 += forces.torque1;
    } else {
        acc.0 -= forces.force;
        acc.1 += forces.torque2;
    }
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

/// Computes rod `i`'s kinematics for this step into `cache` at its first use; `false` if its
/// body is gone.
fn cache_kinematics(
    cache: &mut [Kinematics],
    stamps: &mut [u64],
    step: u64,
    i: usize,
    rod: &RodEntry,
    bodies: &RigidBodySet,
    previous_velocity: &[(Vector, Vector)],
) -> bool {
    if stamps[i] != step {
        let Some(rb) = bodies.get(rod.handle.body) else {
            return false;
        };
        cache[i] = kinematics(rb, previous_velocity[i]);
        stamps[i] = step;
    }
    true
}

/// The spring per unit length (N/m²) of a rod's line on a wall: eq 4's for the rod's cylinder
/// length (the line's `stiffness_length`), the same for every contact of the pair.
fn wall_line_spring(
    law: crate::contact::LineLaw,
    line: &crate::contact::LinePart,
    e_star: f64,
) -> f64 {
    let (length, radius) = (line.stiffness_length, line.effective_radius);
    match law {
        crate::contact::LineLaw::Fitted { max_line_load } => {
            crate::contact::stiffness::line_stiffness(length, radius, e_star, max_line_load)
                / length
        }
        // the exact law's spring depends on the load: not cached
        crate::contact::LineLaw::Exact => f64::NAN,
    }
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
