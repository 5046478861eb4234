//! `impacts.csv`: every contact of a run from the library's [`ImpactLog`], one row each,
//! never sampled (see [`crate::impacts`]).
//!
//! Columns: `rod` (index of the rod), `other` (`rod<i>` or `wall<i>`, a wall's faces, edges
//! and vertices as one), `start_s` and `end_s` (the positions' time of the first and last
//! step in contact), `steps` (steps in contact), `duration_s` (the sum of those steps),
//! `patterns` (the contact patterns seen, joined by `+`), `impact_speed_m_s` (approach
//! speed of the contact points at the first step), `rebound_speed_m_s` (separation speed
//! at the last step), `peak_normal_force_N`, `peak_time_s`, `peak_overlap_m`, `ended`
//! (1, or 0 for a contact still open when the run ended). Rows are sorted by start time,
//! then rod, then the other body.

use std::path::Path;

use super::text::{push_integer, push_number, push_numbers};
use super::{write_atomic, OutputError};
use crate::impacts::{Impact, ImpactLog};

/// The header line of `impacts.csv` (with its newline).
pub const IMPACT_HEADER: &str = "rod,other,start_s,end_s,steps,duration_s,patterns,\
impact_speed_m_s,rebound_speed_m_s,peak_normal_force_N,peak_time_s,peak_overlap_m,ended\n";

/// The header line of `impacts.csv` (with its newline).
pub fn impact_header() -> &'static str {
    IMPACT_HEADER
}

/// Appends one row (with its newline) for `impact`. Allocates nothing beyond `out`'s growth.
pub fn push_impact_row(out: &mut String, impact: &Impact) {
    push_integer(out, impact.rod);
    out.push(',');
    push_integer(out, impact.other);
    out.push(',');
    push_numbers(out, &[impact.start, impact.end], ',');
    out.push(',');
    push_integer(out, impact.steps);
    out.push(',');
    push_number(out, impact.duration);
    out.push(',');
    push_integer(out, impact.patterns);
    out.push(',');
    let numbers = [
        impact.impact_speed,
        impact.rebound_speed,
        impact.peak_normal_force,
        impact.peak_time,
        impact.peak_overlap,
    ];
    push_numbers(out, &numbers, ',');
    out.push(',');
    out.push(if impact.ended { '1' } else { '0' });
    out.push('\n');
}

/// The whole table of `impacts` (header and rows).
pub fn impact_table(impacts: &[Impact]) -> String {
    let mut out = String::with_capacity(IMPACT_HEADER.len() + 160 * impacts.len());
    out.push_str(IMPACT_HEADER);
    for impact in impacts {
        push_impact_row(&mut out, impact);
    }
    out
}

/// Writes `path` (atomically) with every contact of `log`, open ones included.
pub fn write_impacts_csv(path: &Path, log: ImpactLog) -> Result<(), OutputError> {
    let table = impact_table(&log.into_impacts());
    write_atomic(path, |w| w.write_all(table.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::TangentialModel;
    use crate::prelude::*;

    const G: f64 = 9.81;
    const R: f64 = 1.98e-3;

    /// The table's rows as maps from column name to text.
    fn rows(csv: &str) -> Vec<std::collections::HashMap<String, String>> {
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        lines
            .map(|l| {
                let fields: Vec<&str> = l.split(',').collect();
                assert_eq!(fields.len(), header.len(), "{l}");
                header
                    .iter()
                    .zip(fields)
                    .map(|(h, f)| (h.to_string(), f.to_string()))
                    .collect()
            })
            .collect()
    }

    fn number(row: &std::collections::HashMap<String, String>, name: &str) -> f64 {
        row[name].parse().unwrap()
    }

    /// A brass ball dropped from 10 mm (its bottom) on an ABS floor, elastic, frictionless
    /// (Coulomb), and a brass rod lying on the floor 50 mm away; logged for 60 ms.
    fn logged_table() -> (String, f64, f64) {
        let mut materials = MaterialSet::paper();
        let pair = PairProperties {
            tangential: TangentialModel::Coulomb,
            ..PairProperties::new(0.0, 1.0)
        };
        materials.set_default_pair(pair).unwrap();
        let (brass, abs) = (materials.id("brass").unwrap(), materials.id("abs").unwrap());
        let mut world = RodWorld::new(materials);
        world.set_gravity(Vector::new(0.0, 0.0, -G)).unwrap();
        world
            .insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
            .unwrap();
        let height = 0.01;
        let ball = RodBuilder::new(R, 0.0, brass).translation(Vector::new(0.0, 0.0, R + height));
        let ball = world.insert_rod(ball).unwrap();
        let lying = RodBuilder::new(R, 0.117, brass)
            .axis(Vector::X)
            .translation(Vector::new(0.0, 0.05, R));
        world.insert_rod(lying).unwrap();
        world.use_auto_time_step().unwrap();
        let mass = world.rod_body(ball).mass();
        let mut log = ImpactLog::new();
        while world.time() < 0.06 {
            world.step();
            log.record(world.contact_time(), world.time_step(), world.contacts());
        }
        (impact_table(&log.into_impacts()), mass, height)
    }

    #[test]
    fn a_bounce_row_holds_free_fall_and_hertz() {
        let (csv, m, h) = logged_table();
        let rows = rows(&csv);
        let bounce = rows
            .iter()
            .find(|r| r["rod"] == "0")
            .expect("no bounce logged");
        // elastic, the lying rod may lift off at the top of its first oscillations: its
        // last contact is the one that lasts
        let lying = rows
            .iter()
            .rfind(|r| r["rod"] == "1")
            .expect("no resting rod");
        assert_eq!(bounce["other"], "wall0");
        assert_eq!(bounce["patterns"], "cap_wall");
        assert_eq!(bounce["ended"], "1");
        // free fall: v = sqrt(2 g h) at t = sqrt(2 h / g)
        let v = (2.0 * G * h).sqrt();
        assert!(
            (number(bounce, "impact_speed_m_s") / v - 1.0).abs() < 1e-3,
            "{bounce:?}"
        );
        assert!((number(bounce, "start_s") / (2.0 * h / G).sqrt() - 1.0).abs() < 1e-3);
        assert!(
            (number(bounce, "rebound_speed_m_s") / v - 1.0).abs() < 0.01,
            "{bounce:?}"
        );
        // Hertz (Johnson 1985, §11.1): sphere on a flat, k = 4/3 E* sqrt(R), brass on ABS
        let e_star = 1.0 / ((1.0 - 0.35f64.powi(2)) / 103e9 + (1.0 - 0.35f64.powi(2)) / 2.65e9);
        let k = 4.0 / 3.0 * e_star * R.sqrt();
        let overlap = (1.25 * m * v * v / k).powf(0.4);
        let force = k * overlap.powf(1.5);
        let time = 2.9432 * overlap / v;
        let ratio = |name: &str, expected: f64| number(bounce, name) / expected - 1.0;
        assert!(
            ratio("peak_overlap_m", overlap).abs() < 0.01,
            "{bounce:?}, {overlap} m"
        );
        assert!(
            ratio("peak_normal_force_N", force).abs() < 0.02,
            "{bounce:?}, {force} N"
        );
        assert!(
            ratio("duration_s", time).abs() < 0.05,
            "{bounce:?}, {time} s"
        );
        let span = number(bounce, "end_s") - number(bounce, "start_s");
        assert!(
            span < number(bounce, "duration_s") && span > 0.9 * time,
            "{bounce:?}"
        );
        // the rod lying on the floor: in contact along its length at the end, still open
        assert_eq!(lying["patterns"], "cylinder_wall");
        assert_eq!(lying["ended"], "0");
        assert!(number(lying, "end_s") > 0.059, "{lying:?}");
    }

    #[test]
    fn the_header_names_every_column() {
        let impact = Impact {
            rod: 3,
            other: crate::impacts::Partner::Rod(7),
            start: 0.1,
            end: 0.2,
            steps: 5,
            duration: 0.1,
            patterns: Default::default(),
            impact_speed: 1.5,
            rebound_speed: 0.5,
            peak_normal_force: 2.0,
            peak_time: 0.15,
            peak_overlap: 1e-6,
            ended: true,
        };
        let csv = impact_table(&[impact]);
        let rows = rows(&csv);
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0]["other"], "rod7");
        assert_eq!(rows[0]["peak_overlap_m"], "1e-6");
    }
}
