//! The contact network as VTK polydata for ParaView: one line cell per contact record of
//! the last step, between the centres of two touching rods, or from a rod's centre to its
//! contact point on a wall.
//!
//! Cell data: `normal_force` (N), `overlap` (m), `pattern` (the index of the pattern that
//! carries most of the load, in the paper's order: 0 cylinder_wall, 1 cap_wall, 2 cap_cap,
//! 3 cap_cylinder, 4 parallel_cylinders, 5 inclined_cylinders), `wall` (1 for a wall
//! contact), `rod` and `other` (the rod's index; the other rod's or the wall's index). A rod
//! touching a wall at several places (a face and an edge of a box, two triangles of a mesh)
//! has one line per place.
//!
//! The contacts were computed at the positions before the last step, the rods' centres are
//! taken after it: the lines are off by one step's motion (`v Δt`, about a micrometre in the
//! chute), far below what a picture shows.

use std::path::Path;

use super::text::{push_integer, push_number, push_numbers};
use super::{write_atomic, OutputError};
use crate::pipeline::ContactOther;
use crate::world::RodWorld;

/// One contact of the network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetworkLine {
    /// The rod's centre (m).
    pub start: [f64; 3],
    /// The other rod's centre, or the contact point on the wall (m).
    pub end: [f64; 3],
    /// Normal force (N).
    pub normal_force: f64,
    /// Largest overlap (m).
    pub overlap: f64,
    /// Index of the pattern (see the module documentation).
    pub pattern: u8,
    /// The rod's index.
    pub rod: u32,
    /// The other body: a rod's index or a wall's.
    pub other: u32,
    /// Whether the other body is a wall.
    pub wall: bool,
}

/// The contact network of one frame; [`ContactNetwork::fill`] reuses its storage, so that
/// writing frame after frame allocates only while the network grows.
#[derive(Clone, Debug, Default)]
pub struct ContactNetwork {
    lines: Vec<NetworkLine>,
}

impl ContactNetwork {
    /// An empty network.
    pub fn new() -> Self {
        Self::default()
    }

    /// The network of `world`'s last step (its contact records).
    pub fn of(world: &RodWorld) -> Self {
        let mut network = Self::new();
        network.fill(world);
        network
    }

    /// The lines.
    pub fn lines(&self) -> &[NetworkLine] {
        &self.lines
    }

    /// Replaces the lines with those of `world`'s last step.
    pub fn fill(&mut self, world: &RodWorld) {
        self.lines.clear();
        let bodies = &world.physics.bodies;
        for c in world.contacts() {
            let Some(rod) = bodies.get(c.body1) else {
                continue;
            };
            let (end, other, wall) = match c.other {
                ContactOther::Rod(j) => {
                    let Some(other) = c.body2.and_then(|b| bodies.get(b)) else {
                        continue;
                    };
                    (other.translation(), j, false)
                }
                ContactOther::Wall(j, _) => (c.forces.point, j, true),
            };
            let f = &c.forces;
            self.lines.push(NetworkLine {
                start: rod.translation().to_array(),
                end: end.to_array(),
                normal_force: f.normal_force,
                overlap: f.overlap,
                pattern: f.pattern.index() as u8,
                rod: c.rod1,
                other,
                wall,
            });
        }
    }

    /// Appends the frame at `time` (s) as a legacy VTK file (ASCII `POLYDATA`, `.vtk`).
    pub fn push_legacy_vtk(&self, out: &mut String, time: f64) {
        let n = self.lines.len();
        out.push_str("# vtk DataFile Version 3.0\nrapier-rods contact network at t = ");
        push_number(out, time);
        out.push_str(" s\nASCII\nDATASET POLYDATA\nFIELD FieldData 1\ntime 1 1 double\n");
        push_number(out, time);
        out.push_str("\nPOINTS ");
        push_integer(out, 2 * n);
        out.push_str(" double\n");
        for line in &self.lines {
            for p in [line.start, line.end] {
                push_numbers(out, &p, ' ');
                out.push('\n');
            }
        }
        out.push_str("LINES ");
        push_integer(out, n);
        out.push(' ');
        push_integer(out, 3 * n);
        out.push('\n');
        for i in 0..n {
            out.push_str("2 ");
            push_integer(out, 2 * i);
            out.push(' ');
            push_integer(out, 2 * i + 1);
            out.push('\n');
        }
        out.push_str("CELL_DATA ");
        push_integer(out, n);
        out.push('\n');
        for (name, value) in self.float_fields() {
            out.push_str("SCALARS ");
            out.push_str(name);
            out.push_str(" double 1\nLOOKUP_TABLE default\n");
            for line in &self.lines {
                push_number(out, value(line));
                out.push('\n');
            }
        }
        for (name, value) in self.int_fields() {
            out.push_str("SCALARS ");
            out.push_str(name);
            out.push_str(" int 1\nLOOKUP_TABLE default\n");
            for line in &self.lines {
                push_integer(out, value(line));
                out.push('\n');
            }
        }
    }

    /// Appends the frame at `time` (s) as VTK XML PolyData (`.vtp`, ASCII), which a `.pvd`
    /// collection can list.
    pub fn push_vtp(&self, out: &mut String, time: f64) {
        let n = self.lines.len();
        out.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">");
        push_number(out, time);
        out.push_str("</DataArray>\n    </FieldData>\n    <Piece NumberOfPoints=\"");
        push_integer(out, 2 * n);
        out.push_str("\" NumberOfVerts=\"0\" NumberOfLines=\"");
        push_integer(out, n);
        out.push_str("\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n      <CellData Scalars=\"normal_force\">\n");
        for (name, value) in self.float_fields() {
            open_array(out, "Float64", name);
            for line in &self.lines {
                push_number(out, value(line));
                out.push(' ');
            }
            out.push_str("</DataArray>\n");
        }
        for (name, value) in self.int_fields() {
            open_array(out, "Int32", name);
            for line in &self.lines {
                push_integer(out, value(line));
                out.push(' ');
            }
            out.push_str("</DataArray>\n");
        }
        out.push_str("      </CellData>\n      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
        for line in &self.lines {
            for p in [line.start, line.end] {
                push_numbers(out, &p, ' ');
                out.push('\n');
            }
        }
        out.push_str("        </DataArray>\n      </Points>\n      <Lines>\n");
        open_array(out, "Int64", "connectivity");
        for i in 0..2 * n {
            push_integer(out, i);
            out.push(' ');
        }
        out.push_str("</DataArray>\n");
        open_array(out, "Int64", "offsets");
        for i in 1..=n {
            push_integer(out, 2 * i);
            out.push(' ');
        }
        out.push_str("</DataArray>\n      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    }

    /// Writes one frame to `path`, legacy VTK if it ends in `.vtk`, else XML (`.vtp`).
    pub fn write(&self, path: &Path, time: f64) -> Result<(), OutputError> {
        let mut text = String::with_capacity(512 + 200 * self.lines.len());
        if path.extension().is_some_and(|e| e == "vtk") {
            self.push_legacy_vtk(&mut text, time);
        } else {
            self.push_vtp(&mut text, time);
        }
        write_atomic(path, |w| w.write_all(text.as_bytes()))
    }

    fn float_fields(&self) -> [FloatField; 2] {
        [
            ("normal_force", |l| l.normal_force),
            ("overlap", |l| l.overlap),
        ]
    }

    fn int_fields(&self) -> [IntField; 4] {
        [
            ("pattern", |l| u32::from(l.pattern)),
            ("wall", |l| u32::from(l.wall)),
            ("rod", |l| l.rod),
            ("other", |l| l.other),
        ]
    }
}

/// A cell field: its name and how to read it from a line.
type FloatField = (&'static str, fn(&NetworkLine) -> f64);
/// An integer cell field.
type IntField = (&'static str, fn(&NetworkLine) -> u32);

fn open_array(out: &mut String, kind: &str, name: &str) {
    out.push_str("        <DataArray type=\"");
    out.push_str(kind);
    out.push_str("\" Name=\"");
    out.push_str(name);
    out.push_str("\" format=\"ascii\">");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactPattern;
    use crate::prelude::*;

    const G: f64 = 9.81;
    const R: f64 = 1.98e-3;
    const L: f64 = 117.04e-3;

    /// A brass rod lying along x on an ABS floor and a brass ball resting on top of it,
    /// 30 mm off its middle (off-centre on the rod), settled for 60 ms.
    fn ball_on_rod() -> (RodWorld, f64, f64) {
        let mut materials = MaterialSet::paper();
        materials
            .set_default_pair(PairProperties::new(0.3, 0.2))
            .unwrap();
        let (brass, abs) = (materials.id("brass").unwrap(), materials.id("abs").unwrap());
        let mut world = RodWorld::new(materials);
        world.set_gravity(Vector::new(0.0, 0.0, -G)).unwrap();
        world
            .insert_wall(WallBuilder::plane(Vector::ZERO, Vector::Z, abs))
            .unwrap();
        let rod = RodBuilder::new(R, L, brass)
            .axis(Vector::X)
            .translation(Vector::new(0.0, 0.0, R));
        let rod = world.insert_rod(rod).unwrap();
        let ball = RodBuilder::new(R, 0.0, brass).translation(Vector::new(0.03, 0.0, 3.0 * R));
        let ball = world.insert_rod(ball).unwrap();
        world.use_auto_time_step().unwrap();
        world.advance(0.06).unwrap();
        let (m_rod, m_ball) = (world.rod_body(rod).mass(), world.rod_body(ball).mass());
        (world, m_rod, m_ball)
    }

    #[test]
    fn the_lines_join_the_centres_and_carry_the_weight() {
        let (world, m_rod, m_ball) = ball_on_rod();
        let network = ContactNetwork::of(&world);
        let (walls, rods): (Vec<NetworkLine>, Vec<NetworkLine>) =
            network.lines().iter().partition(|l| l.wall);
        assert_eq!(rods.len(), 1, "{:?}", network.lines());
        let contact = rods[0];
        // the ball on the rod: from the rod's centre (0, 0, R) to the ball's (0.03, 0, 3R)
        let ends = if contact.rod == 0 {
            (contact.start, contact.end)
        } else {
            (contact.end, contact.start)
        };
        let close = |p: [f64; 3], q: [f64; 3]| (0..3).all(|k| (p[k] - q[k]).abs() < 0.02 * R);
        assert!(close(ends.0, [0.0, 0.0, R]), "{contact:?}");
        assert!(close(ends.1, [0.03, 0.0, 3.0 * R]), "{contact:?}");
        assert_eq!(contact.pattern, ContactPattern::CapCylinder.index() as u8);
        // at rest: the rod carries the ball's weight, the floor both
        let weight = m_ball * G;
        assert!(
            (contact.normal_force / weight - 1.0).abs() < 0.01,
            "{contact:?}, {weight} N"
        );
        let floor: f64 = walls.iter().map(|l| l.normal_force).sum();
        let both = (m_rod + m_ball) * G;
        assert!((floor / both - 1.0).abs() < 0.01, "{walls:?}, {both} N");
        for line in &walls {
            // from the rod's centre to a point under the rod, on the floor
            assert!(close(line.start, [0.0, 0.0, R]), "{line:?}");
            assert!(line.end[0].abs() <= 0.5 * L && line.end[1].abs() < 0.02 * R);
            assert!(line.end[2].abs() < 0.02 * R, "{line:?}");
            assert_eq!(line.pattern, ContactPattern::CylinderWall.index() as u8);
            assert!(line.overlap > 0.0 && line.overlap < 1e-3 * R, "{line:?}");
        }
    }

    #[test]
    fn both_formats_list_every_line_with_its_fields() {
        let (world, _, _) = ball_on_rod();
        let network = ContactNetwork::of(&world);
        let n = network.lines().len();
        let mut legacy = String::new();
        network.push_legacy_vtk(&mut legacy, 0.06);
        assert!(legacy.contains(&format!("POINTS {} double\n", 2 * n)));
        assert!(legacy.contains(&format!("LINES {n} {}\n", 3 * n)));
        for field in [
            "normal_force double",
            "overlap double",
            "pattern int",
            "wall int",
        ] {
            assert!(legacy.contains(&format!("SCALARS {field} 1")), "{field}");
        }
        let mut xml = String::new();
        network.push_vtp(&mut xml, 0.06);
        assert!(xml.contains(&format!("NumberOfPoints=\"{}\"", 2 * n)));
        assert_eq!(xml.matches("<DataArray").count(), 10);
        let force = network.lines()[0].normal_force;
        let mut text = String::new();
        super::super::text::push_number(&mut text, force);
        assert!(xml.contains(&text) && legacy.contains(&text));
        let empty = ContactNetwork::new();
        let mut none = String::new();
        empty.push_legacy_vtk(&mut none, 0.0);
        assert!(none.contains("POINTS 0 double") && none.contains("CELL_DATA 0"));
    }
}
