//! What each inserted rod is: radius, length, material, orientation and velocities, fixed or
//! drawn from a distribution, and how they are drawn from the rod's own random stream.
//!
//! **Order of the draws** (part of the seed's contract: changing it changes every packing):
//! radius, length, material, axis, then three Gaussian velocity deviations (only when
//! `velocity_spread > 0`). Fixed quantities (and a material choice of one name) draw
//! nothing. Uniform numbers in `[0, 1)` are rand's `f64` standard (53 random bits);
//! Gaussians are rand_distr's `StandardNormal`.

use crate::contact::geometry::any_perpendicular;
use crate::error::DemError;
use crate::material::{MaterialId, MaterialSet};
use crate::rod::RodShape;
use rand::Rng;
use rand_distr::StandardNormal;
use rapier3d_f64::math::Vector;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A length: a number (fixed), `{"uniform": {"min": a, "max": b}}` (uniform in `[a, b)`), or
/// `{"choice": {"values": [..], "weights": [..]}}` (one of the values, with probabilities
/// proportional to the weights; weights absent: equal).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Draw {
    /// The same value for every rod.
    Fixed(f64),
    /// Drawn per rod.
    Drawn(DrawnNumber),
}

/// A number drawn per rod.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DrawnNumber {
    /// Uniform in `[min, max)`.
    Uniform {
        /// Lower end.
        min: f64,
        /// Upper end, >= min.
        max: f64,
    },
    /// One of `values`, with probability proportional to `weights`.
    Choice {
        /// The values.
        values: Vec<f64>,
        /// Weights, >= 0, not all zero; absent: equal.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        weights: Option<Vec<f64>>,
    },
}

impl<'de> Deserialize<'de> for Draw {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Draw;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a number, {\"uniform\": {\"min\", \"max\"}} or {\"choice\": {\"values\", \"weights\"}}",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Draw, E> {
                Ok(Draw::Fixed(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Draw, E> {
                Ok(Draw::Fixed(v as f64))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Draw, E> {
                Ok(Draw::Fixed(v as f64))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Draw, A::Error> {
                DrawnNumber::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(Draw::Drawn)
            }
        }
        d.deserialize_any(V)
    }
}

/// A material: a name (every rod), or `{"choice": {"values": ["a", "b"], "weights": [..]}}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum MaterialDraw {
    /// Every rod of this material.
    Fixed(String),
    /// Drawn per rod.
    Drawn(DrawnMaterial),
}

/// A material drawn per rod.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DrawnMaterial {
    /// One of `values`, with probability proportional to `weights`.
    Choice {
        /// Material names.
        values: Vec<String>,
        /// Weights, >= 0, not all zero; absent: equal.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        weights: Option<Vec<f64>>,
    },
}

impl<'de> Deserialize<'de> for MaterialDraw {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MaterialDraw;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a material name or {\"choice\": {\"values\", \"weights\"}}")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MaterialDraw, E> {
                Ok(MaterialDraw::Fixed(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MaterialDraw, A::Error> {
                DrawnMaterial::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(MaterialDraw::Drawn)
            }
        }
        d.deserialize_any(V)
    }
}

/// How rod axes are drawn (a rod and its reverse are the same rod):
///
/// - `"isotropic"` (default): uniform on the sphere, as three standard Gaussians normalised
///   (the Gaussian is rotation invariant, so the direction is uniform);
/// - `{"fixed": {"axis": [x, y, z]}}`: every rod along `axis`;
/// - `{"cone": {"axis": [..], "max_angle_deg": a}}`: uniform on the spherical cap within `a`
///   of `axis` (cos θ uniform in `[cos a, 1]`, azimuth uniform), 0 < a <= 180;
/// - `{"von_mises_fisher": {"axis": [..], "kappa": k}}`: density ∝ exp(k cos θ) on the
///   sphere, k > 0, drawn exactly by inverting its CDF: cos θ = 1 + ln(ξ + (1 - ξ) e^(-2k))/k.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum OrientationSpec {
    /// Uniform on the sphere.
    #[default]
    Isotropic,
    /// Along one axis.
    Fixed {
        /// The axis (any length).
        axis: [f64; 3],
    },
    /// Uniform within a cone.
    Cone {
        /// The cone's axis (any length).
        axis: [f64; 3],
        /// Half opening angle (degrees).
        max_angle_deg: f64,
    },
    /// Von Mises–Fisher about an axis.
    VonMisesFisher {
        /// The mean axis (any length).
        axis: [f64; 3],
        /// Concentration (dimensionless); the mean angle is about 1/sqrt(k) for large k.
        kappa: f64,
    },
}

/// The rods of an insertion, as written in scene files. Defaults: `orientation`
/// `"isotropic"`, velocities zero, `velocity_spread` 0, `fixed` false.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RodsSpec {
    /// Radius r (m), > 0.
    pub radius: Draw,
    /// Cylinder length L (m), >= 0 (0: spheres).
    pub length: Draw,
    /// Material, by name in the scene's materials.
    pub material: MaterialDraw,
    /// Axis distribution.
    #[serde(default)]
    pub orientation: OrientationSpec,
    /// Mean initial velocity (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Standard deviation (m/s) of an independent Gaussian added to each velocity component
    /// (an isotropic Maxwellian spread about `velocity`); 0: none.
    #[serde(default)]
    pub velocity_spread: f64,
    /// Initial angular velocity (rad/s).
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// Whether the rods are fixed in place.
    #[serde(default)]
    pub fixed: bool,
}

/// A checked number distribution.
#[derive(Clone, Debug, PartialEq)]
enum Number {
    Fixed(f64),
    Uniform(f64, f64),
    Choice(Vec<f64>, Weights),
}

/// Cumulative weights, last = total.
#[derive(Clone, Debug, PartialEq)]
struct Weights(Vec<f64>);

impl Weights {
    fn new(weights: Option<&[f64]>, n: usize, what: &str) -> Result<Self, DemError> {
        if n == 0 {
            return Err(DemError::invalid(
                format!("{what}.values"),
                "[]",
                "must list at least one value",
            ));
        }
        let w: Vec<f64> = match weights {
            None => vec![1.0; n],
            Some(w) => {
                if w.len() != n {
                    return Err(DemError::invalid(
                        format!("{what}.weights"),
                        format!("{w:?}"),
                        &format!("must give one weight per value ({n})"),
                    ));
                }
                if let Some(bad) = w.iter().find(|x| !(**x >= 0.0 && x.is_finite())) {
                    return Err(DemError::invalid(
                        format!("{what}.weights"),
                        bad,
                        "must be >= 0 and finite",
                    ));
                }
                w.to_vec()
            }
        };
        let mut cum = Vec::with_capacity(n);
        let mut total = 0.0;
        for x in w {
            total += x;
            cum.push(total);
        }
        if total.is_nan() || total <= 0.0 {
            return Err(DemError::invalid(
                format!("{what}.weights"),
                "all zero",
                "must not all be zero",
            ));
        }
        Ok(Weights(cum))
    }

    fn pick(&self, u: f64) -> usize {
        let target = u * self.0[self.0.len() - 1];
        // first cumulative weight above the target; a zero weight is never picked
        self.0
            .partition_point(|c| *c <= target)
            .min(self.0.len() - 1)
    }
}

impl Number {
    fn resolve(d: &Draw, what: &str, positive: bool) -> Result<Number, DemError> {
        let check = |v: f64, field: &str| {
            let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
            if ok {
                Ok(v)
            } else {
                Err(DemError::invalid(
                    field.to_string(),
                    v,
                    if positive {
                        "must be a positive length in metres"
                    } else {
                        "must be a length >= 0 in metres"
                    },
                ))
            }
        };
        Ok(match d {
            Draw::Fixed(v) => Number::Fixed(check(*v, what)?),
            Draw::Drawn(DrawnNumber::Uniform { min, max }) => {
                let lo = check(*min, &format!("{what}.uniform.min"))?;
                let hi = check(*max, &format!("{what}.uniform.max"))?;
                if hi < lo {
                    return Err(DemError::invalid(
                        format!("{what}.uniform.max"),
                        hi,
                        &format!("must be >= min = {lo}"),
                    ));
                }
                Number::Uniform(lo, hi)
            }
            Draw::Drawn(DrawnNumber::Choice { values, weights }) => {
                let w = format!("{what}.choice");
                for (i, v) in values.iter().enumerate() {
                    check(*v, &format!("{w}.values[{i}]"))?;
                }
                Number::Choice(
                    values.clone(),
                    Weights::new(weights.as_deref(), values.len(), &w)?,
                )
            }
        })
    }

    fn largest(&self) -> f64 {
        match self {
            Number::Fixed(v) => *v,
            Number::Uniform(_, hi) => *hi,
            Number::Choice(v, _) => v.iter().copied().fold(0.0, f64::max),
        }
    }

    fn smallest(&self) -> f64 {
        match self {
            Number::Fixed(v) => *v,
            Number::Uniform(lo, _) => *lo,
            Number::Choice(v, _) => v.iter().copied().fold(f64::INFINITY, f64::min),
        }
    }

    fn draw(&self, rng: &mut impl Rng) -> f64 {
        match self {
            Number::Fixed(v) => *v,
            Number::Uniform(lo, hi) => lo + (hi - lo) * rng.random::<f64>(),
            Number::Choice(v, w) => v[w.pick(rng.random::<f64>())],
        }
    }
}

/// A checked axis distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Orientation {
    Isotropic,
    Fixed(Vector),
    /// Mean axis, its two perpendiculars, and cos of the half angle.
    Cone(Vector, Vector, Vector, f64),
    /// Mean axis, perpendiculars, kappa.
    VonMisesFisher(Vector, Vector, Vector, f64),
}

fn unit_axis(a: [f64; 3], what: &str) -> Result<Vector, DemError> {
    let v = Vector::new(a[0], a[1], a[2]);
    let n = v.length();
    if !(n > 0.0 && n.is_finite()) {
        return Err(DemError::invalid(
            format!("{what}.axis"),
            format!("{a:?}"),
            "must be a finite non-zero direction",
        ));
    }
    Ok(v / n)
}

fn frame(a: Vector) -> (Vector, Vector, Vector) {
    let e1 = any_perpendicular(a);
    (a, e1, a.cross(e1))
}

impl Orientation {
    fn resolve(o: &OrientationSpec, what: &str) -> Result<Orientation, DemError> {
        Ok(match *o {
            OrientationSpec::Isotropic => Orientation::Isotropic,
            OrientationSpec::Fixed { axis } => {
                Orientation::Fixed(unit_axis(axis, &format!("{what}.fixed"))?)
            }
            OrientationSpec::Cone {
                axis,
                max_angle_deg,
            } => {
                if !(max_angle_deg > 0.0 && max_angle_deg <= 180.0) {
                    return Err(DemError::invalid(
                        format!("{what}.cone.max_angle_deg"),
                        max_angle_deg,
                        "must be in (0, 180] degrees",
                    ));
                }
                let (a, e1, e2) = frame(unit_axis(axis, &format!("{what}.cone"))?);
                Orientation::Cone(a, e1, e2, max_angle_deg.to_radians().cos())
            }
            OrientationSpec::VonMisesFisher { axis, kappa } => {
                if !(kappa > 0.0 && kappa.is_finite()) {
                    return Err(DemError::invalid(
                        format!("{what}.von_mises_fisher.kappa"),
                        kappa,
                        "must be > 0",
                    ));
                }
                let (a, e1, e2) = frame(unit_axis(axis, &format!("{what}.von_mises_fisher"))?);
                Orientation::VonMisesFisher(a, e1, e2, kappa)
            }
        })
    }

    fn draw(&self, rng: &mut impl Rng) -> Vector {
        let about = |a: Vector, e1: Vector, e2: Vector, cos: f64, rng: &mut dyn FnMut() -> f64| {
            let sin = (1.0 - cos * cos).max(0.0).sqrt();
            let phi = std::f64::consts::TAU * rng();
            a * cos + (e1 * phi.cos() + e2 * phi.sin()) * sin
        };
        match *self {
            Orientation::Isotropic => loop {
                let v = Vector::new(
                    rng.sample(StandardNormal),
                    rng.sample(StandardNormal),
                    rng.sample(StandardNormal),
                );
                let n2 = v.length_squared();
                // A vector this short has a direction ruined by rounding (probability ~1e-30).
                if n2 > 1e-20 {
                    break v / n2.sqrt();
                }
            },
            Orientation::Fixed(a) => a,
            Orientation::Cone(a, e1, e2, cos_max) => {
                let cos = 1.0 - rng.random::<f64>() * (1.0 - cos_max);
                about(a, e1, e2, cos, &mut || rng.random::<f64>())
            }
            Orientation::VonMisesFisher(a, e1, e2, k) => {
                // ξ in (0, 1] so the logarithm stays finite.
                let xi = 1.0 - rng.random::<f64>();
                let cos = (1.0 + (xi + (1.0 - xi) * (-2.0 * k).exp()).ln() / k).clamp(-1.0, 1.0);
                about(a, e1, e2, cos, &mut || rng.random::<f64>())
            }
        }
    }
}

/// One drawn rod, before it has a place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawnRod {
    /// Shape.
    pub shape: RodShape,
    /// Material.
    pub material: MaterialId,
    /// Unit axis.
    pub axis: Vector,
    /// Initial velocity (m/s).
    pub linvel: Vector,
    /// Initial angular velocity (rad/s).
    pub angvel: Vector,
}

/// The checked rod distribution of an insertion.
#[derive(Clone, Debug, PartialEq)]
pub struct RodDistribution {
    radius: Number,
    length: Number,
    materials: Vec<MaterialId>,
    material_weights: Weights,
    orientation: Orientation,
    velocity: Vector,
    velocity_spread: f64,
    angvel: Vector,
    /// Whether the rods are fixed.
    pub fixed: bool,
}

impl RodsSpec {
    /// The checked distribution, with the materials looked up in `materials`; field names
    /// start with `what`.
    pub fn resolve(
        &self,
        materials: &MaterialSet,
        what: &str,
    ) -> Result<RodDistribution, DemError> {
        let known = || {
            (0..materials.len())
                .map(|i| materials.name_of(MaterialId(i)).to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let lookup = |name: &str, field: String| {
            materials.id(name).ok_or_else(|| {
                DemError::unknown(
                    field,
                    name,
                    &format!("unknown material (known: {})", known()),
                )
            })
        };
        let (ids, weights) = match &self.material {
            MaterialDraw::Fixed(name) => (
                vec![lookup(name, format!("{what}.material"))?],
                Weights(vec![1.0]),
            ),
            MaterialDraw::Drawn(DrawnMaterial::Choice { values, weights }) => {
                let w = format!("{what}.material.choice");
                let ids = values
                    .iter()
                    .enumerate()
                    .map(|(i, n)| lookup(n, format!("{w}.values[{i}]")))
                    .collect::<Result<Vec<_>, _>>()?;
                (ids, Weights::new(weights.as_deref(), values.len(), &w)?)
            }
        };
        let vec3 = |a: [f64; 3], name: &str| {
            if a.iter().all(|x| x.is_finite()) {
                Ok(Vector::new(a[0], a[1], a[2]))
            } else {
                Err(DemError::invalid(
                    format!("{what}.{name}"),
                    format!("{a:?}"),
                    "must be three finite numbers",
                ))
            }
        };
        if !(self.velocity_spread >= 0.0 && self.velocity_spread.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.velocity_spread"),
                self.velocity_spread,
                "must be a speed >= 0 in m/s",
            ));
        }
        Ok(RodDistribution {
            radius: Number::resolve(&self.radius, &format!("{what}.radius"), true)?,
            length: Number::resolve(&self.length, &format!("{what}.length"), false)?,
            materials: ids,
            material_weights: weights,
            orientation: Orientation::resolve(&self.orientation, &format!("{what}.orientation"))?,
            velocity: vec3(self.velocity, "velocity")?,
            velocity_spread: self.velocity_spread,
            angvel: vec3(self.angular_velocity, "angular_velocity")?,
            fixed: self.fixed,
        })
    }
}

impl RodDistribution {
    /// The largest rod this distribution can draw.
    pub fn largest(&self) -> RodShape {
        RodShape {
            radius: self.radius.largest(),
            length: self.length.largest(),
        }
    }

    /// The smallest and largest radius and length this distribution can draw, crossed, with
    /// each of its materials: the kinds whose contacts bound the time step (every contact time
    /// is monotonic in r and in L, see [`crate::RodWorld::time_step_report`]).
    pub fn corner_kinds(&self) -> Vec<(RodShape, MaterialId)> {
        let (r0, r1) = (self.radius.smallest(), self.radius.largest());
        let (l0, l1) = (self.length.smallest(), self.length.largest());
        let mut out = Vec::new();
        for &m in &self.materials {
            for (radius, length) in [(r0, l0), (r0, l1), (r1, l0), (r1, l1)] {
                let kind = (RodShape { radius, length }, m);
                if !out.contains(&kind) {
                    out.push(kind);
                }
            }
        }
        out
    }

    /// Draws one rod's properties (the order is in the module doc).
    pub fn draw(&self, rng: &mut impl Rng) -> DrawnRod {
        let radius = self.radius.draw(rng);
        let length = self.length.draw(rng);
        let material = if self.materials.len() == 1 {
            self.materials[0]
        } else {
            self.materials[self.material_weights.pick(rng.random::<f64>())]
        };
        let axis = self.orientation.draw(rng);
        let mut linvel = self.velocity;
        if self.velocity_spread > 0.0 {
            let g = Vector::new(
                rng.sample(StandardNormal),
                rng.sample(StandardNormal),
                rng.sample(StandardNormal),
            );
            linvel += g * self.velocity_spread;
        }
        DrawnRod {
            shape: RodShape { radius, length },
            material,
            axis,
            linvel,
            angvel: self.angvel,
        }
    }

    /// A new axis for a rod whose drawn one cannot fit the region.
    pub fn redraw_axis(&self, rng: &mut impl Rng) -> Vector {
        self.orientation.draw(rng)
    }
}
