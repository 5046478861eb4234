//! The per-step contact stage: rod poses from rapier, the candidate list, the typed contact of
//! each listed pair, its forces, and the forces and torques written onto the bodies. Nothing
//! here allocates once its buffers are warm.

use super::{CandidateSource, ContactOther, ContactRecord, RodEntry, WallEntry};
use crate::contact::geometry::segment::measured_as_skew;
use crate::contact::geometry::{
    face_inside_margin, rod_face_contact_over, rod_rod_contact_at, ClosestPoints, Face, RodAxis,
    RodPairRadii,
};
use crate::contact::stiffness::{line_fit_half_width, LineFitStrip};
use crate::contact::{
    contact_forces, ContactForces, ContactState, Kinematics, LawSettings, LineLaw, LineSpring,
    PairConstants, RollingAxis,
};
use crate::energy::ContactSums;
use crate::neighbors::{
    end_displacement_sq, ListedWall, NeighborList, RodPair, RodsView, WallPair,
};
use crate::registry::{EntityKind, Registry};
use crate::wall::Feature;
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
    /// Listed pairs from which the stage runs in parallel (see [`super::DemSettings`]).
    #[cfg_attr(not(feature = "parallel"), allow(dead_code))]
    pub parallel_pairs: usize,
}

/// The stage's buffers, one entry per rod or wall, kept between steps.
#[derive(Clone, Debug, Default)]
pub(crate) struct ContactStage {
    pub list: NeighborList,
    pub records: Vec<ContactRecord>,
    /// Whether the step leaves `records` empty ([`super::DemPipeline::set_contact_records`]).
    pub skip_records: bool,
    /// The step's contacts summed for the energy ledger and balance.
    pub sums: ContactSums,
    axes: Vec<RodAxis>,
    /// Each rod's velocities at the last call, for the centred velocities of the dashpots.
    previous_velocity: Vec<(Vector, Vector)>,
    /// Each rod's velocities as this call read them (with its pose, in one pass over the
    /// bodies); they become `previous_velocity` at the end of the call.
    velocity_now: Vec<(Vector, Vector)>,
    /// Each rod's axis end points as this call read them (m): for the list's rebuild test and
    /// the proxies' sync.
    ends: Vec<[Vector; 2]>,
    /// The largest squared displacement of a present rod's axis end since the list's last
    /// build (m²), measured by `read_rods`; infinite when the list must be rebuilt anyway.
    largest_end_displacement_sq: f64,
    /// How far each rod has travelled (m): the sum over the steps of the larger displacement
    /// of its axis ends from one call to the next, each addition rounded up, a bound on how far
    /// any point of its axis has moved between any two calls (see [`RodPair::apart_while`]).
    /// Never reset: a pair's bound is its travels' sum then, plus the gap.
    travel: Vec<f64>,
    accumulated: Vec<(Vector, Vector)>,
    had_force: Vec<bool>,
    movable: Vec<bool>,
    present: Vec<bool>,
    wall_poses: Vec<Pose>,
    /// Each wall's kinematics for this step (its body's, or immovable at its pose).
    wall_kinematics: Vec<Kinematics>,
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
    /// What each listed rod pair's contact takes from its rods' radii and materials alone,
    /// index by index with the list's rod pairs (`None`: not touched since the list's last
    /// build), computed at the pair's first contact. Beside the list rather than in it, so
    /// that the pair walk of a gas, whose pairs rarely touch, does not stream it.
    rod_pair_terms: Vec<Option<RodPairTerms>>,
    pub proxies: super::proxies::Proxies,
    /// The parallel path's per-pair results, kept between steps.
    #[cfg(feature = "parallel")]
    rod_outcomes: Vec<Option<Outcome>>,
    #[cfg(feature = "parallel")]
    wall_outcomes: Vec<(Option<Outcome>, f64)>,
}

impl ContactStage {
    /// Makes room for one more rod.
    pub fn add_rod(&mut self, axis: RodAxis, velocity: (Vector, Vector)) {
        self.ends
            .push([axis.point(-axis.half_length), axis.point(axis.half_length)]);
        self.axes.push(axis);
        self.travel.push(0.0);
        self.previous_velocity.push(velocity);
        self.velocity_now.push(velocity);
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
        self.sums = ContactSums::new(self.skip_records);
        self.step += 1;
        let cells = ctx.rods.len() * ctx.materials;
        if self.wall_springs.len() != cells {
            self.wall_springs.clear();
            self.wall_springs.resize(cells, f64::NAN);
        }
        self.read_rods(ctx.rods, bodies, use_proxies.then_some(0.5 * skin));
        self.read_walls(&mut *ctx.walls, colliders, bodies);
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
                    ends: &self.ends,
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
        if rebuilt || self.rod_pair_terms.len() != self.list.rod_pairs().len() {
            self.rod_pair_terms.clear();
            self.rod_pair_terms
                .resize(self.list.rod_pairs().len(), None);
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
            self.proxies.sync(ctx.rods, &self.ends, bodies, colliders);
        }
        self.rod_contacts(&ctx, bodies);
        self.wall_contacts(&ctx, bodies);
        self.write_forces(ctx.rods, bodies);
    }

    /// Reads every rod's pose and velocities, and measures on the way the largest squared
    /// displacement of an axis end since the list's last build (infinite if the list must be
    /// rebuilt anyway), so that the rebuild test needs no pass of its own; with
    /// `proxy_tolerance` (m), notes the proxies that have fallen further behind than that for
    /// the sync, for the same reason.
    fn read_rods(
        &mut self,
        rods: &[RodEntry],
        bodies: &RigidBodySet,
        proxy_tolerance: Option<f64>,
    ) {
        let built = self.list.built_ends(rods.len());
        let mut largest_sq = if built.is_some() {
            0.0f64
        } else {
            f64::INFINITY
        };
        for (i, rod) in rods.iter().enumerate() {
            match bodies.get(rod.handle.body) {
                Some(rb) => {
                    let pose = rb.position();
                    let axis = &mut self.axes[i];
                    axis.center = pose.translation;
                    axis.axis = pose.rotation * Vector::Z;
                    let ends = [axis.point(-axis.half_length), axis.point(axis.half_length)];
                    if let Some(built) = built {
                        // not `f64::max` (see `end_displacement_sq`)
                        let moved = end_displacement_sq(&ends, &built[i]);
                        if moved > largest_sq {
                            largest_sq = moved;
                        }
                    }
                    if let Some(tolerance) = proxy_tolerance {
                        self.proxies.note(i, &ends, tolerance);
                    }
                    let step = end_displacement_sq(&ends, &self.ends[i]).sqrt();
                    if step != 0.0 {
                        // rounded up: a step under half an ulp of the sum would add nothing,
                        // and a rod at rest could creep any distance unseen (a NaN makes the
                        // travel NaN, and a NaN bound skips nothing)
                        self.travel[i] = (self.travel[i] + step).next_up();
                    }
                    self.ends[i] = ends;
                    if self.had_force[i] {
                        // a rod with contacts a step ago most likely has some now: its
                        // kinematics while its body is in cache (the others' at first use)
                        self.kinematics[i] = kinematics(rb, self.previous_velocity[i]);
                        self.kinematics_step[i] = self.step;
                    }
                    self.velocity_now[i] = (rb.linvel(), rb.angvel());
                    self.movable[i] = rb.is_dynamic();
                    self.present[i] = true;
                }
                None => {
                    self.present[i] = false;
                    self.velocity_now[i] = self.previous_velocity[i];
                }
            }
        }
        self.largest_end_displacement_sq = largest_sq;
    }

    fn read_walls(
        &mut self,
        walls: &mut [WallEntry],
        colliders: &ColliderSet,
        bodies: &RigidBodySet,
    ) {
        self.wall_poses.resize(walls.len(), Pose::IDENTITY);
        self.wall_kinematics
            .resize(walls.len(), Kinematics::immovable(Vector::ZERO));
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
            // once a step, not once a contact
            self.wall_kinematics[k] = match wall.handle.body.and_then(|b| bodies.get(b)) {
                Some(body) => kinematics(body, (body.linvel(), body.angvel())),
                None => Kinematics::immovable(pose.translation),
            };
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
            ends: &self.ends,
        };
        let moved = self.wall_moved.iter().copied().fold(0.0, f64::max);
        if self
            .list
            .needs_rebuild_after(self.largest_end_displacement_sq, moved)
        {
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

    /// The rod-rod pairs' contacts and forces: serially, or on rayon's pool when the list
    /// holds at least `parallel_pairs` pairs (feature `parallel`). Both give the same bits:
    /// each pair's forces depend only on its own state and the bodies, and they are added
    /// onto the rods in the list's order either way.
    fn rod_contacts(&mut self, ctx: &StageContext, bodies: &RigidBodySet) {
        #[cfg(feature = "parallel")]
        if self.list.rod_pairs().len() >= ctx.parallel_pairs {
            return self.rod_contacts_parallel(ctx, bodies);
        }
        let ContactStage {
            list,
            records,
            skip_records,
            sums,
            axes,
            travel,
            previous_velocity,
            accumulated,
            present,
            kinematics: kin,
            kinematics_step: kin_step,
            step,
            rod_pair_terms,
            ..
        } = self;
        let mut sink = Sink::new(accumulated, records, *skip_records, sums);
        let now = StepView::of_rods(axes, travel, present);
        for (pair, terms) in list
            .rod_pairs_mut()
            .iter_mut()
            .zip(rod_pair_terms.iter_mut())
        {
            let mut touch = rod_pair_touch(pair, terms, ctx, &now);
            // the terms are there whenever the rods touch: `rod_pair_touch` filled them
            let (Some(contact), Some(terms)) = (&mut touch, terms.as_ref()) else {
                pair.state = ContactState::default();
                continue;
            };
            set_rod_strip(contact, terms);
            let (i, j) = (pair.i as usize, pair.j as usize);
            if !(cache_kinematics(
                kin,
                kin_step,
                *step,
                i,
                &ctx.rods[i],
                bodies,
                previous_velocity,
            ) && cache_kinematics(
                kin,
                kin_step,
                *step,
                j,
                &ctx.rods[j],
                bodies,
                previous_velocity,
            )) {
                continue;
            }
            let age = pair.state.steps;
            if let Some(forces) = &rod_pair_forces(pair, contact, terms, ctx, axes, kin) {
                add_rod_outcome(pair, age, forces, ctx, &mut sink);
            }
        }
    }

    fn wall_contacts(&mut self, ctx: &StageContext, bodies: &RigidBodySet) {
        #[cfg(feature = "parallel")]
        if self.list.wall_pairs().len() >= ctx.parallel_pairs {
            return self.wall_contacts_parallel(ctx, bodies);
        }
        let ContactStage {
            list,
            records,
            skip_records,
            sums,
            axes,
            travel,
            wall_moved,
            previous_velocity,
            accumulated,
            present,
            wall_kinematics,
            kinematics: kin,
            kinematics_step: kin_step,
            step,
            wall_springs,
            ..
        } = self;
        let mut sink = Sink::new(accumulated, records, *skip_records, sums);
        let now = StepView {
            axes,
            travel,
            present,
            wall_moved,
        };
        for pair in list.wall_pairs_mut() {
            let i = pair.rod as usize;
            let mut spring =
                wall_springs[i * ctx.materials + ctx.walls[pair.wall as usize].material.0];
            let mut touch = wall_pair_touch(pair, ctx, &now);
            let Some(contact) = &mut touch else {
                pair.state = ContactState::default();
                continue;
            };
            set_wall_spring(contact, pair, ctx, &mut spring);
            if !cache_kinematics(
                kin,
                kin_step,
                *step,
                i,
                &ctx.rods[i],
                bodies,
                previous_velocity,
            ) {
                continue;
            }
            let age = pair.state.steps;
            let forces = wall_pair_forces(pair, contact, ctx, axes, wall_kinematics, kin);
            store_spring(wall_springs, ctx, pair, spring);
            if let Some(forces) = &forces {
                add_wall_outcome(pair, age, forces, ctx, wall_kinematics, &mut sink);
            }
        }
    }

    /// Every present rod's kinematics for this step (the parallel path reads them shared).
    #[cfg(feature = "parallel")]
    fn cache_all_kinematics(&mut self, rods: &[RodEntry], bodies: &RigidBodySet) {
        for (i, rod) in rods.iter().enumerate() {
            if self.present[i] {
                cache_kinematics(
                    &mut self.kinematics,
                    &mut self.kinematics_step,
                    self.step,
                    i,
                    rod,
                    bodies,
                    &self.previous_velocity,
                );
            }
        }
    }

    #[cfg(feature = "parallel")]
    fn rod_contacts_parallel(&mut self, ctx: &StageContext, bodies: &RigidBodySet) {
        use rayon::prelude::*;
        self.cache_all_kinematics(ctx.rods, bodies);
        let ContactStage {
            list,
            records,
            skip_records,
            sums,
            axes,
            travel,
            accumulated,
            present,
            kinematics: kin,
            kinematics_step: kin_step,
            step,
            rod_outcomes,
            rod_pair_terms,
            ..
        } = self;
        let mut sink = Sink::new(accumulated, records, *skip_records, sums);
        let pairs = list.rod_pairs_mut();
        rod_outcomes.resize(pairs.len(), None);
        let now = StepView::of_rods(axes, travel, present);
        let (axes, kin, kin_step, step) = (&*axes, &*kin, &*kin_step, *step);
        pairs
            .par_iter_mut()
            .zip(rod_outcomes.par_iter_mut())
            .zip(rod_pair_terms.par_iter_mut())
            .with_min_len(PARALLEL_CHUNK)
            .for_each(|((pair, out), terms)| {
                *out = None;
                let mut touch = rod_pair_touch(pair, terms, ctx, &now);
                // the terms are there whenever the rods touch: `rod_pair_touch` filled them
                let (Some(touch), Some(terms)) = (&mut touch, terms.as_ref()) else {
                    pair.state = ContactState::default();
                    return;
                };
                set_rod_strip(touch, terms);
                if kin_step[pair.i as usize] == step && kin_step[pair.j as usize] == step {
                    let age = pair.state.steps;
                    *out = rod_pair_forces(pair, touch, terms, ctx, axes, kin)
                        .map(|forces| Outcome { age, forces });
                }
            });
        for (pair, out) in pairs.iter().zip(rod_outcomes.iter()) {
            if let Some(Outcome { age, forces }) = out {
                add_rod_outcome(pair, *age, forces, ctx, &mut sink);
            }
        }
    }

    #[cfg(feature = "parallel")]
    fn wall_contacts_parallel(&mut self, ctx: &StageContext, bodies: &RigidBodySet) {
        use rayon::prelude::*;
        self.cache_all_kinematics(ctx.rods, bodies);
        let ContactStage {
            list,
            records,
            skip_records,
            sums,
            axes,
            travel,
            wall_moved,
            accumulated,
            present,
            wall_kinematics,
            kinematics: kin,
            kinematics_step: kin_step,
            step,
            wall_springs,
            wall_outcomes,
            ..
        } = self;
        let mut sink = Sink::new(accumulated, records, *skip_records, sums);
        let pairs = list.wall_pairs_mut();
        wall_outcomes.resize(pairs.len(), (None, f64::NAN));
        let now = StepView {
            axes,
            travel,
            present,
            wall_moved,
        };
        let (axes, kin, kin_step, step) = (&*axes, &*kin, &*kin_step, *step);
        let (springs, walls) = (&*wall_springs, &*wall_kinematics);
        pairs
            .par_iter_mut()
            .zip(wall_outcomes.par_iter_mut())
            .with_min_len(PARALLEL_CHUNK)
            .for_each(|(pair, out)| {
                *out = (None, f64::NAN);
                let i = pair.rod as usize;
                let mut spring =
                    springs[i * ctx.materials + ctx.walls[pair.wall as usize].material.0];
                let Some(mut contact) = wall_pair_touch(pair, ctx, &now) else {
                    pair.state = ContactState::default();
                    return;
                };
                set_wall_spring(&mut contact, pair, ctx, &mut spring);
                if kin_step[i] == step {
                    let age = pair.state.steps;
                    let forces = wall_pair_forces(pair, &contact, ctx, axes, walls, kin);
                    *out = (forces.map(|forces| Outcome { age, forces }), spring);
                }
            });
        for (pair, (out, spring)) in pairs.iter().zip(wall_outcomes.iter()) {
            store_spring(wall_springs, ctx, pair, *spring);
            if let Some(Outcome { age, forces }) = out {
                add_wall_outcome(pair, *age, forces, ctx, walls, &mut sink);
            }
        }
    }

    /// Writes the accumulated forces into the bodies and clears the accumulators for the next
    /// call (here, in the pass that reads them, rather than in a pass of its own: every call
    /// of `run` ends here, so they are zero when the next one starts accumulating).
    fn write_forces(&mut self, rods: &[RodEntry], bodies: &mut RigidBodySet) {
        // the velocities read with the poses (apply_forces changes none)
        std::mem::swap(&mut self.previous_velocity, &mut self.velocity_now);
        for (rod, (acc, had)) in rods
            .iter()
            .zip(self.accumulated.iter_mut().zip(self.had_force.iter_mut()))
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
            *acc = (Vector::ZERO, Vector::ZERO);
        }
    }
}

/// Adds a contact's force and torque to rod `i`'s accumulator: as the first body
/// (`first`) or the second.
fn accumulate(accumulated: &mut [(Vector, Vector)], i: usize, forces: &ContactForces, first: bool) {
    let acc = &mut accumulated[i];
    if first {
        acc.0 += forces.force;
        acc.1 += forces.torque1;
    } else {
        acc.0 -= forces.force;
        acc.1 += forces.torque2;
    }
}

/// Pairs per rayon task: enough work per task that scheduling costs little.
#[cfg(feature = "parallel")]
const PARALLEL_CHUNK: usize = 256;

/// A pair's forces this step, and its age before the step (the parallel paths' buffers).
#[cfg(feature = "parallel")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Outcome {
    age: u32,
    forces: crate::contact::ContactForces,
}

/// The rods as a step's pair walk reads them (`ContactStage`'s fields of the same names).
#[derive(Clone, Copy)]
struct StepView<'a> {
    axes: &'a [RodAxis],
    travel: &'a [f64],
    present: &'a [bool],
    /// How far each wall has moved since the list's build (m; empty for the rod pairs).
    wall_moved: &'a [f64],
}

impl<'a> StepView<'a> {
    /// The view of the rod pairs' walk, which reads no wall.
    fn of_rods(axes: &'a [RodAxis], travel: &'a [f64], present: &'a [bool]) -> Self {
        StepView {
            axes,
            travel,
            present,
            wall_moved: &[],
        }
    }
}

/// What two listed rods touch with, if they touch (the contact alone, as for walls; its line
/// gets the pair's strip from [`set_rod_strip`]). `terms` is the pair's entry in
/// `ContactStage::rod_pair_terms`, filled here at the pair's first contact. A pair found
/// apart is skipped until the rods have travelled (`travel`, see `ContactStage::travel`) the
/// gap found ([`RodPair::apart_while`]).
fn rod_pair_touch(
    pair: &mut RodPair,
    terms: &mut Option<RodPairTerms>,
    ctx: &StageContext,
    now: &StepView,
) -> Option<crate::contact::Contact> {
    let (i, j) = (pair.i as usize, pair.j as usize);
    if !(now.present[i] && now.present[j]) {
        return None;
    }
    let travelled = now.travel[i] + now.travel[j];
    if travelled < pair.apart_while {
        return None;
    }
    let (a, b) = (&now.axes[i], &now.axes[j]);
    let reach = a.half_length + a.radius + b.half_length + b.radius;
    if (a.center - b.center).length_squared() >= reach * reach {
        return None;
    }
    let closest = ClosestPoints::of(a, b);
    // the contact's own test (`rod_rod_contact_at`), made here to keep the gap it finds
    let overlap = a.radius + b.radius - closest.distance;
    if overlap <= 0.0 {
        pair.apart_while = apart_while(a, b, travelled, -overlap);
        return None;
    }
    let terms = terms.get_or_insert_with(|| RodPairTerms::of(pair, ctx, a, b));
    let width = terms.strip.map_or(0.0, |strip| strip.half_width);
    rod_rod_contact_at(a, b, &closest, &terms.radii, ctx.settings.junctions, width)
}

/// Relative rounding margin of [`apart_while`] and [`inside_while`]: the distances computed
/// for a pair at two steps, and the sums of two travels compared, are each within a few ulps
/// of the magnitudes involved (the coordinates, the travels); this is some 4 500 ulps of them.
/// (The travels themselves are summed rounding up, see `ContactStage::travel`.)
const APART_ROUNDING: f64 = 1e-12;

/// How much the computed distance of two axes may exceed the true one, per metre of their
/// half-lengths summed: the margin of axes above the parallel threshold, and the cap of
/// [`axis_distance_excess`]'s own for those below. Nearly parallel axes (`sin²θ` up to
/// `PARALLEL_SIN2` = 1e-14) are measured at the middle of their common stretch, up to `sin θ`
/// (1e-7) times the stretch above their closest points; just above that threshold the
/// closest points' parameters are ill-conditioned (errors of some `ε / sin²θ` of the
/// lengths), which puts the distance up to some `ε / sin θ`, 2e-9, of them too high. Twice
/// the larger.
const AXIS_DISTANCE_EXCESS: f64 = 2e-7;

/// [`RodPair::apart_while`] (m) of rods `a` and `b` found `gap` (m) apart when their travels
/// summed to `travelled` (m): that sum plus the gap less the margins for the rounding and for
/// the distance's excess ([`AXIS_DISTANCE_EXCESS`]), or 0 (not known) if they take the whole
/// gap.
fn apart_while(a: &RodAxis, b: &RodAxis, travelled: f64, gap: f64) -> f64 {
    let magnitude = a.center.abs().max_element()
        + b.center.abs().max_element()
        + a.half_length
        + b.half_length
        + a.radius
        + b.radius
        + travelled;
    travel_bound(
        travelled,
        gap - axis_distance_excess(a, b) - APART_ROUNDING * magnitude,
    )
}

/// How much the computed distance of axes `a` and `b` may exceed the true one (m).
///
/// Axes that `closest_axis_parameters` takes as parallel (`1 - c²` at most `PARALLEL_SIN2`,
/// asked of the same `measured_as_skew`, so in the same branch) are measured at the middle of
/// their common stretch: at most `sin θ` times the stretch (under the half-lengths summed)
/// above their closest points, the other axis's point being a projection, which is well
/// conditioned. `sin θ` is bounded by the cross product's length plus 1e-15 (for unit axes each
/// component is within 2.3e-16 of the exact one, the length within 4e-16), and 1e-12 more
/// relative, for axes a few ulps off unit length. Other axes take [`AXIS_DISTANCE_EXCESS`],
/// whose ill-conditioned closest points this cannot bound. A bed's rods lie parallel to within
/// rounding: most of their gaps fall under `AXIS_DISTANCE_EXCESS`'s margin (1.6 nm for rods 8 mm
/// long) and over this one.
fn axis_distance_excess(a: &RodAxis, b: &RodAxis) -> f64 {
    let reach = a.half_length + b.half_length;
    if measured_as_skew(a.axis.dot(b.axis)) {
        return AXIS_DISTANCE_EXCESS * reach;
    }
    let sin_bound = (a.axis.cross(b.axis).length() + 1e-15) * (1.0 + 1e-12);
    sin_bound.min(AXIS_DISTANCE_EXCESS) * reach
}

/// The travel (m) below which a bound holds: `travelled` plus the `room` (m) the bound has
/// left, or 0 (not known, every travel is at least 0) if it has none.
fn travel_bound(travelled: f64, room: f64) -> f64 {
    if room > 0.0 {
        travelled + room
    } else {
        0.0
    }
}

/// What a listed rod pair's contact takes from its rods' radii and materials alone (see
/// `ContactStage::rod_pair_terms`).
#[derive(Clone, Copy, Debug)]
struct RodPairTerms {
    /// The geometry's terms.
    radii: RodPairRadii,
    /// The fitted line law's strip (`None` with the exact law, which has none).
    strip: Option<LineFitStrip>,
}

impl RodPairTerms {
    fn of(pair: &RodPair, ctx: &StageContext, a: &RodAxis, b: &RodAxis) -> RodPairTerms {
        let radii = RodPairRadii::of(a, b);
        let strip = match ctx.settings.line_law {
            LineLaw::Fitted { max_line_load } => Some(LineFitStrip::of(
                radii.reduced,
                rod_pair_constants(pair, ctx).e_star,
                max_line_load,
            )),
            LineLaw::Exact => None,
        };
        RodPairTerms { radii, strip }
    }
}

/// Gives two rods' line the pair's strip (none with the exact law). In place, after the
/// geometry: the contact is large, and each move is a copy.
fn set_rod_strip(touch: &mut crate::contact::Contact, terms: &RodPairTerms) {
    if let (Some(line), Some(strip)) = (touch.line.as_mut(), terms.strip) {
        line.spring = LineSpring::FitLogHalfWidth(strip.log_half_width);
    }
}

fn rod_pair_constants<'a>(pair: &RodPair, ctx: &StageContext<'a>) -> &'a PairConstants {
    let (ri, rj) = (&ctx.rods[pair.i as usize], &ctx.rods[pair.j as usize]);
    &ctx.constants[ri.material.0 * ctx.materials + rj.material.0]
}

/// The forces of two touching rods, updating the pair's state (reset if the law finds no
/// force).
fn rod_pair_forces(
    pair: &mut RodPair,
    contact: &crate::contact::Contact,
    terms: &RodPairTerms,
    ctx: &StageContext,
    axes: &[RodAxis],
    kin: &[Kinematics],
) -> Option<ContactForces> {
    let (i, j) = (pair.i as usize, pair.j as usize);
    let constants = rod_pair_constants(pair, ctx);
    let rolling = (constants.rolling_friction > 0.0)
        .then(|| {
            let reduced = terms.radii.reduced;
            RollingAxis::of(axes[i].axis, Some(axes[j].axis), contact.normal, reduced)
        })
        .flatten();
    evaluate(
        contact,
        &kin[i],
        &kin[j],
        constants,
        ctx,
        rolling,
        &mut pair.state,
    )
}

/// One listed pair's forces from its contact, and its state carried on: aged by a step while
/// the bodies push on each other, reset (the springs gone) once they do not.
fn evaluate(
    contact: &crate::contact::Contact,
    body1: &Kinematics,
    body2: &Kinematics,
    constants: &PairConstants,
    ctx: &StageContext,
    rolling: Option<RollingAxis>,
    state: &mut ContactState,
) -> Option<ContactForces> {
    let forces = contact_forces(
        contact,
        body1,
        body2,
        constants,
        &ctx.settings,
        rolling,
        state,
    );
    // tested, not moved out and back in: each move of the forces is a copy
    match &forces {
        Some(_) => state.steps = state.steps.saturating_add(1),
        None => *state = ContactState::default(),
    }
    forces
}

/// Where a contact's outcome goes: its force and torques onto the rods' accumulators, its
/// powers and stored energies into the step's sums, and its record, if records are kept.
struct Sink<'a> {
    accumulated: &'a mut [(Vector, Vector)],
    records: Option<&'a mut Vec<ContactRecord>>,
    sums: &'a mut ContactSums,
}

impl<'a> Sink<'a> {
    fn new(
        accumulated: &'a mut [(Vector, Vector)],
        records: &'a mut Vec<ContactRecord>,
        skip_records: bool,
        sums: &'a mut ContactSums,
    ) -> Self {
        Sink {
            accumulated,
            records: (!skip_records).then_some(records),
            sums,
        }
    }
}

fn add_rod_outcome(
    pair: &RodPair,
    age: u32,
    forces: &ContactForces,
    ctx: &StageContext,
    sink: &mut Sink,
) {
    accumulate(sink.accumulated, pair.i as usize, forces, true);
    accumulate(sink.accumulated, pair.j as usize, forces, false);
    sink.sums.add_rates(forces, None);
    let Some(records) = sink.records.as_deref_mut() else {
        sink.sums.add_stored(forces);
        return;
    };
    let (ri, rj) = (&ctx.rods[pair.i as usize], &ctx.rods[pair.j as usize]);
    records.push(ContactRecord {
        collider1: ri.handle.collider,
        collider2: rj.handle.collider,
        body1: ri.handle.body,
        body2: Some(rj.handle.body),
        rod1: pair.i,
        other: ContactOther::Rod(pair.j),
        age,
        forces: *forces,
    });
}

/// What a listed rod touches a wall's feature with, if it does (its line's spring is given
/// by [`set_wall_spring`]). The contact is returned as the geometry made it, never moved in
/// between: it is large, and each move is a copy in the per-contact path.
fn wall_pair_touch(
    pair: &mut WallPair,
    ctx: &StageContext,
    now: &StepView,
) -> Option<crate::contact::Contact> {
    let i = pair.rod as usize;
    if !now.present[i] {
        return None;
    }
    let (rod, world) = (&now.axes[i], &ctx.walls[pair.wall as usize].world);
    match pair.feature {
        Feature::Face(f) => {
            let face = &world.faces[f as usize];
            // the bound holds for the face where it was measured: the wall at its built pose
            let still = now.wall_moved[pair.wall as usize] == 0.0;
            let inside = still && now.travel[i] < pair.inside_while;
            if still && !inside {
                pair.inside_while = inside_while(rod, face, now.travel[i]);
            }
            rod_face_contact_over(rod, face, inside)
        }
        Feature::Edge(_) => {
            // only an edge's line needs the fitted law's width (a square root and a division)
            let e_star = wall_pair_constants(pair, ctx).e_star;
            let width = line_fit_half_width(rod.radius, e_star, ctx.settings.line_law);
            world.contact(pair.feature, rod, width)
        }
        Feature::Vertex(_) => world.contact(pair.feature, rod, 0.0),
    }
}

/// [`WallPair::inside_while`] (m) of a rod on a face, the rod having travelled `travel` (m):
/// that plus the room it has inside the face ([`face_inside_margin`]) less the rounding
/// margin, or 0 (not known) if it has none.
fn inside_while(rod: &RodAxis, face: &Face, travel: f64) -> f64 {
    let magnitude =
        rod.center.abs().max_element() + rod.half_length + rod.radius + face.magnitude() + travel;
    travel_bound(
        travel,
        face_inside_margin(rod, face, APART_ROUNDING * magnitude),
    )
}

/// Gives a wall contact's line its spring per unit length. `spring` is the cached value or
/// NaN: left as the one the line used (computed now if it was NaN).
fn set_wall_spring(
    touch: &mut crate::contact::Contact,
    pair: &WallPair,
    ctx: &StageContext,
    spring: &mut f64,
) {
    if let Some(line) = touch.line.as_mut() {
        if spring.is_nan() {
            let e_star = wall_pair_constants(pair, ctx).e_star;
            *spring = wall_line_spring(ctx.settings.line_law, line, e_star);
        }
        line.spring = LineSpring::PerLength(*spring);
    }
}

fn wall_pair_constants<'a>(pair: &WallPair, ctx: &StageContext<'a>) -> &'a PairConstants {
    let rod = &ctx.rods[pair.rod as usize];
    let wall = &ctx.walls[pair.wall as usize];
    &ctx.constants[rod.material.0 * ctx.materials + wall.material.0]
}

/// Keeps a line spring computed this step for the pair's rod and wall material.
fn store_spring(springs: &mut [f64], ctx: &StageContext, pair: &WallPair, spring: f64) {
    let cell =
        &mut springs[pair.rod as usize * ctx.materials + ctx.walls[pair.wall as usize].material.0];
    if cell.is_nan() {
        *cell = spring;
    }
}

/// The forces of a rod touching a wall, updating the pair's state.
fn wall_pair_forces(
    pair: &mut WallPair,
    contact: &crate::contact::Contact,
    ctx: &StageContext,
    axes: &[RodAxis],
    walls: &[Kinematics],
    kin: &[Kinematics],
) -> Option<ContactForces> {
    let i = pair.rod as usize;
    let constants = wall_pair_constants(pair, ctx);
    let rolling = (constants.rolling_friction > 0.0)
        .then(|| RollingAxis::of(axes[i].axis, None, contact.normal, axes[i].radius))
        .flatten();
    evaluate(
        contact,
        &kin[i],
        &walls[pair.wall as usize],
        constants,
        ctx,
        rolling,
        &mut pair.state,
    )
}

fn add_wall_outcome(
    pair: &WallPair,
    age: u32,
    forces: &ContactForces,
    ctx: &StageContext,
    wall_kinematics: &[Kinematics],
    sink: &mut Sink,
) {
    accumulate(sink.accumulated, pair.rod as usize, forces, true);
    sink.sums
        .add_rates(forces, Some(&wall_kinematics[pair.wall as usize]));
    let Some(records) = sink.records.as_deref_mut() else {
        sink.sums.add_stored(forces);
        return;
    };
    let rod = &ctx.rods[pair.rod as usize];
    let wall = &ctx.walls[pair.wall as usize];
    records.push(ContactRecord {
        collider1: rod.handle.collider,
        collider2: wall.handle.collider,
        body1: rod.handle.body,
        body2: wall.handle.body,
        rod1: pair.rod,
        other: ContactOther::Wall(pair.wall, pair.feature),
        age,
        forces: *forces,
    });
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

#[cfg(test)]
mod tests {
    use super::*;

    fn rod(center: Vector, axis: Vector) -> RodAxis {
        RodAxis {
            center,
            axis,
            half_length: 4e-3,
            radius: 1e-3,
        }
    }

    /// Side-by-side rods 8 mm long and 1 nm apart, as in a settled bed: parallel ones are
    /// skipped for almost the whole gap (their margin is the cross product's, some 1e-17 m,
    /// and the rounding's, 1.2e-14 m), while a pair turned 2e-7 rad, above the parallel
    /// threshold, keeps the 1.6 nm margin, and with it no room at all.
    #[test]
    fn parallel_neighbours_a_nanometre_apart_are_skipped_and_skewed_ones_are_not() {
        let gap = 1e-9;
        let a = rod(Vector::ZERO, Vector::X);
        let b = rod(Vector::new(0.0, 2e-3 + gap, 0.0), Vector::X);
        let bound = apart_while(&a, &b, 0.0, gap);
        assert!(bound > 0.99 * gap, "{bound}");
        let tilt: f64 = 2e-7;
        let c = rod(b.center, Vector::new(tilt.cos(), tilt.sin(), 0.0));
        assert_eq!(apart_while(&a, &c, 0.0, gap), 0.0);
    }
}
