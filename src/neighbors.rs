//! The DEM's own neighbour list: a Verlet list with a skin, so that rapier never visits a
//! pair of DEM bodies.
//!
//! **What it holds.** Every pair of rods whose axis segments are closer than `r1 + r2 + s`
//! (s the skin), and every rod and wall feature (face, edge, vertex) that a rod of radius
//! `r + s` would touch, each pair with its [`ContactState`]. Both lists are sorted (by rod
//! indices, then wall and feature), so the forces are summed in the same order whatever the
//! history of rebuilds: a run restarted from a checkpoint, whose first list is built at a
//! different step, sums the same contacts in the same order.
//!
//! **When it is rebuilt.** A point of a rigid segment moves no more than the farther of its
//! two end points. So while no rod's axis end has moved more than `s/2` since the last build,
//! no two rods have closed by more than `s`, and a pair left out (farther than `r1 + r2 + s`)
//! cannot touch; against a wall that moved by at most `d_w`, a rod that moved by `d_r` has
//! closed by at most `d_r + d_w`. The list is rebuilt when `2 max d_r > s` or
//! `max d_r + max d_w > s`, and whenever bodies are added or removed. The test compares it with
//! a brute-force search every step (`tests/neighbors.rs`).
//!
//! **Between rebuilds.** The same bound skips work on listed pairs. Each rod's travel is summed
//! step by step (the larger displacement of its axis ends from one step to the next, each
//! addition rounded up, so that no creep is lost in a large sum), and the travel between two
//! steps bounds how far any point of its axis has moved. Two rods found `g` apart close by at
//! most the sum of their travels since, so the pair is not looked at again until that sum has
//! grown by `g` ([`RodPair::apart_while`]): a bed's side-by-side neighbours some nanometres
//! apart, or a gas's listed pairs, cost a comparison a step instead of a segment distance. A
//! rod found over a face's polygon, its ends more than a cap's patch inside its sides, stays
//! there while its travel is below that room, and the face's contact skips the polygon's tests
//! ([`WallPair::inside_while`]; only while the wall is at its pose of the last build). Both
//! bounds keep a rounding allowance of about 4 500 ulps of the magnitudes involved, and the
//! pair's also the computed distance's excess over the true one for nearly parallel axes (for
//! axes the closest-point search takes as parallel, the angle's sine bounded from their cross
//! product, else 2e-7, times the half-lengths summed); a new list starts them unknown. So a
//! skipped pair is one the contact test would have found apart, and a skipped polygon test
//! one that would have found the rod inside: the bits are those of a run without the bounds.
//! `tests/neighbors.rs` compares with a run whose list is rebuilt at every step (a skin of
//! 1e-12 m, so no bound is ever used): rods sliding into each other and over a table's sides,
//! the table still and moving; rods turning through the parallel threshold; a creep after a
//! long travel.
//!
//! **How.** Rod pairs from parry's [`Bvh`] over the rods' axis boxes (inflated by `r + s/2`),
//! self-traversed, then filtered by the exact segment distance; wall features from a static
//! [`Bvh`] per bounded wall, queried with each rod's box in the wall's frame grown by `r + s`
//! (a half-space's one face: its contact test at radius `r + s`). The states of pairs that
//! persist are carried into the new list by a merge of the two sorted lists. Buffers are kept
//! between builds.

use crate::contact::geometry::{closest_axis_parameters, RodAxis};
use crate::contact::ContactState;
use crate::wall::{Feature, WallGeometry};
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::parry::bounding_volume::Aabb;
use rapier3d_f64::parry::partitioning::{Bvh, BvhBuildStrategy, BvhWorkspace};

/// Two rods within the skin of each other (`i < j`, rod indices).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodPair {
    /// The first rod.
    pub i: u32,
    /// The second rod.
    pub j: u32,
    /// The two rods stay apart while the sum of their travels (how far each rod's axis ends
    /// have gone, step by step, as the pipeline sums them) is below this (m): the sum when
    /// their distance was last computed, plus the gap between their surfaces then, less
    /// margins for the rounding and for the computed distance's excess over the true one. Two
    /// segments whose points have moved by `d_1` and `d_2` have closed by at most `d_1 + d_2`,
    /// so until then the pair is skipped without its distance. 0 (a new pair): not known.
    pub apart_while: f64,
    /// The contact's state.
    pub state: ContactState,
}

/// A rod within the skin of a wall feature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallPair {
    /// The rod.
    pub rod: u32,
    /// The wall (index in the pipeline's walls).
    pub wall: u32,
    /// The feature.
    pub feature: Feature,
    /// For a face of a wall that has not moved since the list's build: the rod's axis lies
    /// over the face's polygon, both ends more than a cap patch inside its sides, while the
    /// rod's travel (see [`RodPair::apart_while`]) is below this (m), and the contact skips
    /// the polygon's tests ([`crate::contact::geometry::rod_face_contact_over`]). 0: not
    /// known (and for edges and vertices).
    pub inside_while: f64,
    /// The contact's state.
    pub state: ContactState,
}

impl RodPair {
    fn key(&self) -> (u32, u32) {
        (self.i, self.j)
    }
}

impl WallPair {
    fn key(&self) -> (u32, u32, Feature) {
        (self.rod, self.wall, self.feature)
    }
}

/// A wall as the list sees it: its features (in its frame) and, for a bounded wall, their
/// bounding-volume tree, leaves indexed as [`WallGeometry::features`].
pub trait ListedWall {
    /// The features.
    fn geometry(&self) -> &WallGeometry;
    /// The features' tree (`None`: a half-space, whose one face is tested against every rod).
    fn tree(&self) -> Option<&Bvh>;
}

/// The rods as the list sees them.
#[derive(Clone, Copy, Debug)]
pub struct RodsView<'a> {
    /// World axis segments.
    pub axes: &'a [RodAxis],
    /// Whether each rod can move (pairs of two immovable bodies are left out).
    pub movable: &'a [bool],
    /// Whether each rod is in the scene (removed rods keep their index).
    pub present: &'a [bool],
    /// Each rod's axis end points `[point(-h), point(h)]` (m), computed once a step with the
    /// axes (the rebuild test and the rods' proxies both read them).
    pub ends: &'a [[Vector; 2]],
}

/// The neighbour list (see the module doc).
#[derive(Clone, Default)]
pub struct NeighborList {
    skin: f64,
    rod_pairs: Vec<RodPair>,
    wall_pairs: Vec<WallPair>,
    previous_rod_pairs: Vec<RodPair>,
    previous_wall_pairs: Vec<WallPair>,
    built_ends: Vec<[Vector; 2]>,
    tree: Bvh,
    workspace: BvhWorkspace,
    candidates: Vec<(u32, u32)>,
    stale: bool,
    builds: u64,
}

impl std::fmt::Debug for NeighborList {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NeighborList")
            .field("skin", &self.skin)
            .field("rod_pairs", &self.rod_pairs.len())
            .field("wall_pairs", &self.wall_pairs.len())
            .field("builds", &self.builds)
            .finish()
    }
}

/// A feature tree for a bounded wall (`None` for a half-space).
pub fn feature_tree(geometry: &WallGeometry) -> Option<Bvh> {
    if !geometry.is_bounded() {
        return None;
    }
    let leaves: Vec<Aabb> = geometry
        .features()
        .map(|f| geometry.feature_bounds(f).expect("bounded feature"))
        .collect();
    Some(Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves))
}

/// Every pair `i < j` of `axes` whose axis segments are closer than `r_i + r_j + gap` (m),
/// sorted, in O(N log N) from a [`Bvh`] of the axis boxes: for start-up checks (overlaps of a
/// scene's rods) that must not compare all pairs.
pub fn rod_pairs_within(axes: &[RodAxis], gap: f64) -> Vec<(usize, usize)> {
    let leaves: Vec<Aabb> = axes
        .iter()
        .map(|a| segment_aabb(a, a.radius + 0.5 * gap))
        .collect();
    let tree = Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves);
    let mut workspace = BvhWorkspace::default();
    let mut pairs = Vec::new();
    tree.traverse_bvtt_single_tree::<false>(&mut workspace, &mut |a, b| {
        let (i, j) = (a.min(b) as usize, a.max(b) as usize);
        let (p, q) = (&axes[i], &axes[j]);
        let (s, t) = closest_axis_parameters(p, q);
        let reach = p.radius + q.radius + gap;
        if i != j && (p.point(s) - q.point(t)).length_squared() < reach * reach {
            pairs.push((i, j));
        }
    });
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

impl NeighborList {
    /// An empty list with skin `skin` (m), to be built at the first step.
    pub fn new(skin: f64) -> Self {
        NeighborList {
            skin,
            stale: true,
            ..Default::default()
        }
    }

    /// The skin (m).
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Sets the skin (m) and marks the list for a rebuild.
    pub fn set_skin(&mut self, skin: f64) {
        self.skin = skin;
        self.stale = true;
    }

    /// Puts the pair states of a snapshot (each list sorted, as [`NeighborList::rod_pairs`]
    /// and [`NeighborList::wall_pairs`] give them) into the list and marks it for a rebuild:
    /// the rebuild at the next step carries each state into its pair, as for any pair that
    /// stays in the list (a touching pair is always in the rebuilt list).
    pub fn restore_states(&mut self, rod_pairs: Vec<RodPair>, wall_pairs: Vec<WallPair>) {
        self.rod_pairs = rod_pairs;
        self.wall_pairs = wall_pairs;
        self.stale = true;
    }

    /// Marks the list for a rebuild at the next step (bodies were added or removed).
    pub fn invalidate(&mut self) {
        self.stale = true;
    }

    /// How many times the list has been built.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The rod pairs, sorted.
    pub fn rod_pairs(&self) -> &[RodPair] {
        &self.rod_pairs
    }

    /// The rod pairs, for the contact stage to update their states.
    pub fn rod_pairs_mut(&mut self) -> &mut [RodPair] {
        &mut self.rod_pairs
    }

    /// The rod-wall pairs, sorted.
    pub fn wall_pairs(&self) -> &[WallPair] {
        &self.wall_pairs
    }

    /// The rod-wall pairs, for the contact stage to update their states.
    pub fn wall_pairs_mut(&mut self) -> &mut [WallPair] {
        &mut self.wall_pairs
    }

    /// Calls `f` with every rod whose box at the last build (grown by its radius and half the
    /// skin) meets `aabb`.
    pub fn rods_in(&self, aabb: &Aabb, mut f: impl FnMut(usize)) {
        if self.tree.is_empty() {
            return;
        }
        for leaf in self.tree.intersect_aabb(aabb) {
            f(leaf as usize);
        }
    }

    /// Whether the displacement bound requires a rebuild now, given how far (m) the wall that
    /// moved most has moved since the last build.
    pub fn needs_rebuild(&self, rods: &RodsView, wall_moved: f64) -> bool {
        let Some(built) = self.built_ends(rods.ends.len()) else {
            return true;
        };
        let mut largest_sq = 0.0f64;
        for ((now, built), present) in rods.ends.iter().zip(built).zip(rods.present) {
            if *present {
                largest_sq = largest_sq.max(end_displacement_sq(now, built));
            }
        }
        self.needs_rebuild_after(largest_sq, wall_moved)
    }

    /// The rods' axis end points at the last build, if the list is built and for `rods` rods
    /// (else it must be rebuilt whatever the rods did).
    pub fn built_ends(&self, rods: usize) -> Option<&[[Vector; 2]]> {
        (!self.stale && self.built_ends.len() == rods).then_some(self.built_ends.as_slice())
    }

    /// The rebuild condition of the module doc, given the largest squared displacement of a
    /// present rod's axis end since the last build (`largest_sq`, m², see
    /// [`end_displacement_sq`]) and how far the wall that moved most has moved (m); the list
    /// must also be built ([`NeighborList::built_ends`]).
    pub fn needs_rebuild_after(&self, largest_sq: f64, wall_moved: f64) -> bool {
        let half = 0.5 * self.skin;
        if largest_sq > half * half {
            return true;
        }
        wall_moved > 0.0 && largest_sq.sqrt() + wall_moved > self.skin
    }

    /// Rebuilds the list, keeping the states of pairs that stay in it; `poses` are the walls'
    /// poses.
    pub fn rebuild<W: ListedWall>(&mut self, rods: &RodsView, walls: &[W], poses: &[Pose]) {
        self.begin();
        self.rod_candidates_from_tree(rods);
        self.filter_rod_candidates(rods);
        self.build_wall_pairs(rods, walls, poses);
        self.finish(rods);
    }

    /// Rebuilds the list from given candidates (rod pairs `(i, j)`, `i < j`, and rod-wall
    /// pairs `(rod, wall)`), as the narrow-phase path does each step, with the same exact
    /// filters and the states carried over.
    pub fn rebuild_from<W: ListedWall>(
        &mut self,
        rods: &RodsView,
        walls: &[W],
        poses: &[Pose],
        rod_candidates: &[(u32, u32)],
        wall_candidates: &[(u32, u32)],
    ) {
        self.begin();
        self.candidates.clear();
        self.candidates.extend_from_slice(rod_candidates);
        self.candidates.sort_unstable();
        self.candidates.dedup();
        self.filter_rod_candidates(rods);
        for &(rod, w) in wall_candidates {
            let i = rod as usize;
            if rods.present[i] && rods.movable[i] {
                self.add_wall_features(rods, i, w, &walls[w as usize], &poses[w as usize]);
            }
        }
        self.wall_pairs.sort_unstable_by_key(WallPair::key);
        self.wall_pairs.dedup_by_key(|p| p.key());
        self.finish(rods);
    }

    fn begin(&mut self) {
        std::mem::swap(&mut self.rod_pairs, &mut self.previous_rod_pairs);
        std::mem::swap(&mut self.wall_pairs, &mut self.previous_wall_pairs);
        self.rod_pairs.clear();
        self.wall_pairs.clear();
    }

    fn finish(&mut self, rods: &RodsView) {
        carry_states(
            &self.previous_rod_pairs,
            &mut self.rod_pairs,
            RodPair::key,
            |p| &mut p.state,
        );
        carry_states(
            &self.previous_wall_pairs,
            &mut self.wall_pairs,
            WallPair::key,
            |p| &mut p.state,
        );
        self.built_ends.clear();
        self.built_ends.extend_from_slice(rods.ends);
        self.stale = false;
        self.builds += 1;
    }

    fn rod_candidates_from_tree(&mut self, rods: &RodsView) {
        let half = 0.5 * self.skin;
        for (i, axis) in rods.axes.iter().enumerate() {
            if rods.present[i] {
                let aabb = segment_aabb(axis, axis.radius + half);
                if self
                    .tree
                    .update_partially_if_present(aabb, i as u32, 0.0)
                    .is_none()
                {
                    self.tree.insert(aabb, i as u32);
                }
            } else if self.tree.leaf_node(i as u32).is_some() {
                self.tree.remove(i as u32);
            }
        }
        self.tree
            .rebuild(&mut self.workspace, BvhBuildStrategy::Binned);
        self.candidates.clear();
        let candidates = &mut self.candidates;
        self.tree
            .traverse_bvtt_single_tree::<false>(&mut self.workspace, &mut |a, b| {
                candidates.push((a.min(b), a.max(b)))
            });
        self.candidates.sort_unstable();
        self.candidates.dedup();
    }

    /// Keeps the candidate rod pairs whose axes are closer than `r1 + r2 + skin`.
    fn filter_rod_candidates(&mut self, rods: &RodsView) {
        for &(i, j) in &self.candidates {
            let (iu, ju) = (i as usize, j as usize);
            if !(rods.present[iu] && rods.present[ju]) || !(rods.movable[iu] || rods.movable[ju]) {
                continue;
            }
            let (a, b) = (&rods.axes[iu], &rods.axes[ju]);
            let (s, t) = closest_axis_parameters(a, b);
            let reach = a.radius + b.radius + self.skin;
            if (a.point(s) - b.point(t)).length_squared() < reach * reach {
                self.rod_pairs.push(RodPair {
                    i,
                    j,
                    apart_while: 0.0,
                    state: ContactState::default(),
                });
            }
        }
    }

    fn build_wall_pairs<W: ListedWall>(&mut self, rods: &RodsView, walls: &[W], poses: &[Pose]) {
        for i in 0..rods.axes.len() {
            if !(rods.present[i] && rods.movable[i]) {
                continue;
            }
            for (w, (wall, pose)) in walls.iter().zip(poses).enumerate() {
                self.add_wall_features(rods, i, w as u32, wall, pose);
            }
        }
        self.wall_pairs.sort_unstable_by_key(WallPair::key);
    }

    /// Lists the features of one wall that rod `i` grown by the skin touches.
    fn add_wall_features<W: ListedWall>(
        &mut self,
        rods: &RodsView,
        i: usize,
        w: u32,
        wall: &W,
        pose: &Pose,
    ) {
        let local = to_local(&rods.axes[i], pose, self.skin);
        let geometry = wall.geometry();
        let pairs = &mut self.wall_pairs;
        let pair = |feature: Feature| WallPair {
            rod: i as u32,
            wall: w,
            feature,
            inside_while: 0.0,
            state: ContactState::default(),
        };
        match wall.tree() {
            // Every feature whose box the rod's box grown by r + s meets: the feature's own
            // contact test at radius r + s is no bound for a bounded feature, whose region a
            // rod enters by moving along the surface, not towards it (a rod sliding across the
            // side of a face into its neighbour's prism, or past a cuboid's edge).
            Some(tree) => {
                let aabb = segment_aabb(&local, local.radius);
                pairs.extend(
                    tree.intersect_aabb(&aabb)
                        .map(|leaf| pair(geometry.feature(leaf))),
                );
            }
            None => pairs.extend(
                geometry
                    .features()
                    .filter(|&f| geometry.contact(f, &local, 0.0).is_some())
                    .map(pair),
            ),
        }
    }
}

/// A rod's axis in a wall's frame, with its radius grown by `grow` (m).
pub fn to_local(axis: &RodAxis, pose: &Pose, grow: f64) -> RodAxis {
    let inv = pose.inverse();
    RodAxis {
        center: inv.transform_point(axis.center),
        axis: inv.rotation * axis.axis,
        half_length: axis.half_length,
        radius: axis.radius + grow,
    }
}

/// The box around a segment grown by `grow` (m).
fn segment_aabb(axis: &RodAxis, grow: f64) -> Aabb {
    let (a, b) = (axis.point(-axis.half_length), axis.point(axis.half_length));
    Aabb::new(
        a.min(b) - Vector::splat(grow),
        a.max(b) + Vector::splat(grow),
    )
}

/// Copies the state of every pair of `old` (sorted by `key`) into the pair of `new` (sorted)
/// with the same key.
fn carry_states<P, K: Ord>(
    old: &[P],
    new: &mut [P],
    key: impl Fn(&P) -> K,
    state: impl Fn(&mut P) -> &mut ContactState,
) where
    P: Copy,
{
    let mut k = 0;
    for pair in new.iter_mut() {
        let target = key(pair);
        while k < old.len() && key(&old[k]) < target {
            k += 1;
        }
        if k < old.len() && key(&old[k]) == target {
            let mut previous = old[k];
            *state(pair) = *state(&mut previous);
        }
    }
}

/// The larger squared displacement (m²) of a rod's two axis end points, `now` against
/// `built`: a bound on every point of the axis (see the module doc).
#[inline]
pub fn end_displacement_sq(now: &[Vector; 2], built: &[Vector; 2]) -> f64 {
    let (first, second) = (
        (now[0] - built[0]).length_squared(),
        (now[1] - built[1]).length_squared(),
    );
    // a plain comparison, not `f64::max`: its NaN rule is a chain of four instructions on
    // the per-rod pass's critical path (a NaN end is caught by the run's guards)
    if second > first {
        second
    } else {
        first
    }
}
