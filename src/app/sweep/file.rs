//! The sweep file: what it may hold (serde types) and the checks that turn it into a
//! [`SweepDef`], each error naming the field (`factors[1].pointer`, `design.lhs.points`) and
//! the value at fault. The format is documented field by field in `docs/sweeps.md`.

use super::metrics::{Metric, MetricKind, TrajectoryColumns};
use super::pointer::Pointer;
use super::SweepError;
use crate::app::scene::Scene;
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Which contact law the variants run under (`rapier-rods run --law`).
#[derive(Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    /// The paper's compliant contact laws (default).
    #[default]
    Paper,
    /// Rapier's own constraint contacts.
    Rapier,
}

impl Law {
    /// The name `rapier-rods run --law` takes.
    pub fn name(self) -> &'static str {
        match self {
            Law::Paper => "paper",
            Law::Rapier => "rapier",
        }
    }

    /// The law of a name written by [`Law::name`].
    pub fn from_name(name: &str) -> Option<Law> {
        match name {
            "paper" => Some(Law::Paper),
            "rapier" => Some(Law::Rapier),
            _ => None,
        }
    }
}

/// The sweep file as written (see `docs/sweeps.md`).
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The base scene, relative to the sweep file; absent when a factor has `scenes`.
    #[serde(default)]
    pub base: Option<String>,
    /// The contact law of every variant.
    #[serde(default)]
    pub law: Law,
    /// Values set in every variant before the factors are applied.
    #[serde(default)]
    pub set: Vec<SetSpec>,
    /// What varies.
    #[serde(default)]
    pub factors: Vec<FactorSpec>,
    /// How the factors combine.
    #[serde(default)]
    pub design: DesignSpec,
    /// Repetitions of every variant with seeded perturbations.
    #[serde(default)]
    pub repetitions: Option<RepetitionsSpec>,
    /// What the manifest reports of each run.
    #[serde(default)]
    pub metrics: Vec<MetricSpec>,
    /// Names of the trajectory's time and rod columns.
    #[serde(default)]
    pub trajectory: TrajectoryColumns,
}

/// A value set in every variant.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct SetSpec {
    /// Where (a JSON pointer, `*` allowed).
    pub pointer: String,
    /// The value.
    pub value: Value,
}

/// One factor as written: a name, where it goes, and one of `values`, `range` or `scenes`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct FactorSpec {
    /// Manifest column; default the pointer (or `scene`).
    #[serde(default)]
    pub name: Option<String>,
    /// A pointer or a list of pointers, all set to the factor's value.
    #[serde(default)]
    pub pointer: Option<Value>,
    /// Levels: any JSON values.
    #[serde(default)]
    pub values: Option<Vec<Value>>,
    /// `[low, high]`, sampled by the design.
    #[serde(default)]
    pub range: Option<Vec<f64>>,
    /// Levels that are whole base scenes (paths relative to the sweep file).
    #[serde(default)]
    pub scenes: Option<Vec<String>>,
    /// Manifest labels of the `scenes` (default: the file stems).
    #[serde(default)]
    pub labels: Option<Vec<String>>,
}

/// How the factors combine, as written.
#[derive(Deserialize, Debug, Clone, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DesignSpec {
    /// Every combination of the factors' values.
    #[default]
    Grid,
    /// The i-th variant takes the i-th value of every factor.
    List,
    /// A Latin hypercube over the factors with a range, crossed with the others' values.
    Lhs(SampleSpec),
    /// Owen-scrambled Sobol points over the factors with a range, crossed likewise.
    Sobol(SampleSpec),
}

/// Size and seed of a sample.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct SampleSpec {
    /// Number of points, > 0.
    pub points: i64,
    /// Seed, >= 0.
    #[serde(default)]
    pub seed: i64,
}

/// Repetitions as written.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RepetitionsSpec {
    /// Repetitions of every variant, > 0.
    pub count: i64,
    /// Seed of repetition 0; repetition r uses seed + r.
    #[serde(default)]
    pub seed: i64,
    /// Values perturbed in each repetition.
    #[serde(default)]
    pub perturb: Vec<PerturbSpec>,
}

/// A perturbed value: a pointer and a uniform half-width or a normal standard deviation.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct PerturbSpec {
    /// Where (a JSON pointer to numbers, `*` allowed).
    pub pointer: String,
    /// Adds a uniform draw from [-w, w].
    #[serde(default)]
    pub uniform: Option<f64>,
    /// Adds a normal draw of this standard deviation.
    #[serde(default)]
    pub normal: Option<f64>,
}

/// A metric as written: a name and either `summary` or `rod` + `column` + (`at` or
/// `first_passes`).
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct MetricSpec {
    /// Manifest column (with `@t` appended per time when `at` is a list).
    pub name: String,
    /// A JSON pointer into summary.json.
    #[serde(default)]
    pub summary: Option<String>,
    /// The rod (index in the scene's `rods`).
    #[serde(default)]
    pub rod: Option<i64>,
    /// The trajectory column, e.g. `x_m`.
    #[serde(default)]
    pub column: Option<String>,
    /// A time or a list of times (s) at which to interpolate the column.
    #[serde(default)]
    pub at: Option<Value>,
    /// The value whose first passage time (s) is reported.
    #[serde(default)]
    pub first_passes: Option<f64>,
}

/// A base scene: its manifest label, its file and its JSON.
#[derive(Clone, Debug)]
pub struct BaseScene {
    /// Label (a `scenes` label or file stem).
    pub label: String,
    /// The file.
    pub path: PathBuf,
    /// Its JSON, as read.
    pub json: Value,
}

/// An assignment of the sweep: a pointer (maybe with `*`) and the field it came from.
#[derive(Clone, Debug)]
pub struct Target {
    /// Where it came from, for messages (`factors[0].pointer[1]`).
    pub field: String,
    /// The pointer.
    pub pointer: Pointer,
}

/// The levels or range of a factor.
#[derive(Clone, Debug)]
pub enum FactorKind {
    /// Whole base scenes (indices into [`SweepDef::bases`]).
    Scenes(Vec<usize>),
    /// Values set at the factor's pointers.
    Values(Vec<Value>),
    /// A range sampled by the design.
    Range(f64, f64),
}

/// A checked factor.
#[derive(Clone, Debug)]
pub struct Factor {
    /// `factors[i]`.
    pub field: String,
    /// Manifest column.
    pub name: String,
    /// Where its value goes (empty for `scenes`).
    pub targets: Vec<Target>,
    /// Its levels or range.
    pub kind: FactorKind,
}

impl Factor {
    /// The number of levels (0 for a range).
    pub fn levels(&self) -> usize {
        match &self.kind {
            FactorKind::Scenes(s) => s.len(),
            FactorKind::Values(v) => v.len(),
            FactorKind::Range(..) => 0,
        }
    }
}

/// A checked design.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Design {
    /// Cartesian product.
    Grid,
    /// Zip.
    List,
    /// Latin hypercube of `points`, seeded.
    Lhs {
        /// Points.
        points: usize,
        /// Seed.
        seed: u64,
    },
    /// Sobol points, seeded.
    Sobol {
        /// Points.
        points: usize,
        /// Seed.
        seed: u32,
    },
}

/// How a repetition perturbs a value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Perturbation {
    /// Uniform in [-w, w].
    Uniform(f64),
    /// Normal with this standard deviation.
    Normal(f64),
}

/// Checked repetitions.
#[derive(Clone, Debug)]
pub struct Repetitions {
    /// How many.
    pub count: usize,
    /// Seed of repetition 0.
    pub seed: u64,
    /// What is perturbed and how.
    pub perturb: Vec<(Target, Perturbation)>,
}

/// A checked sweep: every field of the file validated, the base scenes read.
#[derive(Clone, Debug)]
pub struct SweepDef {
    /// The sweep file.
    pub path: PathBuf,
    /// Law of every variant.
    pub law: Law,
    /// Base scenes (one, or the levels of the `scenes` factor).
    pub bases: Vec<BaseScene>,
    /// Values set in every variant.
    pub set: Vec<(Target, Value)>,
    /// The factors, in file order.
    pub factors: Vec<Factor>,
    /// The design.
    pub design: Design,
    /// Repetitions, if any.
    pub repetitions: Option<Repetitions>,
    /// Metrics.
    pub metrics: Vec<Metric>,
    /// Trajectory column names.
    pub trajectory: TrajectoryColumns,
}

/// Manifest columns a factor or metric may not take.
pub const RESERVED_COLUMNS: [&str; 5] = ["variant", "status", "error", "rep", "seed"];

fn invalid(field: impl Into<String>, message: impl Into<String>) -> SweepError {
    SweepError::Field {
        field: field.into(),
        message: message.into(),
    }
}

fn show(v: &Value) -> String {
    serde_json::to_string(v).unwrap_or_default()
}

fn pointer(field: &str, text: &str) -> Result<Pointer, SweepError> {
    Pointer::parse(text).map_err(|m| invalid(field, format!("= \"{text}\": {m}")))
}

/// Reads a JSON file into `T`; errors name the file and the field path.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut de = serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        SweepError::File {
            path: path.to_path_buf(),
            message: if field == "." {
                inner.to_string()
            } else {
                format!("{field}: {inner}")
            },
        }
    })
}

/// A whole count from 1 to [`MAX_RUNS`] from a signed field.
pub fn positive_count(field: &str, v: i64, what: &str) -> Result<usize, SweepError> {
    if v > 0 && v as u64 <= MAX_RUNS as u64 {
        Ok(v as usize)
    } else {
        Err(invalid(
            field,
            format!("= {v}: must be a whole number of {what} from 1 to {MAX_RUNS}"),
        ))
    }
}

/// The most runs a sweep or a calibration may plan (and the most of any count that sizes
/// one): each is a simulation, and beyond this the plan alone would take the memory.
pub const MAX_RUNS: usize = 100_000;

/// A seed from a signed field.
pub fn seed(field: &str, v: i64) -> Result<u64, SweepError> {
    u64::try_from(v).map_err(|_| invalid(field, format!("= {v}: a seed is a whole number >= 0")))
}

/// Pointers from a `pointer` field: one string or a non-empty list of strings.
fn pointers(field: &str, v: &Value) -> Result<Vec<Target>, SweepError> {
    let one = |f: String, v: &Value| match v {
        Value::String(s) => Ok(Target {
            pointer: pointer(&f, s)?,
            field: f,
        }),
        other => Err(invalid(
            f,
            format!(
                "= {}: a pointer is a string such as \"/duration\"",
                show(other)
            ),
        )),
    };
    match v {
        Value::Array(list) if list.is_empty() => {
            Err(invalid(field, "= []: give at least one pointer"))
        }
        Value::Array(list) => list
            .iter()
            .enumerate()
            .map(|(i, p)| one(format!("{field}[{i}]"), p))
            .collect(),
        other => Ok(vec![one(field.to_string(), other)?]),
    }
}

/// Reads a base scene's JSON (`file` relative to `dir`, `field` naming it in errors); it must
/// at least parse as a scene (values are checked per variant, after the sweep's changes).
pub fn read_base(
    field: &str,
    dir: &Path,
    file: &str,
    label: String,
) -> Result<BaseScene, SweepError> {
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path)
        .map_err(|source| invalid(field, format!("= \"{file}\": {}: {source}", path.display())))?;
    // checked as a scene from the text, not from the value: a value keeps only the last of a
    // key given twice, which the scene refuses (a second "brass": "acrylic" would run
    // acrylic rods)
    if let Err(e) = Scene::from_json(&text) {
        return Err(invalid(field, format!("= \"{file}\": not a scene: {e}")));
    }
    let json: Value =
        serde_json::from_str(&text).map_err(|e| invalid(field, format!("= \"{file}\": {e}")))?;
    Ok(BaseScene { label, path, json })
}

impl SweepDef {
    /// Reads and checks a sweep file. Errors name the field and value; the variants themselves
    /// are checked by [`super::plan::Plan::expand`].
    pub fn load(path: &Path) -> Result<SweepDef, SweepError> {
        let file: SweepFile = read_json(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        SweepDef::check(file, path, dir)
    }

    /// Checks a parsed sweep file whose relative paths start at `dir`.
    pub fn check(file: SweepFile, path: &Path, dir: &Path) -> Result<SweepDef, SweepError> {
        let mut bases = Vec::new();
        let mut names = BTreeSet::new();
        let mut factors = Vec::new();
        let scene_factors: Vec<usize> = (file.factors.iter().enumerate())
            .filter(|(_, f)| f.scenes.is_some())
            .map(|(i, _)| i)
            .collect();
        match (&file.base, scene_factors.as_slice()) {
            (Some(b), []) => bases.push(read_base("base", dir, b, stem(b))?),
            (None, []) => {
                return Err(invalid(
                    "base",
                    "(absent): give the base scene, or a factor with \"scenes\"",
                ))
            }
            (Some(b), [i, ..]) => {
                return Err(invalid(
                    "base",
                    format!("= \"{b}\": factors[{i}].scenes already gives the base scenes"),
                ))
            }
            (None, [_, j, ..]) => {
                return Err(invalid(
                    format!("factors[{j}].scenes"),
                    "a sweep has at most one factor of base scenes",
                ))
            }
            (None, [_]) => {}
        }
        for (i, f) in file.factors.iter().enumerate() {
            let field = format!("factors[{i}]");
            let given = [f.values.is_some(), f.range.is_some(), f.scenes.is_some()];
            if given.iter().filter(|g| **g).count() != 1 {
                return Err(invalid(
                    &field,
                    "give exactly one of \"values\" (a list), \"range\" ([low, high]) or \
                     \"scenes\" (base scene files)",
                ));
            }
            let targets = match (&f.pointer, &f.scenes) {
                (Some(_), Some(_)) => {
                    return Err(invalid(
                        format!("{field}.pointer"),
                        "a factor of base scenes replaces the whole scene: no pointer",
                    ))
                }
                (None, None) => {
                    return Err(invalid(
                        format!("{field}.pointer"),
                        "(absent): say where the factor's value goes, e.g. \"/duration\"",
                    ))
                }
                (Some(p), None) => pointers(&format!("{field}.pointer"), p)?,
                (None, Some(_)) => Vec::new(),
            };
            if f.labels.is_some() && f.scenes.is_none() {
                return Err(invalid(
                    format!("{field}.labels"),
                    "labels name \"scenes\" only",
                ));
            }
            let kind = if let Some(values) = &f.values {
                if values.is_empty() {
                    return Err(invalid(
                        format!("{field}.values"),
                        "= []: a factor needs at least one value",
                    ));
                }
                FactorKind::Values(values.clone())
            } else if let Some(range) = &f.range {
                let rf = format!("{field}.range");
                let [lo, hi] = range.as_slice() else {
                    return Err(invalid(
                        rf,
                        format!(
                            "= {range:?}: give [low, high] ({} numbers given)",
                            range.len()
                        ),
                    ));
                };
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(invalid(rf, format!("= [{lo}, {hi}]: need low < high")));
                }
                FactorKind::Range(*lo, *hi)
            } else {
                let scenes = f.scenes.as_ref().expect("one of the three");
                if scenes.is_empty() {
                    return Err(invalid(
                        format!("{field}.scenes"),
                        "= []: a factor needs at least one scene",
                    ));
                }
                let labels: Vec<String> = match &f.labels {
                    Some(l) if l.len() != scenes.len() => {
                        return Err(invalid(
                            format!("{field}.labels"),
                            format!("{} labels for {} scenes", l.len(), scenes.len()),
                        ))
                    }
                    Some(l) => l.clone(),
                    None => scenes.iter().map(|s| stem(s)).collect(),
                };
                let mut seen = BTreeSet::new();
                for (k, (s, label)) in scenes.iter().zip(labels).enumerate() {
                    if !seen.insert(label.clone()) {
                        return Err(invalid(
                            format!("{field}.labels"),
                            format!("label \"{label}\" is given twice"),
                        ));
                    }
                    bases.push(read_base(&format!("{field}.scenes[{k}]"), dir, s, label)?);
                }
                FactorKind::Scenes((0..scenes.len()).collect())
            };
            let name = match (&f.name, targets.first()) {
                (Some(n), _) => n.clone(),
                (None, Some(t)) if targets.len() == 1 => t.pointer.to_string(),
                (None, _) if f.scenes.is_some() => "scene".to_string(),
                (None, _) => {
                    return Err(invalid(
                        format!("{field}.name"),
                        "(absent): a factor with several pointers needs a name",
                    ))
                }
            };
            check_column(&format!("{field}.name"), &name, &mut names)?;
            factors.push(Factor {
                field,
                name,
                targets,
                kind,
            });
        }
        let design = check_design(&file.design, &factors)?;
        let set = (file.set.iter().enumerate())
            .map(|(i, s)| {
                let field = format!("set[{i}].pointer");
                Ok((
                    Target {
                        pointer: pointer(&field, &s.pointer)?,
                        field,
                    },
                    s.value.clone(),
                ))
            })
            .collect::<Result<Vec<_>, SweepError>>()?;
        let repetitions = match &file.repetitions {
            None => None,
            Some(r) => Some(check_repetitions(r)?),
        };
        let metrics = check_metrics(&file.metrics, &mut names)?;
        for (field, name) in [
            ("trajectory.time", &file.trajectory.time),
            ("trajectory.rod", &file.trajectory.rod),
        ] {
            if name.is_empty() {
                return Err(invalid(field, "= \"\": give the column's name"));
            }
        }
        Ok(SweepDef {
            path: path.to_path_buf(),
            law: file.law,
            bases,
            set,
            factors,
            design,
            repetitions,
            metrics,
            trajectory: file.trajectory,
        })
    }
}

/// The stem of a file name written in the sweep file.
fn stem(file: &str) -> String {
    Path::new(file)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| file.to_string())
}

fn check_column(field: &str, name: &str, names: &mut BTreeSet<String>) -> Result<(), SweepError> {
    if name.is_empty() {
        return Err(invalid(field, "= \"\": a column needs a name"));
    }
    if RESERVED_COLUMNS.contains(&name) {
        return Err(invalid(
            field,
            format!(
                "= \"{name}\": reserved for the manifest ({})",
                RESERVED_COLUMNS.join(", ")
            ),
        ));
    }
    if !names.insert(name.to_string()) {
        return Err(invalid(
            field,
            format!("= \"{name}\": this column name is used twice"),
        ));
    }
    Ok(())
}

fn check_design(spec: &DesignSpec, factors: &[Factor]) -> Result<Design, SweepError> {
    let ranged: Vec<&Factor> = factors
        .iter()
        .filter(|f| matches!(f.kind, FactorKind::Range(..)))
        .collect();
    let design = match spec {
        DesignSpec::Grid => Design::Grid,
        DesignSpec::List => Design::List,
        DesignSpec::Lhs(s) => Design::Lhs {
            points: positive_count("design.lhs.points", s.points, "sample points")?,
            seed: seed("design.lhs.seed", s.seed)?,
        },
        DesignSpec::Sobol(s) => {
            let points = positive_count("design.sobol.points", s.points, "sample points")?;
            if points > 1 << 16 {
                return Err(invalid(
                    "design.sobol.points",
                    format!("= {points}: the Sobol sequence has at most 65536 points"),
                ));
            }
            if ranged.len() > 256 {
                return Err(invalid(
                    "design",
                    format!(
                        "{} ranges: the Sobol sequence has at most 256 dimensions",
                        ranged.len()
                    ),
                ));
            }
            let seed = u32::try_from(s.seed).map_err(|_| {
                invalid(
                    "design.sobol.seed",
                    format!(
                        "= {}: a Sobol seed is a whole number in [0, 4294967295]",
                        s.seed
                    ),
                )
            })?;
            Design::Sobol { points, seed }
        }
    };
    match design {
        Design::Grid | Design::List => {
            if let Some(f) = ranged.first() {
                return Err(invalid(
                    format!("{}.range", f.field),
                    "a range is sampled: use \"design\": {\"lhs\": {...}} or {\"sobol\": {...}}, \
                     or give \"values\"",
                ));
            }
        }
        Design::Lhs { .. } | Design::Sobol { .. } => {
            if ranged.is_empty() {
                return Err(invalid(
                    "design",
                    "a sample needs at least one factor with a \"range\"",
                ));
            }
        }
    }
    if design == Design::List {
        let mut levels = factors.iter().map(|f| (f, f.levels()));
        if let Some((first, n)) = levels.next() {
            if let Some((f, m)) = levels.find(|(_, m)| *m != n) {
                return Err(invalid(
                    &f.field,
                    format!(
                        "the list design takes the i-th value of every factor: {} has {m} \
                         values and {} has {n}",
                        f.field, first.field
                    ),
                ));
            }
        }
    }
    Ok(design)
}

fn check_repetitions(r: &RepetitionsSpec) -> Result<Repetitions, SweepError> {
    let count = positive_count("repetitions.count", r.count, "repetitions")?;
    let seed = seed("repetitions.seed", r.seed)?;
    if count > 1 && r.perturb.is_empty() {
        return Err(invalid(
            "repetitions.perturb",
            "= []: the simulation is deterministic, so repetitions without a perturbation \
             would be identical",
        ));
    }
    let mut perturb = Vec::new();
    for (i, p) in r.perturb.iter().enumerate() {
        let field = format!("repetitions.perturb[{i}]");
        let how = match (p.uniform, p.normal) {
            (Some(w), None) if w > 0.0 && w.is_finite() => Perturbation::Uniform(w),
            (None, Some(s)) if s > 0.0 && s.is_finite() => Perturbation::Normal(s),
            (Some(w), None) => {
                return Err(invalid(
                    format!("{field}.uniform"),
                    format!("= {w}: must be > 0"),
                ))
            }
            (None, Some(s)) => {
                return Err(invalid(
                    format!("{field}.normal"),
                    format!("= {s}: must be > 0"),
                ))
            }
            _ => {
                return Err(invalid(
                    field,
                    "give exactly one of \"uniform\" (half-width) or \"normal\" (standard \
                     deviation)",
                ))
            }
        };
        let pf = format!("{field}.pointer");
        perturb.push((
            Target {
                pointer: pointer(&pf, &p.pointer)?,
                field: pf,
            },
            how,
        ));
    }
    Ok(Repetitions {
        count,
        seed,
        perturb,
    })
}

fn check_metrics(
    specs: &[MetricSpec],
    names: &mut BTreeSet<String>,
) -> Result<Vec<Metric>, SweepError> {
    let mut out = Vec::new();
    for (i, m) in specs.iter().enumerate() {
        let field = format!("metrics[{i}]");
        let trajectory = m.rod.is_some() || m.column.is_some();
        let kind =
            match (&m.summary, trajectory) {
                (Some(p), false) => {
                    if m.at.is_some() || m.first_passes.is_some() {
                        return Err(invalid(
                            &field,
                            "\"at\" and \"first_passes\" read the trajectory: give \"rod\" and \
                         \"column\", not \"summary\"",
                        ));
                    }
                    vec![(
                        m.name.clone(),
                        MetricKind::Summary(pointer(&format!("{field}.summary"), p)?),
                    )]
                }
                (Some(_), true) => {
                    return Err(invalid(
                        &field,
                        "give either \"summary\" or \"rod\" and \"column\", not both",
                    ))
                }
                (None, false) => return Err(invalid(
                    &field,
                    "give \"summary\" (a pointer into summary.json) or \"rod\", \"column\" and \
                     \"at\" or \"first_passes\" (a measure of trajectory.csv)",
                )),
                (None, true) => {
                    let rod = m.rod.ok_or_else(|| {
                        invalid(
                            format!("{field}.rod"),
                            "(absent): which rod (index in \"rods\")",
                        )
                    })?;
                    let rod = usize::try_from(rod).map_err(|_| {
                        invalid(format!("{field}.rod"), format!("= {rod}: an index is >= 0"))
                    })?;
                    let column = m.column.clone().ok_or_else(|| {
                        invalid(
                            format!("{field}.column"),
                            "(absent): which trajectory column, e.g. \"x_m\"",
                        )
                    })?;
                    if column.is_empty() {
                        return Err(invalid(
                            format!("{field}.column"),
                            "= \"\": give a column name",
                        ));
                    }
                    match (&m.at, m.first_passes) {
                        (Some(at), None) => times(&format!("{field}.at"), at)?
                            .into_iter()
                            .map(|(suffix, time)| {
                                (
                                    format!("{}{suffix}", m.name),
                                    MetricKind::At {
                                        rod,
                                        column: column.clone(),
                                        time,
                                    },
                                )
                            })
                            .collect(),
                        (None, Some(value)) if value.is_finite() => vec![(
                            m.name.clone(),
                            MetricKind::FirstPasses { rod, column, value },
                        )],
                        (None, Some(value)) => {
                            return Err(invalid(
                                format!("{field}.first_passes"),
                                format!("= {value}: must be finite"),
                            ))
                        }
                        _ => return Err(invalid(
                            &field,
                            "give exactly one of \"at\" (time or times, s) or \"first_passes\" \
                             (a value of the column)",
                        )),
                    }
                }
            };
        for (name, kind) in kind {
            check_column(&format!("{field}.name"), &name, names)?;
            out.push(Metric {
                field: field.clone(),
                name,
                kind,
            });
        }
    }
    Ok(out)
}

/// The times of an `at` field: one number (no suffix) or a list (suffix `@t` each).
fn times(field: &str, v: &Value) -> Result<Vec<(String, f64)>, SweepError> {
    let one = |f: String, v: &Value| match v.as_f64() {
        Some(t) if t >= 0.0 && t.is_finite() => Ok(t),
        _ => Err(invalid(
            f,
            format!("= {}: a time is a number of seconds >= 0", show(v)),
        )),
    };
    match v {
        Value::Array(list) if list.is_empty() => {
            Err(invalid(field, "= []: give at least one time"))
        }
        Value::Array(list) => list
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let t = one(format!("{field}[{i}]"), t)?;
                Ok((format!("@{}", crate::app::output::fmt_num(t)), t))
            })
            .collect(),
        other => Ok(vec![(String::new(), one(field.to_string(), other)?)]),
    }
}
