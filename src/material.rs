//! Materials (Table 1) and the per-pair contact properties that Table 1 does not give:
//! friction and restitution.

use crate::contact::damping::{
    eq6_damping_ratio, hertz_damping_alpha, linear_damping_ratio, ContactEnd,
};
use crate::contact::rolling::DEFAULT_ROLLING_DAMPING;
use crate::contact::stiffness::effective_modulus;
use crate::contact::{PairConstants, TangentialModel};
use crate::error::DemError;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// An elastic material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Young's modulus E (Pa).
    pub young_modulus: f64,
    /// Poisson's ratio ν, in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
}

impl Material {
    /// Acrylic resin (PMMA), Table 1: E = 3.14 GPa, ν = 0.35. Density 1190 kg/m³, the
    /// handbook value of cast PMMA (1.17-1.20 g/cm³; Callister & Rethwisch, *Materials Science
    /// and Engineering*, App. B).
    pub const ACRYLIC: Material = Material {
        young_modulus: 3.14e9,
        poisson_ratio: 0.35,
        density: 1190.0,
    };
    /// Brass, Table 1: E = 103 GPa, ν = 0.35. Density 8530 kg/m³, cartridge brass C26000
    /// (Callister & Rethwisch, App. B; ASM Handbook vol 2: 8.53 g/cm³).
    pub const BRASS: Material = Material {
        young_modulus: 103e9,
        poisson_ratio: 0.35,
        density: 8530.0,
    };
    /// ABS, Table 1 (the chute): E = 2.65 GPa, ν = 0.35. Density 1050 kg/m³ (1.03-1.07 g/cm³,
    /// Callister & Rethwisch, App. B).
    pub const ABS: Material = Material {
        young_modulus: 2.65e9,
        poisson_ratio: 0.35,
        density: 1050.0,
    };

    /// A material, checked: E > 0, -1 < ν < 0.5, ρ > 0 (errors name the field and value).
    pub fn new(young_modulus: f64, poisson_ratio: f64, density: f64) -> Result<Self, DemError> {
        let m = Material {
            young_modulus,
            poisson_ratio,
            density,
        };
        m.validate("material")?;
        Ok(m)
    }

    /// Checks the ranges; `what` names the material in the error.
    pub fn validate(&self, what: &str) -> Result<(), DemError> {
        if !(self.young_modulus > 0.0 && self.young_modulus.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.young_modulus"),
                self.young_modulus,
                "must be a positive number of pascals",
            ));
        }
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(DemError::invalid(
                format!("{what}.poisson_ratio"),
                self.poisson_ratio,
                "must lie in (-1, 0.5)",
            ));
        }
        if !(self.density > 0.0 && self.density.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.density"),
                self.density,
                "must be a positive number of kg/m^3",
            ));
        }
        Ok(())
    }

    /// The Table 1 presets by name: `acrylic`, `brass`, `abs`.
    pub fn preset(name: &str) -> Option<Material> {
        match name.to_ascii_lowercase().as_str() {
            "acrylic" => Some(Material::ACRYLIC),
            "brass" => Some(Material::BRASS),
            "abs" => Some(Material::ABS),
            _ => None,
        }
    }
}

/// Index of a material in a [`MaterialSet`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MaterialId(pub usize);

/// The contact properties of one pair of materials that Table 1 does not give: friction,
/// restitution, the tangential law and rolling resistance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairProperties {
    /// Coulomb coefficient μ of eq 7, >= 0.
    pub friction: f64,
    /// Coefficient of restitution e, in (0, 1].
    pub restitution: f64,
    /// The tangential law: the paper's Coulomb (eq 7) or a Mindlin spring capped by Coulomb.
    pub tangential: TangentialModel,
    /// Rolling friction coefficient μ_r about the rod's axis (Ai et al. 2011), >= 0; 0: none.
    pub rolling_friction: f64,
    /// Dashpot ratio η* of the rolling spring, in [0, 1].
    pub rolling_damping: f64,
}

impl Default for PairProperties {
    /// μ = 0.3, e = 0.6, Mindlin tangential spring, no rolling resistance. Not from the paper,
    /// which gives neither μ nor e: mid-range values for dry polymer and brass on polymer
    /// (μ 0.2-0.5, e 0.4-0.8 at low speed; e.g. the acrylic/ABS ranges tabulated by Marigo &
    /// Stitt 2015, the paper's ref 4). Calibrate for real work. The Mindlin spring is the
    /// default because static friction then holds without creep and oblique impacts show the
    /// tangential compliance measured by Kharaz et al. (2001); the paper's own eq 7 is
    /// [`TangentialModel::Coulomb`], which the paper's chute scenes keep.
    fn default() -> Self {
        PairProperties {
            friction: 0.3,
            restitution: 0.6,
            tangential: TangentialModel::Mindlin,
            rolling_friction: 0.0,
            rolling_damping: DEFAULT_ROLLING_DAMPING,
        }
    }
}

impl PairProperties {
    /// μ and e with the other properties at their defaults.
    pub fn new(friction: f64, restitution: f64) -> Self {
        PairProperties {
            friction,
            restitution,
            ..Default::default()
        }
    }

    /// Checks μ >= 0, 0 < e <= 1, μ_r >= 0, 0 <= η* <= 1; `what` names the pair in the error.
    pub fn validate(&self, what: &str) -> Result<(), DemError> {
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.friction"),
                self.friction,
                "must be a finite number >= 0",
            ));
        }
        if !(self.restitution > 0.0 && self.restitution <= 1.0) {
            return Err(DemError::invalid(
                format!("{what}.restitution"),
                self.restitution,
                "must lie in (0, 1]",
            ));
        }
        if !(self.rolling_friction >= 0.0 && self.rolling_friction.is_finite()) {
            return Err(DemError::invalid(
                format!("{what}.rolling_friction"),
                self.rolling_friction,
                "must be a finite number >= 0",
            ));
        }
        if !(0.0..=1.0).contains(&self.rolling_damping) {
            return Err(DemError::invalid(
                format!("{what}.rolling_damping"),
                self.rolling_damping,
                "must lie in [0, 1]",
            ));
        }
        Ok(())
    }
}

/// Shear modulus `G = E / (2 (1 + ν))` of an isotropic material (Pa).
pub fn shear_modulus(m: &Material) -> f64 {
    m.young_modulus / (2.0 * (1.0 + m.poisson_ratio))
}

/// Effective shear modulus of Mindlin's tangential stiffness,
/// `G* = 1 / ((2 - ν1)/G1 + (2 - ν2)/G2)` (Pa).
pub fn effective_shear_modulus(a: &Material, b: &Material) -> f64 {
    1.0 / ((2.0 - a.poisson_ratio) / shear_modulus(a) + (2.0 - b.poisson_ratio) / shear_modulus(b))
}

/// The materials of a scene, by name, and the pair table of friction and restitution.
#[derive(Clone, Debug, Default)]
pub struct MaterialSet {
    names: Vec<String>,
    materials: Vec<Material>,
    pairs: HashMap<(usize, usize), PairProperties>,
    default_pair: PairProperties,
}

impl MaterialSet {
    /// An empty set with the default pair properties ([`PairProperties::default`]).
    pub fn new() -> Self {
        Self::default()
    }

    /// The three Table 1 materials, named `acrylic`, `brass`, `abs`.
    pub fn paper() -> Self {
        let mut set = Self::new();
        for name in ["acrylic", "brass", "abs"] {
            set.insert(name, Material::preset(name).expect("preset"))
                .expect("valid preset");
        }
        set
    }

    /// Adds (or replaces) a material, checked.
    pub fn insert(&mut self, name: &str, material: Material) -> Result<MaterialId, DemError> {
        material.validate(&format!("materials.{name}"))?;
        if let Some(id) = self.id(name) {
            self.materials[id.0] = material;
            return Ok(id);
        }
        self.names.push(name.to_string());
        self.materials.push(material);
        Ok(MaterialId(self.materials.len() - 1))
    }

    /// The id of a material by name.
    pub fn id(&self, name: &str) -> Option<MaterialId> {
        self.names.iter().position(|n| n == name).map(MaterialId)
    }

    /// The material of an id, or `None` if the id is not one of this set's (an id of
    /// another set). `set[id]` is the same without the check.
    pub fn get(&self, id: MaterialId) -> Option<&Material> {
        self.materials.get(id.0)
    }

    /// The name of an id, or `None` if the id is not one of this set's.
    pub fn name(&self, id: MaterialId) -> Option<&str> {
        self.names.get(id.0).map(String::as_str)
    }

    /// The name of an id known to be this set's (the ids its own pipeline stored).
    pub(crate) fn name_of(&self, id: MaterialId) -> &str {
        &self.names[id.0]
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// Sets the friction and restitution of one pair (symmetric), checked.
    pub fn set_pair(
        &mut self,
        a: MaterialId,
        b: MaterialId,
        props: PairProperties,
    ) -> Result<(), DemError> {
        for (argument, id) in [
            ("MaterialSet::set_pair(a)", a),
            ("MaterialSet::set_pair(b)", b),
        ] {
            if id.0 >= self.len() {
                return Err(DemError::invalid(
                    argument,
                    id.0,
                    &format!("is not a material of this set (it has {})", self.len()),
                ));
            }
        }
        props.validate(&format!("pairs.{}-{}", self.name_of(a), self.name_of(b)))?;
        self.pairs.insert((a.0.min(b.0), a.0.max(b.0)), props);
        Ok(())
    }

    /// Sets the properties of every pair not set by [`MaterialSet::set_pair`].
    pub fn set_default_pair(&mut self, props: PairProperties) -> Result<(), DemError> {
        props.validate("pairs.default")?;
        self.default_pair = props;
        Ok(())
    }

    /// The pairs set by [`MaterialSet::set_pair`], sorted by material ids (`a <= b`).
    pub fn pairs(&self) -> Vec<(MaterialId, MaterialId, PairProperties)> {
        let mut pairs: Vec<_> = self
            .pairs
            .iter()
            .map(|(&(a, b), p)| (MaterialId(a), MaterialId(b), *p))
            .collect();
        pairs.sort_by_key(|&(a, b, _)| (a, b));
        pairs
    }

    /// The properties of every pair not set by [`MaterialSet::set_pair`].
    pub fn default_pair(&self) -> PairProperties {
        self.default_pair
    }

    /// The friction and restitution of a pair: the pair's own if [`MaterialSet::set_pair`]
    /// set them, else the default pair's; `None` if either id is not one of this set's (an id
    /// of another set gets no default).
    pub fn pair(&self, a: MaterialId, b: MaterialId) -> Option<PairProperties> {
        (a.0 < self.len() && b.0 < self.len()).then(|| self.pair_of(a, b))
    }

    /// [`MaterialSet::pair`] of ids known to be this set's.
    pub(crate) fn pair_of(&self, a: MaterialId, b: MaterialId) -> PairProperties {
        *self
            .pairs
            .get(&(a.0.min(b.0), a.0.max(b.0)))
            .unwrap_or(&self.default_pair)
    }

    /// The constants of the contact laws (E*, μ, e, damping calibrated for `end`, see
    /// [`crate::contact::damping`]) for every ordered pair of materials, as a row-major table.
    pub fn constants_table(&self, end: ContactEnd) -> Vec<PairConstants> {
        let n = self.len();
        let mut cache: HashMap<(u64, u64), (f64, f64)> = HashMap::new();
        let mut table = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (MaterialId(i), MaterialId(j));
                let props = self.pair_of(a, b);
                let (ma, mb) = (&self[a], &self[b]);
                // Calibrations depend on e alone: share them between pairs.
                let key = (props.restitution.to_bits(), 0);
                let (zeta, alpha) = *cache.entry(key).or_insert_with(|| {
                    (
                        linear_damping_ratio(props.restitution, end),
                        hertz_damping_alpha(props.restitution, end),
                    )
                });
                let e_star = effective_modulus(
                    ma.young_modulus,
                    ma.poisson_ratio,
                    mb.young_modulus,
                    mb.poisson_ratio,
                );
                table.push(PairConstants {
                    e_star,
                    friction: props.friction,
                    restitution: props.restitution,
                    damping_ratio: zeta,
                    alpha,
                    end,
                    tangential: props.tangential,
                    shear_ratio: 4.0 * effective_shear_modulus(ma, mb) / e_star,
                    tangential_damping_ratio: eq6_damping_ratio(props.restitution),
                    rolling_friction: props.rolling_friction,
                    rolling_damping: props.rolling_damping,
                });
            }
        }
        table
    }
}

/// `set[id]`: the material of an id of this set, as rapier's sets index by handle.
///
/// # Panics
/// If `id` is not one of this set's; [`MaterialSet::get`] returns `None` instead.
impl std::ops::Index<MaterialId> for MaterialSet {
    type Output = Material;

    fn index(&self, id: MaterialId) -> &Material {
        match self.materials.get(id.0) {
            Some(material) => material,
            None => panic!(
                "MaterialId({}) is not a material of this set (it has {})",
                id.0,
                self.len()
            ),
        }
    }
}
