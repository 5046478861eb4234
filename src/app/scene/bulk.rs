//! The bulk keys of a scene file: rods inserted at random (`insert`), poured during the run
//! (`pour`), read from a packing CSV (`packing.read`), sinks (`sinks`), measurements over
//! regions (`measure`), the final packing written out (`packing.write`) and a reduced Young's
//! modulus (`young_modulus_scale`). [`Scene::build`] reads them here: the rods go into the
//! world, the per-step actions into a [`BulkRun`].
//!
//! ```json
//! "young_modulus_scale": 1e-3,
//! "insert": [ { "region": { "box": { "min": [0, 0, 0], "max": [0.03, 0.03, 0.08] } },
//!               "count": 2000, "rods": { "radius": 1e-3, "length": 2e-3,
//!               "material": "glass" }, "seed": 1 } ],
//! "pour": [ { "region": { "box": { "min": [0, 0, 0.1], "max": [0.03, 0.03, 0.12] } },
//!             "rate": 5000, "end": 0.4, "rods": { "radius": 1e-3, "length": 2e-3,
//!             "material": "glass", "velocity": [0, 0, -0.5] }, "seed": 2 } ],
//! "packing": { "read": "settled.csv", "write": true },
//! "sinks": [ { "name": "outlet", "region": { "box": { "min": [-1, -1, -1],
//!              "max": [1, 1, -0.01] } }, "interval": 0.005 } ],
//! "measure": [ { "name": "core", "region": { "box": { "min": [0.005, 0.005, 0.005],
//!                "max": [0.025, 0.025, 0.02] } }, "interval": 0.01,
//!                "flow_direction": [1, 0, 0] } ]
//! ```
//!
//! **Order at build.** Walls, then the scene's `rods`, then the packing's rods, then each
//! insertion (clear of everything before it and of the walls), then the time step, judged
//! with the rods present and with the largest and smallest rods each pour can draw.
//!
//! **Reduced modulus.** `young_modulus_scale` multiplies the Young's modulus of every
//! material (a preset's too) before anything else is computed: the standard device of bulk
//! DEM, where the flow does not depend on the stiffness once overlaps are small. The contact
//! durations, and with them the automatic time step, grow as E^(-2/5) for the Hertz patterns
//! (cap contacts) and as E^(-1/2) for the line patterns (a linear spring ∝ E*). Overlaps grow
//! as E^(-2/3) (Hertz) and E^(-1) (line) under a given load: check that the result does not
//! move when the scale is halved or doubled.

use super::{num, Scene};
use crate::app::bulk::BulkRun;
use crate::app::insert::InsertError;
use crate::app::packing::{packing_builders, read_packing};
use crate::error::DemError;
use crate::material::MaterialSet;
use crate::pipeline::RodHandle;
use crate::world::RodWorld;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A packing to start from and whether to write the final one.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PackingSpec {
    /// A packing CSV ([`crate::app::packing`]) whose rods are added at build; a relative path
    /// is taken from the scene file's folder. Its rods may overlap by their contact overlaps
    /// (they come from a run): they are not checked against the start-up tolerance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub read: Option<String>,
    /// Write the rods present at the end as `packing.csv` (with velocities) in the run's
    /// folder; default false.
    #[serde(default)]
    pub write: bool,
}

/// The rods the bulk keys added at build, in order, each with its `fixed` flag.
pub(crate) struct BulkRods {
    pub handles: Vec<RodHandle>,
    pub fixed: Vec<bool>,
}

impl Scene {
    /// Whether the scene has rods from somewhere other than its `rods` list.
    pub(crate) fn has_bulk_rods(&self) -> bool {
        !self.insert.is_empty()
            || !self.pour.is_empty()
            || self.packing.as_ref().is_some_and(|p| p.read.is_some())
    }

    /// The checked modulus scale (1 when absent).
    pub(crate) fn modulus_scale(&self) -> Result<f64, DemError> {
        match self.young_modulus_scale {
            None => Ok(1.0),
            Some(s) if s > 0.0 && s.is_finite() => Ok(s),
            Some(s) => Err(DemError::invalid(
                "young_modulus_scale",
                num(s),
                "must be a positive factor on every material's Young's modulus",
            )),
        }
    }

    /// Adds the packing's and the insertions' rods to the world.
    pub(crate) fn insert_bulk_rods(&self, world: &mut RodWorld) -> Result<BulkRods, DemError> {
        let mut out = BulkRods {
            handles: Vec::new(),
            fixed: Vec::new(),
        };
        if let Some(path) = self.packing.as_ref().and_then(|p| p.read.as_ref()) {
            let rods = read_packing(Path::new(path)).map_err(|mut e| {
                e.path = None; // named by the field instead
                DemError::file(format!("packing.read = {path}"), e.to_string())
            })?;
            for b in packing_builders(&rods, world.dem.materials())? {
                out.handles.push(world.insert_rod(b)?);
                out.fixed.push(false);
            }
        }
        for (i, spec) in self.insert.iter().enumerate() {
            let what = format!("insert[{i}]");
            let insertion = spec.resolve(world.dem.materials(), &what)?;
            let fixed = insertion.rods.fixed;
            let handles = insertion
                .insert_into(world)
                .map_err(|e| insert_error(e, &what))?;
            out.fixed.extend(std::iter::repeat_n(fixed, handles.len()));
            out.handles.extend(handles);
        }
        Ok(out)
    }

    /// The per-step actions: pours (their rods declared to the world for the time step),
    /// sinks, measurements and the final packing.
    pub(crate) fn bulk_run(
        &self,
        materials: &MaterialSet,
        world: &mut RodWorld,
    ) -> Result<BulkRun, DemError> {
        let mut run = BulkRun::default();
        for (i, spec) in self.pour.iter().enumerate() {
            let what = format!("pour[{i}]");
            let pourer = spec.resolve(materials, &what)?;
            for (shape, material) in pourer.kinds() {
                world.expect_rods(shape, material)?;
            }
            run.add_pour(what, pourer);
        }
        let mut names = Vec::new();
        for (i, spec) in self.sinks.iter().enumerate() {
            let what = format!("sinks[{i}]");
            let name = output_name(spec.name.as_deref(), &what, "sink", i, &mut names)?;
            run.add_sink(name, spec.sink(&what)?);
        }
        for (i, spec) in self.measure.iter().enumerate() {
            let what = format!("measure[{i}]");
            let name = output_name(spec.name.as_deref(), &what, "measure", i, &mut names)?;
            run.add_recorder(name, spec.recorder(&what)?);
        }
        run.write_packing = self.packing.as_ref().is_some_and(|p| p.write);
        Ok(run)
    }
}

/// A sink's or measurement's name for its files: the given one, or `<kind><index>`;
/// letters, digits, `_` and `-` only, unique in the scene.
fn output_name(
    given: Option<&str>,
    what: &str,
    kind: &str,
    index: usize,
    taken: &mut Vec<String>,
) -> Result<String, DemError> {
    let name = match given {
        Some(n) => {
            let ok = !n.is_empty()
                && n.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if !ok {
                return Err(DemError::invalid(
                    format!("{what}.name"),
                    format!("{n:?}"),
                    "must be letters, digits, '_' or '-' (it names output files)",
                ));
            }
            n.to_string()
        }
        None => format!("{kind}{index}"),
    };
    let full = format!("{kind}_{name}");
    if taken.contains(&full) {
        return Err(DemError::invalid(
            format!("{what}.name"),
            format!("{name:?}"),
            "is already the name of another one",
        ));
    }
    taken.push(full);
    Ok(name)
}

/// An insertion's failure as a scene error naming the insertion.
fn insert_error(e: InsertError, what: &str) -> DemError {
    match e {
        InsertError::Invalid(e) => e,
        other => DemError::refused(what, other.to_string()),
    }
}
