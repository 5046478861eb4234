//! Triangle-mesh walls (issue 10): STL reading, a mesh box against the cuboid wall, no double
//! force where triangles meet, concave corners, and the generated containers holding rods.

mod common;
use common::*;
use rapier_rods::contact::stiffness::{
    effective_modulus, line_stiffness_fit, DEFAULT_MAX_LINE_LOAD,
};
use rapier_rods::prelude::*;
use rapier_rods::wall::shapes::{self, Orifice};

// ---------------------------------------------------------------------------------------
// STL files written from explicit coordinates

/// The box `[lo, hi]` as twelve triangles, counter-clockwise seen from outside, each face's
/// diagonal from its first corner to its third.
fn box_triangles(lo: Vector, hi: Vector) -> Vec<[Vector; 3]> {
    let c = |x: usize, y: usize, z: usize| {
        Vector::new([lo.x, hi.x][x], [lo.y, hi.y][y], [lo.z, hi.z][z])
    };
    let quads = [
        [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)], // bottom, -z
        [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)], // top, +z
        [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)], // -y
        [c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)], // +y
        [c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)], // -x
        [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)], // +x
    ];
    quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect()
}

fn ascii_stl(tris: &[[Vector; 3]]) -> String {
    let mut s = String::from("solid box\n");
    for t in tris {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for v in t {
            s += &format!("      vertex {} {} {}\n", v.x, v.y, v.z);
        }
        s += "    endloop\n  endfacet\n";
    }
    s + "endsolid box\n"
}

/// A binary STL whose header starts with "solid", as many exporters write it.
fn binary_stl(tris: &[[Vector; 3]]) -> Vec<u8> {
    let mut b = b"solid box (binary, despite its first word)".to_vec();
    b.resize(80, b' ');
    b.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend([0u8; 12]); // normal
        for v in t {
            for x in [v.x, v.y, v.z] {
                b.extend((x as f32).to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let path =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("rapier-rods-{name}"));
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Coordinates exact in `f32`, so the two formats hold the same numbers.
fn stl_box() -> Vec<[Vector; 3]> {
    box_triangles(
        Vector::new(-0.25, -0.25, -0.125),
        Vector::new(0.25, 0.25, 0.0),
    )
}

#[test]
fn ascii_and_binary_stl_of_a_box_give_the_same_mesh() {
    let tris = stl_box();
    let ascii = temp_file("box-ascii.stl", ascii_stl(&tris).as_bytes());
    let binary = temp_file("box-binary.stl", &binary_stl(&tris));
    let a = WallMesh::read_stl(&ascii, 1.0).unwrap();
    let b = WallMesh::read_stl(&binary, 1.0).unwrap();
    assert_eq!(a, b);
    assert_eq!((a.vertices().len(), a.triangles().len()), (8, 12));
    // the corners welded are exactly the box's eight
    let mut corners: Vec<[f64; 3]> = a.vertices().iter().map(|v| v.to_array()).collect();
    corners.sort_by(|p, q| p.partial_cmp(q).unwrap());
    let mut expected = Vec::new();
    for x in [-0.25, 0.25] {
        for y in [-0.25, 0.25] {
            for z in [-0.125, 0.0] {
                expected.push([x, y, z]);
            }
        }
    }
    assert_eq!(corners, expected);
    // the triangles keep the file's winding: the normal of the first top triangle is +z
    let top = a.corners(2);
    assert!((top[1] - top[0]).cross(top[2] - top[0]).normalize().z > 0.999_999);
    // millimetres to metres
    let mm = WallMesh::read_stl(&binary, 1e-3).unwrap();
    for (p, q) in mm.vertices().iter().zip(a.vertices()) {
        assert!((*p - *q * 1e-3).length() < 1e-15);
    }
    let _ = std::fs::remove_file(ascii);
    let _ = std::fs::remove_file(binary);
}

fn error_of(bytes: &[u8]) -> String {
    match WallMesh::parse_stl(bytes, "bad.stl", 1.0) {
        Ok(m) => panic!("accepted: {m:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn hostile_stl_files_give_errors_that_name_them() {
    let tris = stl_box();
    let good_ascii = ascii_stl(&tris);
    let good_binary = binary_stl(&tris);
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty", vec![], "neither an ASCII STL"),
        ("white space", b"  \n\t ".to_vec(), "neither an ASCII STL"),
        (
            "garbage",
            (0..200u8).map(|i| i.wrapping_mul(37)).collect(),
            "binary STL",
        ),
        (
            "truncated binary",
            good_binary[..good_binary.len() - 20].to_vec(),
            "truncated: the header declares 12 triangles",
        ),
        (
            "a count of 4e9 triangles in a short file",
            {
                let mut b = good_binary.clone();
                b[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
                b
            },
            "truncated",
        ),
        (
            "trailing bytes",
            [good_binary.clone(), vec![0; 7]].concat(),
            "trailing bytes",
        ),
        (
            "truncated ASCII",
            good_ascii.as_bytes()[..good_ascii.len() / 2].to_vec(),
            "line ",
        ),
        (
            "NaN in ASCII",
            good_ascii
                .replacen("vertex -0.25", "vertex nan", 1)
                .into_bytes(),
            "line 4: vertex coordinate \"nan\" is not a finite number",
        ),
        (
            "a word for a number",
            good_ascii
                .replacen("vertex -0.25", "vertex minus", 1)
                .into_bytes(),
            "line 4: vertex coordinate \"minus\" is not a number",
        ),
        (
            "no endsolid",
            b"solid a\n".to_vec(),
            "line 1: file ends inside a solid",
        ),
        (
            "NaN in binary",
            {
                let mut b = good_binary.clone();
                let at = 84 + 3 * 50 + 12 + 4;
                b[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
                b
            },
            "triangle 3: vertex 0 coordinate y is NaN",
        ),
        (
            "every triangle degenerate",
            ascii_stl(&[[Vector::ZERO, Vector::X, Vector::X * 2.0]]).into_bytes(),
            "every triangle is degenerate",
        ),
    ];
    for (what, bytes, expected) in cases {
        let e = error_of(&bytes);
        assert!(e.starts_with("bad.stl: "), "{what}: {e}");
        assert!(e.contains(expected), "{what}: {e}");
    }
    let missing = WallMesh::read_stl("/nonexistent/dir/part.stl", 1.0).unwrap_err();
    assert!(
        missing
            .to_string()
            .starts_with("/nonexistent/dir/part.stl: "),
        "{missing}"
    );
    let scale = WallMesh::parse_stl(good_ascii.as_bytes(), "box.stl", -1.0).unwrap_err();
    assert!(scale.to_string().starts_with("scale = -1"), "{scale}");
    // a degenerate triangle among good ones is skipped and counted
    let mut with_sliver = tris.clone();
    with_sliver.push([Vector::ZERO, Vector::X * 0.25, Vector::X * 0.125]);
    let m = WallMesh::parse_stl(ascii_stl(&with_sliver).as_bytes(), "s.stl", 1.0).unwrap();
    assert_eq!((m.triangles().len(), m.dropped().degenerate), (12, 1));
    // mangled files: any answer but a panic
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for round in 0..400 {
        let mut bytes = if round % 2 == 0 {
            good_ascii.clone().into_bytes()
        } else {
            good_binary.clone()
        };
        for _ in 0..1 + next() % 8 {
            let at = (next() % bytes.len() as u64) as usize;
            match next() % 3 {
                0 => bytes[at] = next() as u8,
                1 => bytes.truncate(at),
                _ => bytes.insert(at, b" \n-e.0123456789nafcetvrx"[(next() % 24) as usize]),
            }
            if bytes.is_empty() {
                break;
            }
        }
        let _ = WallMesh::parse_stl(&bytes, "fuzz.stl", 1.0);
    }
}

// ---------------------------------------------------------------------------------------
// A mesh box behaves as the cuboid

/// A brass rod lying along x on top of `wall` (top face at z = 0), after 2 ms: its overlap.
fn settled_overlap(wall: impl FnOnce(&mut RodWorld, MaterialId)) -> f64 {
    let (mut w, _, brass, abs) = world(0.3, 0.3);
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    wall(&mut w, abs);
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.0, 0.0, R)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    w.advance(2e-3).unwrap();
    R - w.rod_body(rod).translation().z
}

#[test]
fn a_rod_settles_on_an_stl_box_as_on_the_cuboid_and_as_eq_4_says() {
    // the independent expectation: δ = m g / k with k the brute-force slope of eq 4
    let es = effective_modulus(Material::BRASS.young_modulus, 0.35, 2.65e9, 0.35);
    let (k, _) = line_stiffness_fit(L, R, es, DEFAULT_MAX_LINE_LOAD);
    let m = RodShape {
        radius: R,
        length: L,
    }
    .mass(Material::BRASS.density);
    let expected = m * 9.81 / k;
    let stl = temp_file("settle.stl", &binary_stl(&stl_box()));
    let on_mesh = settled_overlap(|w, abs| {
        w.insert_wall(WallBuilder::stl(&stl, 1.0, abs).unwrap())
            .unwrap();
    });
    let on_cuboid = settled_overlap(|w, abs| {
        let h = Vector::new(0.25, 0.25, 0.0625);
        let pose = Pose::from_translation(Vector::new(0.0, 0.0, -0.0625));
        w.insert_wall(WallBuilder::cuboid(h, pose, abs)).unwrap();
    });
    // an app's own rapier trimesh collider, registered as a wall
    let on_registered = settled_overlap(|w, abs| {
        let mesh = WallMesh::from_triangles(&stl_box(), None, "box").unwrap();
        let p = &mut w.physics;
        let collider = p.colliders.insert(
            ColliderBuilder::trimesh(mesh.vertices().to_vec(), mesh.triangles().to_vec()).unwrap(),
        );
        w.dem
            .register_wall(collider, &p.bodies, &mut p.colliders, abs)
            .unwrap();
    });
    println!(
        "overlap: STL box {on_mesh:e}, cuboid {on_cuboid:e}, registered {on_registered:e}, \
         m g / k {expected:e} m"
    );
    assert!(rel(on_mesh, expected) < 0.01, "{on_mesh} vs {expected}");
    assert!(rel(on_mesh, on_cuboid) < 1e-6, "{on_mesh} vs {on_cuboid}");
    assert!(
        rel(on_registered, on_mesh) < 1e-9,
        "{on_registered} vs {on_mesh}"
    );
    let _ = std::fs::remove_file(stl);
}

/// The tilt (rad) after `t` of a brass rod lying along x with 60% of its length past the edge
/// x = 0 of a floor box whose top is z = 0.
fn tilt_past_edge(wall: WallBuilder, t: f64) -> f64 {
    let (mut w, _, brass, _) = world(0.5, 0.3);
    w.set_gravity(Vector::new(0.0, 0.0, -9.81)).unwrap();
    w.insert_wall(wall).unwrap();
    let rod = w
        .insert_rod(
            RodBuilder::new(R, L, brass)
                .axis(Vector::X)
                .translation(Vector::new(0.1 * L, 0.0, R)),
        )
        .unwrap();
    w.use_auto_time_step().unwrap();
    w.advance(t).unwrap();
    -(*w.rod_body(rod).rotation() * Vector::Z).z.asin()
}

#[test]
fn a_rod_past_an_stl_box_edge_tips_off_as_a_rigid_pivot() {
    let (_, _, _, abs) = world(0.5, 0.3);
    let tris = box_triangles(Vector::new(-1.0, -0.5, -0.125), Vector::new(0.0, 0.5, 0.0));
    let stl = temp_file("edge.stl", ascii_stl(&tris).as_bytes());
    let t = 0.02;
    let on_mesh = tilt_past_edge(WallBuilder::stl(&stl, 1.0, abs).unwrap(), t);
    let on_cuboid = tilt_past_edge(
        WallBuilder::cuboid(
            Vector::new(0.5, 0.5, 0.0625),
            Pose::from_translation(Vector::new(-0.5, 0.0, -0.0625)),
            abs,
        ),
        t,
    );
    // a rigid rod pivoting on the edge, its centre d past it: α = g d / (k² + d²), k² = I_x/m
    let d = 0.1 * L;
    let shape = RodShape {
        radius: R,
        length: L,
    };
    let (ix, _) = shape.principal_inertia(1.0);
    let alpha = 9.81 * d / (ix / shape.mass(1.0) + d * d);
    let expected = 0.5 * alpha * t * t;
    println!("after {t} s: tilt on the STL box {on_mesh:.6} rad, cuboid {on_cuboid:.6}, pivot theory {expected:.6}");
    assert!(
        (on_mesh / expected - 1.0).abs() < 0.1,
        "{on_mesh} vs {expected}"
    );
    assert!(
        (on_mesh / on_cuboid - 1.0).abs() < 1e-6,
        "{on_mesh} vs {on_cuboid}"
    );
    let _ = std::fs::remove_file(stl);
}

// ---------------------------------------------------------------------------------------
// No double force where triangles meet

/// A world with one wall and one brass rod (no gravity, at rest), to read static forces.
struct Probe {
    world: RodWorld,
    rod: RodHandle,
}

impl Probe {
    fn new(wall: impl FnOnce(MaterialId) -> WallBuilder) -> Self {
        let (mut world, _, brass, abs) = world(0.3, 0.3);
        world.insert_wall(wall(abs)).unwrap();
        let rod = world
            .insert_rod(RodBuilder::new(R, L, brass).translation(Vector::new(0.0, 0.0, 1.0)))
            .unwrap();
        Probe { world, rod }
    }

    /// Total force (N) and torque about the centre (N m) of the wall on the rod at rest with
    /// its centre at `center`, its axis along `axis`.
    fn load(&mut self, center: Vector, axis: Vector) -> (Vector, Vector) {
        let w = &mut self.world;
        let pose = Pose::from_parts(
            center,
            Rotation::from_rotation_arc(Vector::Z, axis.normalize()),
        );
        let body = &mut w.physics.bodies[self.rod.body];
        body.set_position(pose, true);
        body.set_linvel(Vector::ZERO, true);
        body.set_angvel(Vector::ZERO, true);
        let p = &mut w.physics;
        w.dem.apply_forces(
            &p.integration_parameters,
            &mut p.bodies,
            &mut p.colliders,
            &p.narrow_phase,
        );
        let (mut force, mut torque) = (Vector::ZERO, Vector::ZERO);
        for c in w.contacts() {
            // the rod is the contact's first body; torque1 is about its centre
            force += c.forces.force;
            torque += c.forces.torque1;
        }
        (force, torque)
    }
}

fn square_of_two_triangles() -> WallMesh {
    let p = |x: f64, y: f64| Vector::new(x, y, 0.0);
    let tris = [
        [p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0)],
        [p(0.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)],
    ];
    WallMesh::from_triangles(&tris, None, "square").unwrap()
}

/// Six triangles of a hexagon of radius 0.3 m about (0.5, 0.5), in the plane z = 0.
fn hexagon_fan() -> WallMesh {
    let c = Vector::new(0.5, 0.5, 0.0);
    let corner = |k: usize| {
        let t = std::f64::consts::TAU * (k % 6) as f64 / 6.0 + 0.1;
        c + Vector::new(0.3 * t.cos(), 0.3 * t.sin(), 0.0)
    };
    let tris: Vec<[Vector; 3]> = (0..6).map(|k| [c, corner(k), corner(k + 1)]).collect();
    WallMesh::from_triangles(&tris, None, "hexagon").unwrap()
}

fn assert_same_load(what: &str, got: (Vector, Vector), plane: (Vector, Vector)) {
    let (f, t) = got;
    let (fp, tp) = plane;
    assert!(fp.z > 0.0, "{what}: no force on the plane");
    assert!(
        (f - fp).length() <= 1e-9 * fp.length(),
        "{what}: force {f:?} vs plane {fp:?}"
    );
    // the torque about the centre: relative to the force times the half length
    let scale = fp.length() * 0.5 * L;
    assert!(
        (t - tp).length() <= 1e-9 * scale,
        "{what}: torque {t:?} vs plane {tp:?}"
    );
}

#[test]
fn coplanar_triangles_carry_a_rod_as_one_plane_does() {
    let mut plane = Probe::new(|m| WallBuilder::plane(Vector::ZERO, Vector::Z, m));
    let delta = 1e-6;
    let h = 0.5 * L;
    for (name, mesh) in [
        ("square", square_of_two_triangles()),
        ("hexagon", hexagon_fan()),
    ] {
        let mut probe = Probe::new(|m| WallBuilder::mesh(mesh, m).unwrap());
        let mid = Vector::new(0.5, 0.5, R - delta);
        let configurations = [
            ("across the diagonal at its middle", mid, Vector::X),
            ("across at 30°", mid, Vector::new(3f64.sqrt(), 1.0, 0.0)),
            ("along the diagonal", mid, Vector::new(1.0, 1.0, 0.0)),
            ("an end on the diagonal", mid + Vector::X * h, Vector::X),
            (
                "an end on the centre vertex",
                mid + Vector::Y * h,
                Vector::Y,
            ),
            (
                "tilted, the low end on the far side",
                mid + Vector::new(0.0, 0.0, 0.5 * delta),
                Vector::new(1.0, 0.2, 1e-5),
            ),
        ];
        for (what, center, axis) in configurations {
            let got = probe.load(center, axis);
            assert_same_load(&format!("{name}, {what}"), got, plane.load(center, axis));
        }
        // the rod slides across the shared side x = y (square) or through the centre
        // (hexagon): its end crosses it in steps of 1 µm, about 1/60 of the cap's patch
        let mut previous: Option<f64> = None;
        let mut largest_step = 0.0f64;
        for k in 0..=400 {
            let end_x = 0.5 - 2e-4 + 1e-6 * k as f64;
            let center = Vector::new(end_x - h, 0.5, R - delta);
            let got = probe.load(center, Vector::X);
            assert_same_load(
                &format!("{name}, sliding, end at x = {end_x}"),
                got,
                plane.load(center, Vector::X),
            );
            if let Some(p) = previous {
                largest_step = largest_step.max((got.0.z - p).abs() / p);
            }
            previous = Some(got.0.z);
        }
        println!("{name}: largest relative change of the force between samples {largest_step:e}");
        assert!(largest_step < 1e-9, "{name}: {largest_step}");
    }
}

#[test]
fn a_rod_in_a_concave_mesh_corner_touches_floor_and_wall() {
    let delta = 1e-6;
    let mut plane = Probe::new(|m| WallBuilder::plane(Vector::ZERO, Vector::Z, m));
    let on_plane = plane.load(Vector::new(0.0, 0.0, R - delta), Vector::Y).0.z;
    for sides in [MeshSides::OneSided, MeshSides::TwoSided] {
        let box_mesh = shapes::silo(0.4, 0.4, 0.2, Orifice::None).unwrap();
        let mut probe = Probe::new(|m| WallBuilder::mesh_with_sides(box_mesh, sides, m).unwrap());
        // along y, in the corner of the floor and the wall x = -0.2, δ deep in both
        let center = Vector::new(-0.2 + R - delta, 0.0, R - delta);
        let (force, _) = probe.load(center, Vector::Y);
        let normals: Vec<Vector> = probe
            .world
            .contacts()
            .iter()
            .map(|c| c.forces.normal)
            .collect();
        println!("{sides:?}: force {force:?}, plane {on_plane:e} N, normals {normals:?}");
        assert_eq!(normals.len(), 2, "{sides:?}: {normals:?}");
        assert!(normals.iter().any(|n| (*n - Vector::Z).length() < 1e-12));
        assert!(normals.iter().any(|n| (*n - Vector::X).length() < 1e-12));
        let expected = Vector::new(on_plane, 0.0, on_plane);
        assert!(
            (force - expected).length() < 1e-9 * on_plane,
            "{force:?} vs {expected:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// Generated containers hold rods where they should

#[test]
fn generated_meshes_have_the_features_their_shapes_imply() {
    let count = |mesh: WallMesh, sides| {
        let b = WallBuilder::mesh_with_sides(mesh, sides, MaterialId(0)).unwrap();
        let g = b.shape.geometry();
        (g.faces.len(), g.edges.len(), g.vertices.len())
    };
    let silo = || shapes::silo(0.4, 0.3, 0.2, Orifice::None).unwrap();
    // inside: only the top rim is an edge, its four corners vertices
    assert_eq!(count(silo(), MeshSides::OneSided), (10, 4, 4));
    // both sides: the outside's bottom and corner edges and corners too
    assert_eq!(count(silo(), MeshSides::TwoSided), (10, 12, 8));
    // a square hole: four more rim edges, whose corners are no vertices (reflex)
    let holed = shapes::silo(
        0.4,
        0.3,
        0.2,
        Orifice::Rectangle {
            width: 0.1,
            depth: 0.1,
        },
    );
    let (_, edges, vertices) = count(holed.unwrap(), MeshSides::OneSided);
    assert_eq!(
        (edges, vertices),
        (16, 4),
        "the walls' rims are cut where the floor is"
    );
    // a drum from inside has no edge at all; from outside all its creases
    let n = 24;
    assert_eq!(
        count(shapes::drum(0.1, 0.2, n).unwrap(), MeshSides::OneSided),
        (4 * n, 0, 0)
    );
    let (_, edges, vertices) = count(shapes::drum(0.1, 0.2, n).unwrap(), MeshSides::TwoSided);
    assert_eq!((edges, vertices), (3 * n, 2 * n));
    for bad in [
        shapes::drum(0.1, 0.2, 2).unwrap_err(),
        shapes::drum(-0.1, 0.2, 8).unwrap_err(),
        shapes::silo(
            0.4,
            0.3,
            0.2,
            Orifice::Circle {
                diameter: 0.3,
                segments: 16,
            },
        )
        .unwrap_err(),
        shapes::conical_hopper(0.1, 0.2, 0.1, 16).unwrap_err(),
        shapes::hopper_height(0.2, 0.05, 2.0).unwrap_err(),
    ] {
        let s = bad.to_string();
        assert!(
            s.contains("drum.") || s.contains("silo.") || s.contains("hopper"),
            "{s}"
        );
    }
    let h = shapes::hopper_height(0.2, 0.05, 30f64.to_radians()).unwrap();
    assert!((h - 0.075 / 30f64.to_radians().tan()).abs() < 1e-15);
}

/// A soft material (E = 100 MPa, so steps are long; overlaps at 1 m/s about r/4) and little
/// rebound, for the container tests: whether a rod stays inside does not depend on the
/// stiffness.
fn soft_world() -> (RodWorld, MaterialId) {
    let mut materials = MaterialSet::new();
    let soft = materials
        .insert("soft", Material::new(1e8, 0.3, 8000.0).unwrap())
        .unwrap();
    materials
        .set_default_pair(PairProperties::new(0.3, 0.1))
        .unwrap();
    (RodWorld::new(materials), soft)
}

#[test]
fn a_rod_in_a_drum_stays_inside_as_gravity_turns() {
    let (radius, length) = (0.1, 0.2);
    let (mut w, soft) = soft_world();
    w.insert_wall(WallBuilder::mesh(shapes::drum(radius, length, 32).unwrap(), soft).unwrap())
        .unwrap();
    let rod = w
        .insert_rod(RodBuilder::new(R, L, soft).axis(Vector::new(1.0, 0.3, 0.2)))
        .unwrap();
    w.use_auto_time_step().unwrap();
    let inside = |w: &RodWorld| {
        let b = w.rod_body(rod);
        let axis = *b.rotation() * Vector::Z;
        [-0.5 * L, 0.5 * L].iter().all(|&s| {
            let p = b.translation() + axis * s;
            // the rod's axis within the drum, its surface overlapping the wall by under r/2
            (p.x * p.x + p.z * p.z).sqrt() < radius - 0.5 * R && p.y.abs() < 0.5 * length - 0.5 * R
        })
    };
    // gravity turns once about the drum's axis, then pushes along it, both ways
    let (turn, push) = (0.25, 0.2);
    let g = 9.81;
    let (mut lo, mut hi) = (
        Vector::splat(f64::INFINITY),
        Vector::splat(f64::NEG_INFINITY),
    );
    while w.time() < turn + 2.0 * push {
        let t = w.time();
        let a = std::f64::consts::TAU * t / turn;
        let gravity = if t < turn {
            Vector::new(a.sin(), 0.0, -a.cos()) * g
        } else if t < turn + push {
            Vector::new(0.0, 1.5 * g, -0.2 * g)
        } else {
            Vector::new(0.0, -1.5 * g, -0.2 * g)
        };
        w.set_gravity(gravity).unwrap();
        for _ in 0..50 {
            w.step();
        }
        assert!(
            inside(&w),
            "left the drum at t = {:.4} s: {:?}",
            w.time(),
            w.rod_body(rod).translation()
        );
        let b = w.rod_body(rod);
        let axis = *b.rotation() * Vector::Z;
        for s in [-0.5 * L, 0.5 * L] {
            let p = b.translation() + axis * s;
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    println!(
        "{} steps of {:e} s; the rod's ends reached {lo:?} to {hi:?}",
        w.steps(),
        w.time_step()
    );
    // it went round the shell and lay on both end plates
    assert!(lo.x < -0.5 * radius && hi.x > 0.5 * radius && hi.z > 0.3 * radius);
    assert!(hi.y > 0.5 * length - 1.5 * R && lo.y < -0.5 * length + 1.5 * R);
}

/// Where a rod dropped flat (axis along `axis`) from `start` into `wall` is after `time`.
fn drop_rod(wall: WallMesh, start: Vector, axis: Vector, time: f64) -> Vector {
    let (mut w, soft) = soft_world();
    w.insert_wall(WallBuilder::mesh(wall, soft).unwrap())
        .unwrap();
    let rod = w
        .insert_rod(RodBuilder::new(R, L, soft).axis(axis).translation(start))
        .unwrap();
    w.use_auto_time_step().unwrap();
    w.advance(time).unwrap();
    w.rod_body(rod).translation()
}

#[test]
fn silos_and_hoppers_hold_rods_and_let_them_out_where_they_should() {
    let up = |z: f64| Vector::new(0.0, 0.0, z);
    // a round orifice wider than the rod: it falls through; beside it: it lies on the floor
    let round = || {
        shapes::silo(
            0.4,
            0.4,
            0.2,
            Orifice::Circle {
                diameter: 0.15,
                segments: 24,
            },
        )
        .unwrap()
    };
    let drop = R + 1e-3;
    let through = drop_rod(round(), up(drop), Vector::X, 0.1);
    let beside = drop_rod(round(), Vector::new(0.15, 0.0, drop), Vector::Y, 0.1);
    println!("round orifice: through at {through:?}, beside at {beside:?}");
    assert!(through.z < -0.03, "{through:?}");
    assert!((beside.z - R).abs() < 0.01 * R, "{beside:?}");
    // a quasi-2-D silo (1.5 rod lengths deep) with a slot narrower than the rod: it stays
    let slot = shapes::quasi_2d_silo(0.4, 1.5 * L, 0.2, 0.5 * L).unwrap();
    let held = drop_rod(slot, up(drop), Vector::X, 0.1);
    assert!((held.z - R).abs() < 0.01 * R, "{held:?}");
    // a conical hopper with an outlet narrower than the rod holds it lying across; one wider
    // lets it through
    let narrow = shapes::conical_hopper(0.25, 0.05, 0.1, 24).unwrap();
    let wide = shapes::conical_hopper(0.25, 0.16, 0.1, 24).unwrap();
    let in_narrow = drop_rod(narrow, up(0.06), Vector::X, 0.2);
    let in_wide = drop_rod(wide, up(0.06), Vector::X, 0.2);
    println!("conical hopper: narrow outlet {in_narrow:?}, wide {in_wide:?}");
    assert!(in_narrow.z > 0.0, "{in_narrow:?}");
    assert!(in_wide.z < -0.02, "{in_wide:?}");
    // a wedge hopper: held by its end walls along y, by its plates along x
    let wedge = shapes::wedge_hopper(0.25, 0.05, 0.1, 1.5 * L).unwrap();
    let in_wedge = drop_rod(wedge, up(0.06), Vector::new(1.0, 0.3, 0.0), 0.2);
    assert!(in_wedge.z > 0.0, "{in_wedge:?}");
}
