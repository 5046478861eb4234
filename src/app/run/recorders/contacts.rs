//! `contacts.csv`: every contact at every contact sample, under either contact model.

use super::super::recorder::{Frame, Recorder};
use super::super::{RunError, RunResult};
use super::{mark_of, mark_value};
use crate::app::output::{ContactSample, CsvStream, CONTACTS_HEADER};
use crate::pipeline::ContactOther;
use crate::world::{ContactModel, RodWorld};
use rapier3d_f64::geometry::ColliderHandle;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

const CSV: &str = "contacts.csv";

/// The contact table.
pub struct Contacts {
    every: u64,
    csv: Option<CsvStream>,
    /// Collider names under rapier's contacts (its pairs name colliders, not rods), and
    /// whether each is a rod's.
    names: HashMap<ColliderHandle, (String, bool)>,
}

impl Contacts {
    /// Samples every `every` steps.
    pub fn new(every: u64) -> Self {
        Contacts {
            every,
            csv: None,
            names: HashMap::new(),
        }
    }
}

/// `rodN` or `wallN`.
fn other_name(other: ContactOther) -> String {
    match other {
        ContactOther::Rod(j) => format!("rod{j}"),
        ContactOther::Wall(w, _) => format!("wall{w}"),
    }
}

fn collider_names(world: &RodWorld) -> HashMap<ColliderHandle, (String, bool)> {
    let mut names = HashMap::new();
    for (i, (r, _, _)) in world.dem.rods().enumerate() {
        names.insert(r.collider, (format!("rod{i}"), true));
    }
    for (i, (w, _)) in world.dem.walls().enumerate() {
        names.insert(w.collider, (format!("wall{i}"), false));
    }
    names
}

impl Recorder for Contacts {
    fn name(&self) -> &'static str {
        "contacts"
    }

    fn files(&self) -> Vec<PathBuf> {
        vec![CSV.into()]
    }

    fn interval(&self) -> u64 {
        self.every
    }

    /// As the trajectory: the contacts the run ends with are in the table.
    fn at_end(&self) -> bool {
        true
    }

    fn start(&mut self, dir: Option<&Path>, _frame: &Frame) -> Result<(), RunError> {
        if let Some(dir) = dir {
            self.csv = Some(CsvStream::create(&dir.join(CSV), &CONTACTS_HEADER)?);
        }
        Ok(())
    }

    fn resume(&mut self, dir: &Path, state: &serde_json::Value) -> Result<(), RunError> {
        let path = dir.join(CSV);
        self.csv = Some(CsvStream::reopen(&path, mark_of(state, "csv", &path)?)?);
        Ok(())
    }

    fn sample(&mut self, frame: &Frame) -> Result<(), RunError> {
        let Some(csv) = &mut self.csv else {
            return Ok(());
        };
        let (world, t) = (frame.world, frame.time);
        match world.contact_model() {
            ContactModel::Paper => {
                for c in world.contacts() {
                    csv.write_contact(&ContactSample {
                        time: t,
                        body1: format!("rod{}", c.rod1),
                        body2: other_name(c.other),
                        pattern: c.pattern().name().to_string(),
                        overlap: c.forces.overlap,
                        normal_force: c.forces.normal_force,
                        tangential_force: Some(c.forces.tangential_force.length()),
                        point: c.forces.point.to_array(),
                    })?;
                }
            }
            ContactModel::Rapier => {
                // rods poured since the last sample have no name yet
                if self.names.len() != world.dem.rod_count() + world.dem.walls().len() {
                    self.names = collider_names(world);
                }
                let name = |c: ColliderHandle| {
                    self.names
                        .get(&c)
                        .cloned()
                        .unwrap_or_else(|| ("other".to_string(), false))
                };
                let dt = world.time_step();
                for pair in world.physics.narrow_phase.contact_pairs() {
                    let colliders = &world.physics.colliders;
                    let (Some(c1), Some(c2)) =
                        (colliders.get(pair.collider1), colliders.get(pair.collider2))
                    else {
                        continue;
                    };
                    let ((name1, rod1), (name2, rod2)) =
                        (name(pair.collider1), name(pair.collider2));
                    // a rod first, as the DEM's rows have it
                    let rod_second = rod2 && !rod1;
                    let (body1, body2) = match rod_second {
                        false => (name1, name2),
                        true => (name2, name1),
                    };
                    for m in pair.manifolds() {
                        if m.points.is_empty() {
                            continue;
                        }
                        let impulse: f64 = m.points.iter().map(|p| p.data.impulse).sum();
                        let overlap = m.points.iter().map(|p| -p.dist).fold(f64::MIN, f64::max);
                        // on the first body's surface
                        let point = match rod_second {
                            false => c1.position().transform_point(m.points[0].local_p1),
                            true => c2.position().transform_point(m.points[0].local_p2),
                        };
                        csv.write_contact(&ContactSample {
                            time: t,
                            body1: body1.clone(),
                            body2: body2.clone(),
                            pattern: "rapier".to_string(),
                            overlap,
                            normal_force: impulse / dt,
                            // rapier's default friction (`FrictionModel::Simplified`) solves one
                            // constraint per manifold: no force at a point to report
                            tangential_force: None,
                            point: point.to_array(),
                        })?;
                    }
                }
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<serde_json::Value, RunError> {
        match &mut self.csv {
            Some(csv) => Ok(mark_value("csv", csv.flush()?)),
            None => Ok(serde_json::Value::Null),
        }
    }

    fn finish(&mut self, _frame: &Frame, _result: &mut RunResult) -> Result<(), RunError> {
        self.flush().map(drop)
    }
}
