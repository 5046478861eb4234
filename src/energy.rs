//! The energy account of a DEM run: [`EnergyLedger`], kept by [`crate::DemPipeline`] at every
//! [`crate::DemPipeline::apply_forces`], and [`EnergyBalance`], the terms at one instant
//! ([`crate::DemPipeline::energy`], [`crate::RodWorld::energy`]).
//!
//! # The terms
//! Kinetic (translational and rotational), gravitational, elastic in the springs (normal,
//! tangential, rolling), and the energy taken since the start by the normal dashpots, by
//! friction with the tangential dashpot, and by rolling resistance; the work of moving walls
//! on the rods, and the energy of rods inserted and removed. Their
//! [sum](EnergyBalance::total) is constant.
//!
//! # The discrete balance it closes
//! Rapier's step is symplectic Euler, a leapfrog: the forces `F_n` are computed at the
//! positions `x_n`, then `v_(n+1/2) = v_(n-1/2) + Δt F_n/m` and `x_(n+1) = x_n + Δt v_(n+1/2)`.
//! The velocities live half a step off the positions, so `½ m v²` of either half step
//! differs from the energy at `x_n` by `½ Δt F·v`, first order in Δt. The ledger uses
//! instead the leapfrog's kinetic energy at the positions' time,
//!
//! `K_n = ½ m v_(n-1/2)·v_(n+1/2)` (rotation: `½ ω_(n-1/2)·I ω_(n+1/2)`),
//!
//! for which the update gives exactly `K_(n+1) - K_n = ½ (F_n + F_(n+1))·(x_(n+1) - x_n)`:
//! the trapezoidal work of the forces along the step actually taken. A linear spring's
//! energy `½ k x_n²` then balances `K_n` to round-off; a Hertz spring to `O(Δx³)` a step.
//! Summed over the steps, each force sample `F_n` contributes `Δt F_n·v̄_n`, with `v̄_n` the
//! mean of the two half-step velocities around it, half of it to each step beside it: the
//! energies the laws report as rates (the dashpots' and friction's power, evaluated at the
//! velocities extrapolated to the positions' time, which equal `v̄_n` to `O(Δt²)`) are
//! integrated by the trapezoidal rule over the samples,
//!
//! `D_n = Δt (P_0 + P_1 + … + P_(n-1)) + ½ Δt P_n`,
//!
//! which is what the balance at `x_n` needs (the sample `n` is half spent by then). With the
//! gravitational energy at `x_n` and the springs' energies at `x_n` (as the contact law
//! computed them), every term describes the same instant, and the sum is constant up to
//! `O(Δt²)` (shown converging in `tests/energy.rs`). A sample of the balance describes the
//! positions of the last `apply_forces`: one step before rapier's clock after its step.
//!
//! # Friction and rolling: work less what the springs hold
//! The normal channel is integrated from the dashpots' power
//! ([`crate::contact::ContactForces::normal_dissipation`]): the normal spring's energy is a
//! function of the overlap, so the balance checks that the law's elastic force is the
//! gradient of the energy it reports. The tangential and rolling channels are integrated from
//! the work their force and torque take from the bodies
//! ([`crate::contact::ContactForces::tangential_power`], `rolling_power`), and what they
//! dissipate is that work less what their springs hold now: `friction = W_t - ½|F_s|²/k_t`.
//! The springs keep their history as a force (LIGGGHTS, LAMMPS), and their stiffness follows
//! the normal contact's, which changes by orders of magnitude while a rod rocks on its line
//! contact; at a fixed force `½|F_s|²/k_t` then changes without any work being done. A
//! per-step dissipation `-F_t·v - Δ(½|F_s|²/k_t)/Δt` (the law's `tangential_dissipation`)
//! books that change as negative dissipation: over the brass chute with Mindlin springs it
//! sums to an energy *created* of 0.05 J against 0.06 J of gravitational work, while the work
//! form closes the balance to 2e-5 of it. With Coulomb friction (no spring) both forms are
//! the same.
//!
//! What the ledger does not see: forces an app adds after `apply_forces`, and rapier's own
//! contacts between rods and the app's ordinary colliders (their work shows as a drift of
//! the sum). Rods inserted or removed bring or take their energy: the ledger counts it as
//! [`EnergyBalance::inserted`] and [`EnergyBalance::removed`].

use crate::contact::{ContactForces, Kinematics};
use rapier3d_f64::dynamics::RigidBody;
use rapier3d_f64::math::Vector;

/// The energy terms of a DEM world at one instant (J). Stored and dissipated energies are
/// positive; the gravitational energy is `-m g·x` summed over the free rods (zero at the
/// origin). Dissipated energies and the work of walls are totals since the first step.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyBalance {
    /// The time the terms describe (s), counted from the first `apply_forces`: the
    /// positions of the last one.
    pub time: f64,
    /// Translational kinetic energy of the free rods, `½ m v_(n-1/2)·v_(n+1/2)` (J).
    pub translational: f64,
    /// Rotational kinetic energy of the free rods, `½ ω_(n-1/2)·I ω_(n+1/2)` (J).
    pub rotational: f64,
    /// Gravitational energy of the free rods, `-m g·x` (J).
    pub gravitational: f64,
    /// Energy in the normal springs of the contacts (J).
    pub normal_elastic: f64,
    /// Energy in the tangential (Mindlin) springs (J).
    pub tangential_elastic: f64,
    /// Energy in the rolling springs (J).
    pub rolling_elastic: f64,
    /// Energy taken by the normal dashpots since the start (J).
    pub normal_damping: f64,
    /// Energy taken by friction and the tangential dashpots since the start: the tangential
    /// forces' work on the bodies less what the tangential springs hold now (J).
    pub friction: f64,
    /// Energy taken by rolling resistance since the start: the rolling torques' work less
    /// what the rolling springs hold now (J).
    pub rolling_resistance: f64,
    /// Work done on the rods by moving (kinematic) walls since the start (J).
    pub wall_work: f64,
    /// Energy (kinetic and gravitational) the rods had when they were inserted (J).
    pub inserted: f64,
    /// Energy the rods had when they were removed (J).
    pub removed: f64,
}

impl EnergyBalance {
    /// Kinetic energy, translational and rotational (J).
    pub fn kinetic(&self) -> f64 {
        self.translational + self.rotational
    }

    /// Energy stored in the contacts' springs (J).
    pub fn elastic(&self) -> f64 {
        self.normal_elastic + self.tangential_elastic + self.rolling_elastic
    }

    /// Energy dissipated since the start (J).
    pub fn dissipated(&self) -> f64 {
        self.normal_damping + self.friction + self.rolling_resistance
    }

    /// The balance: mechanical energy, stored, dissipated and removed, less what walls and
    /// insertions brought (J). Constant over a run; the rods inserted at the start make it
    /// start near zero (at the elastic energy of the contacts they were inserted in).
    pub fn total(&self) -> f64 {
        self.kinetic() + self.gravitational + self.elastic() + self.dissipated() + self.removed
            - self.inserted
            - self.wall_work
    }

    /// Every term with its name (the columns of `energy.csv`), `total` excluded.
    pub fn terms(&self) -> [(&'static str, f64); 12] {
        [
            ("translational", self.translational),
            ("rotational", self.rotational),
            ("gravitational", self.gravitational),
            ("normal_elastic", self.normal_elastic),
            ("tangential_elastic", self.tangential_elastic),
            ("rolling_elastic", self.rolling_elastic),
            ("normal_damping", self.normal_damping),
            ("friction", self.friction),
            ("rolling_resistance", self.rolling_resistance),
            ("wall_work", self.wall_work),
            ("inserted", self.inserted),
            ("removed", self.removed),
        ]
    }
}

/// Power of each channel at one step (W): the normal dashpots', the tangential forces' and
/// rolling torques' work on the bodies, and the walls' work on the rods.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Rates {
    normal: f64,
    tangential: f64,
    rolling: f64,
    walls: f64,
}

impl Rates {
    fn add_scaled(&mut self, other: &Rates, factor: f64) {
        self.normal += other.normal * factor;
        self.tangential += other.tangential * factor;
        self.rolling += other.rolling * factor;
        self.walls += other.walls * factor;
    }
}

/// What one step's contacts add up to, summed contact by contact as the contact stage makes
/// them (in the order of [`DemPipeline::contacts`](crate::pipeline::DemPipeline::contacts)):
/// the power of each channel, for the ledger, and, when the records are not kept, the energy
/// stored in the contacts' springs, for the balance. Summed as the forces are made, so that
/// neither needs a pass over the records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ContactSums {
    rates: Rates,
    /// Σ of the normal springs' energy, `elastic - tangential - rolling` (J).
    pub normal_elastic: f64,
    /// Σ of the tangential springs' energy (J).
    pub tangential_elastic: f64,
    /// Σ of the rolling springs' energy (J).
    pub rolling_elastic: f64,
    /// Σ of the contacts' whole stored energy, `elastic_energy` (J).
    pub elastic: f64,
    /// Whether the stored energies were summed (the step kept no records).
    pub stored: bool,
}

impl Default for ContactSums {
    /// Nothing summed. `elastic` starts at -0, as `Iterator::sum` does, so that no contacts
    /// give the same bits as the sum over no records.
    fn default() -> Self {
        ContactSums {
            rates: Rates::default(),
            normal_elastic: 0.0,
            tangential_elastic: 0.0,
            rolling_elastic: 0.0,
            elastic: -0.0,
            stored: false,
        }
    }
}

impl ContactSums {
    /// Nothing summed yet, for a step that sums the stored energies if `stored`.
    pub(crate) fn new(stored: bool) -> Self {
        ContactSums {
            stored,
            ..ContactSums::default()
        }
    }

    /// Adds one contact's powers; `wall` is the kinematics of the wall it touches, if any (a
    /// moving wall works on the rods: they gain `F·v - τ₂·ω` of it, since the contact's power
    /// on both bodies is what the law dissipates and stores, from relative motion).
    pub(crate) fn add_rates(&mut self, f: &ContactForces, wall: Option<&Kinematics>) {
        self.rates.normal += f.normal_dissipation;
        self.rates.tangential += f.tangential_power;
        self.rates.rolling += f.rolling_power;
        if let Some(wall) = wall.filter(|w| moves(w)) {
            self.rates.walls += f.force.dot(wall.linvel) - f.torque2.dot(wall.angvel);
        }
    }

    /// Adds one contact's stored energies (by the stage only when the contacts' records,
    /// which hold them, are not kept; else over the records when the balance is taken).
    pub(crate) fn add_stored(&mut self, f: &ContactForces) {
        self.tangential_elastic += f.tangential_energy;
        self.rolling_elastic += f.rolling_energy;
        self.normal_elastic += f.elastic_energy - f.tangential_energy - f.rolling_energy;
        self.elastic += f.elastic_energy;
    }
}

/// Energy of rods that came or went: kinetic, and `Σ m x` for their gravitational energy
/// `-g·Σ m x` in whatever gravity the balance is taken.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Exchange {
    kinetic: f64,
    mass_moment: Vector,
}

impl Exchange {
    fn energy(&self, gravity: Vector) -> f64 {
        self.kinetic - gravity.dot(self.mass_moment)
    }
}

/// The dissipated energies and the work of walls, integrated over the steps (see the
/// [module](self) documentation), and the energy of rods inserted and removed. Updated by
/// each `apply_forces` from its contacts' powers, summed as the forces are made (records or
/// none), without allocating.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnergyLedger {
    steps: u64,
    /// Time of the last step's positions (s).
    time: f64,
    /// The last step (s).
    dt: f64,
    /// The powers at the last step (W).
    rates: Rates,
    /// `Δt Σ P_k` over the steps before the last (J).
    settled: Rates,
    inserted: Exchange,
    removed: Exchange,
}

/// An [`EnergyLedger`]'s numbers, for world snapshots: steps, then the time and step (s),
/// the powers at the last step and the integrated energies (normal, tangential, rolling,
/// walls; W and J), and the rods brought in and taken out (kinetic energy (J), mass moment
/// (kg m)).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LedgerSnapshot {
    /// Steps recorded.
    pub steps: u64,
    /// Time of the last step's positions (s).
    pub time: f64,
    /// The last step (s).
    pub dt: f64,
    /// Powers at the last step (W).
    pub rates: [f64; 4],
    /// Integrated over the steps before the last (J).
    pub settled: [f64; 4],
    /// Rods brought in: kinetic energy, mass moment x, y, z.
    pub inserted: [f64; 4],
    /// Rods taken out: the same.
    pub removed: [f64; 4],
}

impl Rates {
    fn to_array(self) -> [f64; 4] {
        [self.normal, self.tangential, self.rolling, self.walls]
    }

    fn from_array([normal, tangential, rolling, walls]: [f64; 4]) -> Self {
        Rates {
            normal,
            tangential,
            rolling,
            walls,
        }
    }
}

impl Exchange {
    fn to_array(self) -> [f64; 4] {
        let m = self.mass_moment;
        [self.kinetic, m.x, m.y, m.z]
    }

    fn from_array([kinetic, x, y, z]: [f64; 4]) -> Self {
        Exchange {
            kinetic,
            mass_moment: Vector::new(x, y, z),
        }
    }
}

impl EnergyLedger {
    /// Its numbers, for a snapshot.
    pub fn snapshot(&self) -> LedgerSnapshot {
        LedgerSnapshot {
            steps: self.steps,
            time: self.time,
            dt: self.dt,
            rates: self.rates.to_array(),
            settled: self.settled.to_array(),
            inserted: self.inserted.to_array(),
            removed: self.removed.to_array(),
        }
    }

    /// The ledger of a snapshot.
    pub fn from_snapshot(s: &LedgerSnapshot) -> Self {
        EnergyLedger {
            steps: s.steps,
            time: s.time,
            dt: s.dt,
            rates: Rates::from_array(s.rates),
            settled: Rates::from_array(s.settled),
            inserted: Exchange::from_array(s.inserted),
            removed: Exchange::from_array(s.removed),
        }
    }

    /// Steps recorded.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The time of the last step's positions (s), counted from the first step.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The last step (s); 0 before the first.
    pub fn time_step(&self) -> f64 {
        self.dt
    }

    /// Takes in one step's contacts, summed (computed at the positions of time [`Self::time`]
    /// after the call), and step `dt` (s).
    pub(crate) fn record_step(&mut self, sums: &ContactSums, dt: f64) {
        if self.steps > 0 {
            let (rates, last) = (self.rates, self.dt);
            self.settled.add_scaled(&rates, last);
            self.time += last;
        }
        self.rates = sums.rates;
        self.dt = dt;
        self.steps += 1;
    }

    /// Counts a rod's kinetic energy `kinetic` (J) and mass moment `m x` (kg m) as
    /// brought in.
    pub(crate) fn insert(&mut self, kinetic: f64, mass_moment: Vector) {
        self.inserted.kinetic += kinetic;
        self.inserted.mass_moment += mass_moment;
    }

    /// Counts a rod's energy as taken out.
    pub(crate) fn remove(&mut self, kinetic: f64, mass_moment: Vector) {
        self.removed.kinetic += kinetic;
        self.removed.mass_moment += mass_moment;
    }

    /// Fills the ledger's terms of `balance`, whose springs' energies are already in: the
    /// integrated dissipation and wall work, and the energy of rods inserted and removed in
    /// `gravity` (m/s²).
    pub(crate) fn fill(&self, balance: &mut EnergyBalance, gravity: Vector) {
        let mut spent = self.settled;
        spent.add_scaled(&self.rates, 0.5 * self.dt);
        balance.time = self.time;
        balance.normal_damping = spent.normal;
        balance.friction = spent.tangential - balance.tangential_elastic;
        balance.rolling_resistance = spent.rolling - balance.rolling_elastic;
        balance.wall_work = spent.walls;
        balance.inserted = self.inserted.energy(gravity);
        balance.removed = self.removed.energy(gravity);
    }
}

/// Whether a wall moves (a kinematic wall; a wall is never a free body).
fn moves(wall: &Kinematics) -> bool {
    wall.inv_mass == 0.0 && (wall.linvel != Vector::ZERO || wall.angvel != Vector::ZERO)
}

/// The kinetic energy (J) and mass moment `m x_n` (kg m) of a free rod at the positions'
/// time of the last step: `previous` are its velocities before that step (`v_(n-1/2)`), the
/// body's are after (`v_(n+1/2)`), its centre went `Δt v_(n+1/2)` past `x_n`. Before the first
/// step (`dt` = 0, `previous` the body's own) this is `½ m v²` at the body's position.
pub(crate) fn rod_energy(
    body: &RigidBody,
    previous: (Vector, Vector),
    dt: f64,
) -> (f64, f64, Vector) {
    let (v, w) = (body.linvel(), body.angvel());
    let mass = body.mass();
    let translational = 0.5 * mass * previous.0.dot(v);
    let inv = body.mass_properties().effective_world_inv_inertia;
    let rotational = if inv.is_zero() {
        0.0
    } else {
        0.5 * previous.1.dot(inv.inverse_unchecked() * w)
    };
    let position = body.center_of_mass() - v * dt;
    (translational, rotational, position * mass)
}
