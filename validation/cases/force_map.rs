//! Case: the normal force of two rods over configuration space. Two rods of the paper's size
//! (r = 1.98 mm, L = 117.04 mm), brass and acrylic; B slid along A's axis by u, from full
//! overlap (u = 0) past the end-aligned position (u = L) to end-to-end touching, turned about
//! the contact normal by θ from parallel to crossed at 90°, at overlaps δ from 1e-9 to 1e-5 m
//! (B placed so that the closest points of the two axes are 2r - δ apart).
//!
//! Measured, per material, overlap and junction mode: the largest ratio between the forces of
//! neighbouring configurations (a grid refined wherever neighbours differ by more than 2%,
//! down to 10 nm in u and 1e-6 relative in θ: a continuous force gives ratios near 1 there, a
//! jump keeps its ratio at any refinement), and the largest force against the stiffest of the
//! rod-rod laws at that overlap, the parallel line law of eq 13 over the whole length L (typed
//! here from the paper: its fitted slope by brute force, `theory::eq13_k`).
//!
//! The same for a rod sliding off the edge of a box (ABS), lying at angles from across the
//! edge to along it: neighbour ratios, and the largest force against a flat rod on the face
//! (eq 4 over L plus the two caps of eq 9).
//!
//! Bounds: with the blended junctions (the default) every neighbour ratio below 1.1 and every
//! force at most the full-length line law; with the paper's switches every jump at most the
//! paper's own stiffness ratio at the angle where it occurs (eq 14 against eq 11 where the
//! closest point leaves a cylinder, which grows as the crossing angle closes), computed here
//! from eqs 10, 11 and 14 as printed.

use super::theory::{self, Mat, ACRYLIC, BRASS};
use super::{num, series, CaseReport, Check, Ctx, Row};
use rapier_rods::contact::geometry::{rod_rod_contact, RodAxis};
use rapier_rods::contact::stiffness::line_fit_half_width;
use rapier_rods::contact::{
    contact_forces, ContactState, Junctions, Kinematics, LawSettings, LineLaw, PairConstants,
};
use rapier_rods::prelude::*;

const R: f64 = theory::R;
const H: f64 = 0.5 * theory::L;

/// The pair constants of two rods of material `m`, frictionless and elastic.
fn constants(m: Mat) -> PairConstants {
    let mut set = MaterialSet::new();
    let id = set
        .insert("m", Material::new(m.e, m.nu, m.rho).unwrap())
        .unwrap();
    set.set_default_pair(PairProperties::new(0.0, 1.0)).unwrap();
    set.constants_table(rapier_rods::contact::ContactEnd::NonTensile)[id.0 * set.len() + id.0]
}

/// Rod B of the configuration (u, θ, δ), or `None` if B cannot touch A there: centre at
/// (u, 0, z), axis turned by θ about z, at the height z where the axes are 2r - δ apart. Both
/// axes lie in horizontal planes, so their distance is `sqrt(z² + g²)` with `g` the gap of
/// their projections ([`projected_gap`]): z in closed form, not through the crate's segment
/// routine, so that what overlaps is decided apart from the code under test.
fn rod_b(u: f64, theta: f64, delta: f64) -> Option<RodAxis> {
    let target = 2.0 * R - delta;
    let gap = projected_gap(u, theta);
    if gap > target {
        return None;
    }
    Some(RodAxis {
        center: Vector::new(u, 0.0, (target * target - gap * gap).sqrt()),
        axis: Vector::new(theta.cos(), theta.sin(), 0.0),
        half_length: H,
        radius: R,
    })
}

/// The distance (m) between the projections onto the xy-plane of A's axis, `(s, 0)` for
/// `|s| <= h`, and B's, `(u, 0) + t (cos θ, sin θ)` for `|t| <= h`: 0 where they meet (B's
/// line crosses A's only at t = 0, i.e. at `(u, 0)`, unless the two are one line), else the
/// nearest of the four ends to the other segment.
fn projected_gap(u: f64, theta: f64) -> f64 {
    let (c, s) = (theta.cos(), theta.sin());
    let meet = if s == 0.0 {
        u.abs() <= 2.0 * H
    } else {
        u.abs() <= H
    };
    if meet {
        return 0.0;
    }
    let to_a = |x: f64, y: f64| (x - x.clamp(-H, H)).hypot(y);
    let to_b = |x: f64, y: f64| {
        let t = ((x - u) * c + y * s).clamp(-H, H);
        (x - u - t * c).hypot(y - t * s)
    };
    [
        to_a(u - H * c, -H * s),
        to_a(u + H * c, H * s),
        to_b(-H, 0.0),
        to_b(H, 0.0),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

/// The crate's normal force (N) at configuration (u, θ, δ), 0 where B cannot touch.
fn force(c: &PairConstants, junctions: Junctions, u: f64, theta: f64, delta: f64) -> f64 {
    touching_force(c, junctions, u, theta, delta).unwrap_or(0.0)
}

/// The crate's normal force (N) at configuration (u, θ, δ) where B overlaps A by δ (0 if
/// the crate finds no contact or no force there: a lost contact); `None` where B cannot touch.
fn touching_force(
    c: &PairConstants,
    junctions: Junctions,
    u: f64,
    theta: f64,
    delta: f64,
) -> Option<f64> {
    let b = rod_b(u, theta, delta)?;
    let a = RodAxis {
        center: Vector::ZERO,
        axis: Vector::X,
        half_length: H,
        radius: R,
    };
    let law = LineLaw::default();
    let Some(contact) = rod_rod_contact(
        &a,
        &b,
        junctions,
        line_fit_half_width(0.5 * R, c.e_star, law),
    ) else {
        return Some(0.0);
    };
    let body = |p: Vector| Kinematics {
        inv_mass: 1.0,
        ..Kinematics::immovable(p)
    };
    let settings = LawSettings {
        line_law: law,
        junctions,
        dt: 1e-7,
    };
    contact_forces(
        &contact,
        &body(a.center),
        &body(b.center),
        c,
        &settings,
        None,
        &mut ContactState::default(),
    )
    .map_or(Some(0.0), |f| Some(f.normal_force))
}

/// Largest ratio of neighbouring positive values of `f` over [lo, hi], from `n` samples
/// refined where neighbours differ by more than 2% until they are closer than `finest`
/// (absolute); with the parameter where it occurs.
fn worst_ratio(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64, n: usize, finest: f64) -> (f64, f64) {
    let xs: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    let fs: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
    let mut worst = (1.0f64, lo);
    for i in 0..n {
        refine(
            f,
            (xs[i], fs[i]),
            (xs[i + 1], fs[i + 1]),
            finest,
            &mut worst,
        );
    }
    worst
}

fn refine(
    f: &dyn Fn(f64) -> f64,
    a: (f64, f64),
    b: (f64, f64),
    finest: f64,
    worst: &mut (f64, f64),
) {
    if a.1 <= 0.0 || b.1 <= 0.0 {
        // touching starts or ends here: not a neighbour pair of forces
        if (b.0 - a.0) > finest && (a.1 > 0.0 || b.1 > 0.0) {
            let m = 0.5 * (a.0 + b.0);
            let fm = (m, f(m));
            refine(f, a, fm, finest, worst);
            refine(f, fm, b, finest, worst);
        }
        return;
    }
    let ratio = (a.1 / b.1).max(b.1 / a.1);
    if ratio > 1.02 && (b.0 - a.0) > finest {
        let m = 0.5 * (a.0 + b.0);
        let fm = (m, f(m));
        refine(f, a, fm, finest, worst);
        refine(f, fm, b, finest, worst);
    } else if ratio > worst.0 {
        *worst = (ratio, 0.5 * (a.0 + b.0));
    }
}

/// The paper's own largest junction ratio at angle `theta` (rad): eq 14 / eq 11 above the
/// parallel regime, and eq 11 / eq 10, as printed (equal rods, one material; the material
/// cancels).
fn paper_junction_ratio(theta: f64) -> f64 {
    let m = BRASS;
    let (k10, k11) = (theory::eq10_k(R, m), theory::eq11_k(R, m));
    let crossed = if theta > 0.0 {
        let k14 = theory::eq14_k(R, m, theta);
        (k14 / k11).max(k11 / k14)
    } else {
        1.0
    };
    crossed.max(k11 / k10)
}

/// The bound on a jump of the paper's switches at angle `theta` (rad): 5% over the paper's
/// own law ratio there.
fn paper_bound(theta: f64) -> f64 {
    1.05 * paper_junction_ratio(theta)
}

/// The total normal force (N) of a rod lying horizontally over the edge of a box: the box's top
/// face is z = 0 for x <= 0 (the edge along y at x = 0), the rod's axis at angle `phi` (rad) to
/// x, its centre at x = u, lowered until its deepest point is `delta` into the box; 0 if it
/// cannot touch. Summed over every face, edge and vertex of the box, as the pipeline does.
fn wall_force(c: &PairConstants, u: f64, phi: f64, delta: f64) -> f64 {
    touching_wall_force(c, u, phi, delta).unwrap_or(0.0)
}

/// [`wall_force`] where the rod is `delta` into the box (0 there if the crate gives no
/// force: a lost contact); `None` where it cannot touch.
fn touching_wall_force(c: &PairConstants, u: f64, phi: f64, delta: f64) -> Option<f64> {
    let half = (phi.cos() * H).abs();
    let x_min = u - half;
    let reach = R - delta;
    let z = if x_min <= 0.0 {
        reach
    } else if x_min < reach {
        (reach * reach - x_min * x_min).sqrt()
    } else {
        return None;
    };
    let rod = RodAxis {
        center: Vector::new(u, 0.0, z),
        axis: Vector::new(phi.cos(), phi.sin(), 0.0),
        half_length: H,
        radius: R,
    };
    let geometry = rapier_rods::wall::WallGeometry::cuboid(Vector::new(0.5, 0.5, 0.05));
    let pose = Pose::from_translation(Vector::new(-0.5, 0.0, -0.05));
    let local = rapier_rods::neighbors::to_local(&rod, &pose, 0.0);
    let law = LineLaw::default();
    let width = line_fit_half_width(R, c.e_star, law);
    let settings = LawSettings {
        line_law: law,
        junctions: Junctions::Blended,
        dt: 1e-7,
    };
    let body = Kinematics {
        inv_mass: 1.0,
        ..Kinematics::immovable(rod.center)
    };
    let wall = Kinematics::immovable(pose.translation);
    let mut total = Vector::ZERO;
    for feature in geometry.features() {
        let Some(contact) = geometry.contact(feature, &local, width) else {
            continue;
        };
        let contact = contact.transformed(&pose);
        if let Some(f) = contact_forces(
            &contact,
            &body,
            &wall,
            c,
            &settings,
            None,
            &mut ContactState::default(),
        ) {
            total += f.normal * f.normal_force;
        }
    }
    Some(total.length())
}

/// Rows of a rod sliding off a box's edge at several angles to it.
fn wall_rows(rep: &mut CaseReport, ctx: &Ctx, table: &mut String) {
    let deltas: &[f64] = if ctx.fast {
        &[1e-7]
    } else {
        &[1e-8, 1e-7, 1e-6]
    };
    let phis = [0.0f64, 30.0, 60.0, 85.0, 89.0, 90.0];
    for (name, m, wall) in [
        ("brass", BRASS, theory::ABS),
        ("acrylic", ACRYLIC, theory::ABS),
    ] {
        let c = wall_constants(m, wall);
        for &delta in deltas {
            let reference = theory::eq4_k(
                2.0 * H,
                R,
                theory::compliance(m) + theory::compliance(wall),
                theory::MAX_LINE_LOAD,
            )
            .0 * delta
                + 2.0 * theory::eq9_k(R, m, wall) * delta.powf(1.5);
            let (mut worst, mut largest) = ((1.0f64, 0.0f64, 0.0f64), 0.0f64);
            // grid points where the rod is δ into the box and the crate gives no force
            let (mut lost, mut overlapping) = (0usize, 0usize);
            for &phi in &phis {
                let phi = phi.to_radians();
                let f = |u: f64| wall_force(&c, u, phi, delta);
                let (lo, hi) = (-0.1, H + R);
                let (ratio, at) = worst_ratio(&f, lo, hi, 300, 1e-8);
                if ratio > worst.0 {
                    worst = (ratio, at, phi);
                }
                for i in 0..=300 {
                    let u = lo + (hi - lo) * i as f64 / 300.0;
                    if let Some(f) = touching_wall_force(&c, u, phi, delta) {
                        overlapping += 1;
                        lost += usize::from(f <= 0.0);
                        largest = largest.max(f);
                    }
                }
            }
            let label = format!("{name} rod over an ABS box edge, δ = {delta:e} m");
            rep.push(
                Row::new(
                    format!(
                        "{label}: configurations of the offset grid with the rod in the box and no force (of {overlapping})"
                    ),
                    lost as f64,
                    0.0,
                    Check::AtMost,
                )
                .src("a body that overlaps a wall is pushed out"),
            );
            rep.push(
                Row::new(
                    format!("{label}: largest neighbour ratio along the offset"),
                    worst.0,
                    1.1,
                    Check::AtMost,
                )
                .src("a continuous force"),
            );
            rep.push(
                Row::new(
                    format!("{label}: largest force / flat rod on the face"),
                    largest / reference,
                    1.0 + 1e-6,
                    Check::AtMost,
                )
                .src("eq 4 over L plus two caps of eq 9, by hand"),
            );
            table.push_str(&format!(
                "| {name} on ABS, box edge | {delta:e} | - | {} | u = {} mm, φ = {}° | - | {} |\n",
                num(worst.0),
                num(worst.1 * 1e3),
                num(worst.2.to_degrees()),
                num(largest / reference)
            ));
        }
    }
}

/// The pair constants of a rod of `rod` on a wall of `wall`, frictionless and elastic.
fn wall_constants(rod: Mat, wall: Mat) -> PairConstants {
    let mut set = MaterialSet::new();
    let a = set
        .insert("rod", Material::new(rod.e, rod.nu, rod.rho).unwrap())
        .unwrap();
    let b = set
        .insert("wall", Material::new(wall.e, wall.nu, wall.rho).unwrap())
        .unwrap();
    set.set_default_pair(PairProperties::new(0.0, 1.0)).unwrap();
    set.constants_table(rapier_rods::contact::ContactEnd::NonTensile)[a.0 * set.len() + b.0]
}

/// Runs the case.
pub fn run(ctx: &Ctx) -> CaseReport {
    let mut rep = CaseReport::new(
        "force_map",
        "Two rods over configuration space (offset along the axes, crossing angle, overlap): force jumps and the largest force",
    );
    let deg = |d: f64| d.to_radians();
    let (deltas, thetas, mats): (Vec<f64>, Vec<f64>, Vec<(&str, Mat)>) = if ctx.fast {
        (
            vec![1e-8, 1e-6],
            [0.0, 1e-5, 1e-3, 0.03, 1.0, 30.0, 90.0].map(deg).to_vec(),
            vec![("brass", BRASS), ("acrylic", ACRYLIC)],
        )
    } else {
        (
            vec![1e-9, 1e-8, 1e-7, 1e-6, 1e-5],
            [
                0.0, 1e-6, 1e-5, 1e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0,
                45.0, 60.0, 75.0, 90.0,
            ]
            .map(deg)
            .to_vec(),
            vec![("brass", BRASS), ("acrylic", ACRYLIC)],
        )
    };
    let u_max = 2.0 * H + 2.0 * R;
    let n_u = if ctx.fast { 150 } else { 400 };
    let mut table = String::from(
        "Largest neighbour ratio (along u, refined to 10 nm; along θ, refined to 1e-6 of θ) and \
         largest force over the full-length line law (eq 13), per material, overlap and junction \
         mode:\n\n| material | δ (m) | junctions | ratio along u | at | ratio along θ | largest F / F_line(L) |\n\
         |---|---:|---|---:|---|---:|---:|\n",
    );
    for (name, m) in &mats {
        let c = constants(*m);
        for &delta in &deltas {
            let line_full = theory::eq13_k(2.0 * H, R, *m, theory::MAX_LINE_LOAD).0 * delta;
            for junctions in [Junctions::Blended, Junctions::Paper] {
                let mut worst_u = (1.0f64, 0.0, 0.0);
                // under the paper's switches: the jump furthest above its own angle's bound,
                // (jump / bound, jump, θ), each angle judged against its bound
                let judged = |ratio: f64, theta: f64| ratio / paper_bound(theta);
                let mut worst_u_judged = (0.0f64, 1.0f64, 0.0);
                let mut largest = 0.0f64;
                // grid points where B overlaps A by δ and yet the crate gives no force: the
                // worst jump of all (to zero), which the neighbour ratios below skip
                let (mut lost, mut overlapping) = (0usize, 0usize);
                for &theta in &thetas {
                    let f = |u: f64| force(&c, junctions, u, theta, delta);
                    let (ratio, at) = worst_ratio(&f, 0.0, u_max, n_u, 1e-8);
                    if ratio > worst_u.0 {
                        worst_u = (ratio, at, theta);
                    }
                    if judged(ratio, theta) > worst_u_judged.0 {
                        worst_u_judged = (judged(ratio, theta), ratio, theta);
                    }
                    for i in 0..=n_u {
                        let u = u_max * i as f64 / n_u as f64;
                        if let Some(f) = touching_force(&c, junctions, u, theta, delta) {
                            overlapping += 1;
                            lost += usize::from(f <= 0.0);
                            largest = largest.max(f);
                        }
                    }
                }
                // along θ, at offsets of full overlap, partial overlap, near and at end
                // alignment and past it
                let mut worst_t = (1.0f64, 0.0);
                let mut worst_t_judged = (0.0f64, 1.0f64, 0.0);
                for u in [0.0, H, 2.0 * H - 1e-5, 2.0 * H - 1e-7, 2.0 * H + 0.5 * R] {
                    let f = |t: f64| force(&c, junctions, u, t, delta);
                    // in log θ from 1e-7 rad to 90°, refined in relative steps of 1e-6
                    let g = |x: f64| f(x.exp());
                    let (ratio, at) = worst_ratio(&g, (1e-7f64).ln(), deg(90.0).ln(), 200, 1e-6);
                    let mut jumps = vec![(ratio, at.exp())];
                    let (f0, f1) = (f(0.0), f(1e-7));
                    if f0 > 0.0 && f1 > 0.0 {
                        jumps.push(((f0 / f1).max(f1 / f0), 0.0));
                    }
                    for (ratio, theta) in jumps {
                        if ratio > worst_t.0 {
                            worst_t = (ratio, theta);
                        }
                        if judged(ratio, theta) > worst_t_judged.0 {
                            worst_t_judged = (judged(ratio, theta), ratio, theta);
                        }
                    }
                }
                let label = format!("{name}, δ = {delta:e} m, {junctions:?}");
                rep.push(
                    Row::new(
                        format!(
                            "{label}: configurations of the u grid with B overlapping A and no force (of {overlapping})"
                        ),
                        lost as f64,
                        0.0,
                        Check::AtMost,
                    )
                    .src("two bodies that overlap push each other apart"),
                );
                match junctions {
                    Junctions::Blended => {
                        for (dir, ratio) in [("u", worst_u.0), ("θ", worst_t.0)] {
                            rep.push(
                                Row::new(
                                    format!("{label}: largest neighbour ratio along {dir}"),
                                    ratio,
                                    1.1,
                                    Check::AtMost,
                                )
                                .src("a continuous force"),
                            );
                        }
                    }
                    Junctions::Paper => {
                        // the jumps are at most the paper's own law ratios at the angle where
                        // they occur (eq 14 against eq 11 where a crossing reaches a cap; the
                        // parallel switch jumps less)
                        // every angle's worst jump is judged against that angle's bound;
                        // the row shows the one furthest above (or least below) its own
                        for (dir, (_, ratio, theta)) in
                            [("u", worst_u_judged), ("θ", worst_t_judged)]
                        {
                            rep.push(
                                Row::new(
                                    format!(
                                        "{label}: the jump along {dir} nearest its angle's bound (at θ = {}°)",
                                        num(theta.to_degrees())
                                    ),
                                    ratio,
                                    paper_bound(theta),
                                    Check::AtMost,
                                )
                                .src(
                                    "1.05 × eq 14 / eq 11 (or eq 11 / eq 10) as printed, at that θ",
                                ),
                            );
                        }
                    }
                }
                rep.push(
                    Row::new(
                        format!("{label}: largest force / full-length line law"),
                        largest / line_full,
                        1.0 + 1e-6,
                        Check::AtMost,
                    )
                    .src("eq 13 over L, fitted slope by hand"),
                );
                table.push_str(&format!(
                    "| {name} | {delta:e} | {junctions:?} | {} | u = {} mm, θ = {}° | {} | {} |\n",
                    num(worst_u.0),
                    num(worst_u.1 * 1e3),
                    num(worst_u.2.to_degrees()),
                    num(worst_t.0),
                    num(largest / line_full)
                ));
            }
        }
    }
    wall_rows(&mut rep, ctx, &mut table);
    rep.notes.push(table);
    rep.notes.push(
        "Under the paper's switches a contact whose closest point leaves a cylinder changes law \
         by eq 14 / eq 11 at its crossing angle: 1.18 at 90°, about 25 at 1°, and without \
         bound as the angle closes (until the parallel regime takes over). The blended \
         junctions spread the same change over the contact patch."
            .to_string(),
    );
    if ctx.out.is_some() {
        let c = constants(BRASS);
        let delta = 1e-7;
        let mut panels = Vec::new();
        for junctions in [Junctions::Blended, Junctions::Paper] {
            let mut s = Vec::new();
            for (i, d) in [0.0, 1e-3, 0.1, 1.0, 90.0].into_iter().enumerate() {
                let pts: Vec<(f64, f64)> = (0..=1200)
                    .filter_map(|k| {
                        let u = u_max * k as f64 / 1200.0;
                        let f = force(&c, junctions, u, deg(d), delta);
                        (f > 0.0).then(|| (u * 1e3, f.log10()))
                    })
                    .collect();
                s.push(series(&format!("θ = {d}°"), i, false, pts));
            }
            panels.push((format!("{junctions:?} junctions"), s));
        }
        rep.panels(
            ctx,
            "force_map.png",
            "Normal force of two brass rods (r = 1.98 mm, L = 117.04 mm) at overlap δ = 1e-7 m against the offset u of B along A's axis (u = L: end-aligned), for five crossing angles; blended junctions and the paper's switches.",
            (
                "Two rods at δ = 1e-7 m: force against offset and angle",
                "offset u of B along A (mm)",
                "log10 F (F in N)",
            ),
            &panels,
        );
    }
    rep
}
