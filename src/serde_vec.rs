//! Serde for rapier's vectors as `[x, y, z]` arrays (rapier's own serde support is left off,
//! so that an app depending on rapier-rods does not compile rapier's serialisation code).

use rapier3d_f64::math::Vector;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Serialises a vector as `[x, y, z]`.
pub fn serialize<S: Serializer>(v: &Vector, s: S) -> Result<S::Ok, S::Error> {
    v.to_array().serialize(s)
}

/// Deserialises a vector from `[x, y, z]`.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector, D::Error> {
    <[f64; 3]>::deserialize(d).map(Vector::from_array)
}
