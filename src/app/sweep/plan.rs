//! Expanding a sweep into its variants: the combinations of the factors' values (grid or
//! list), crossed with the sample points of the factors with a range, crossed with the
//! repetitions; each variant's scene made by applying the sweep's values to its base scene and
//! checked as the run will check it (`Scene::validate`), before anything runs.

use super::file::{Design, FactorKind, Perturbation, SweepDef, Target, MAX_RUNS};
use super::sample::{latin_hypercube, sobol};
use super::SweepError;
use crate::app::output::fmt_num;
use crate::app::scene::Scene;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde_json::Value;

/// One variant: its id, its manifest parameters, its place in the design and its scene.
#[derive(Clone, Debug)]
pub struct Variant {
    /// `v0000`, `v0001`, ... in expansion order.
    pub id: String,
    /// One value per [`Plan::columns`].
    pub params: Vec<Value>,
    /// Its index along each of [`Plan::groups`] (level of each factor with values or scenes,
    /// sample point, repetition).
    pub cell: Vec<usize>,
    /// The scene to run, as JSON.
    pub scene: Value,
}

/// A checked, expanded sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The sweep it came from.
    pub def: SweepDef,
    /// Parameter columns of the manifest: the factors' names, then `rep` and `seed` with
    /// repetitions.
    pub columns: Vec<String>,
    /// The design's axes, for the spread table: the factors with values or scenes, `sample`
    /// (the points of the ranges) and `rep`.
    pub groups: Vec<String>,
    /// The variants, in id order.
    pub variants: Vec<Variant>,
}

/// One change to a base scene, with the field it came from.
struct Step<'a> {
    source: String,
    target: &'a Target,
    value: Value,
}

fn show(v: &Value) -> String {
    serde_json::to_string(v).unwrap_or_default()
}

/// Sets `value` at every location of `target` in `doc`.
fn apply(doc: &mut Value, target: &Target, value: &Value) -> Result<(), String> {
    let locations = target
        .pointer
        .expand(doc)
        .map_err(|m| format!("{} = \"{}\": {m}", target.field, target.pointer))?;
    for p in locations {
        p.set(doc, value.clone())?;
    }
    Ok(())
}

/// Adds a draw of `how` to every number at `target`.
fn perturb(
    doc: &mut Value,
    target: &Target,
    how: Perturbation,
    rng: &mut ChaCha8Rng,
) -> Result<(), String> {
    let locations = target
        .pointer
        .expand(doc)
        .map_err(|m| format!("{} = \"{}\": {m}", target.field, target.pointer))?;
    for p in locations {
        let Some(x) = p.get(doc).and_then(Value::as_f64) else {
            return Err(format!(
                "{} = \"{}\": {p} is {}, not a number to perturb",
                target.field,
                target.pointer,
                p.get(doc).map_or("absent".to_string(), show)
            ));
        };
        let delta = match how {
            Perturbation::Uniform(w) => rng.random_range(-w..=w),
            Perturbation::Normal(sd) => Normal::new(0.0, sd)
                .map_err(|e| format!("{}: {e}", target.field))?
                .sample(rng),
        };
        p.set(doc, Value::from(x + delta))?;
    }
    Ok(())
}

/// Parses a scene from JSON; errors give the field path serde saw.
fn parse_scene(doc: &Value) -> Result<Scene, String> {
    serde_path_to_error::deserialize(doc).map_err(|e| format!("{}: {}", e.path(), e.inner()))
}

/// A number for the manifest and messages: shortest round-trip text.
pub fn value_text(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        Value::Number(n) if n.is_i64() || n.is_u64() => n.to_string(),
        Value::Number(n) => n.as_f64().map(fmt_num).unwrap_or_else(|| n.to_string()),
        other => show(other),
    }
}

/// The id of variant `i` of `n`: `v` and at least four digits, the same width for all.
pub fn variant_id(i: usize, n: usize) -> String {
    let width = n.saturating_sub(1).to_string().len().max(4);
    format!("v{i:0width$}")
}

/// Refuses a plan of more than [`MAX_RUNS`] runs before any of it is made: a grid's
/// combinations are the product of its factors' levels, and a few long lists multiply past
/// the memory.
fn check_run_count(def: &SweepDef, level_factors: &[usize]) -> Result<(), SweepError> {
    let sizes = level_factors
        .iter()
        .map(|&f| def.factors[f].levels() as u128);
    let combinations: u128 = if def.design == Design::List {
        sizes.take(1).sum::<u128>().max(1)
    } else {
        sizes.fold(1u128, |n, size| n.saturating_mul(size))
    };
    let points = match def.design {
        Design::Grid | Design::List => 1,
        Design::Lhs { points, .. } | Design::Sobol { points, .. } => points as u128,
    };
    let repetitions = def.repetitions.as_ref().map_or(1, |r| r.count as u128);
    let runs = combinations
        .saturating_mul(points)
        .saturating_mul(repetitions);
    if runs > MAX_RUNS as u128 {
        return Err(SweepError::Field {
            field: "design".into(),
            message: format!(
                "plans {runs} runs ({combinations} combinations of levels × {points} points × \
                 {repetitions} repetitions): at most {MAX_RUNS}"
            ),
        });
    }
    Ok(())
}

/// The level combinations of the factors with values or scenes, in expansion order (the last
/// factor fastest for a grid).
fn level_combinations(def: &SweepDef, level_factors: &[usize]) -> Vec<Vec<usize>> {
    let sizes: Vec<usize> = level_factors
        .iter()
        .map(|&f| def.factors[f].levels())
        .collect();
    if def.design == Design::List {
        let n = sizes.first().copied().unwrap_or(1);
        return (0..n).map(|i| vec![i; sizes.len()]).collect();
    }
    let mut combos = vec![Vec::new()];
    for &size in &sizes {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                (0..size).map(move |k| {
                    let mut c = c.clone();
                    c.push(k);
                    c
                })
            })
            .collect();
    }
    combos
}

/// `f` of every item, on as many threads as there are cores, in item order.
fn in_parallel<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = items.len().div_ceil(threads).max(1);
    std::thread::scope(|s| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|part| s.spawn(|| part.iter().map(&f).collect::<Vec<R>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
}

impl Plan {
    /// Expands and checks every variant. An error names the variant, its parameters and the
    /// field or value the scene refuses; nothing is written.
    pub fn expand(def: SweepDef) -> Result<Plan, SweepError> {
        let level_factors: Vec<usize> = (0..def.factors.len())
            .filter(|&i| !matches!(def.factors[i].kind, FactorKind::Range(..)))
            .collect();
        check_run_count(&def, &level_factors)?;
        let ranged: Vec<usize> = (0..def.factors.len())
            .filter(|&i| matches!(def.factors[i].kind, FactorKind::Range(..)))
            .collect();
        let points: Vec<Vec<f64>> = match def.design {
            Design::Grid | Design::List => vec![Vec::new()],
            Design::Lhs { points, seed } => latin_hypercube(points, ranged.len(), seed),
            Design::Sobol { points, seed } => sobol(points, ranged.len(), seed),
        };
        let sampled = !ranged.is_empty();
        let (reps, rep_seed) = match &def.repetitions {
            Some(r) => (r.count, Some(r.seed)),
            None => (1, None),
        };
        let mut columns: Vec<String> = def.factors.iter().map(|f| f.name.clone()).collect();
        let mut groups: Vec<String> = level_factors
            .iter()
            .map(|&f| def.factors[f].name.clone())
            .collect();
        if sampled {
            groups.push("sample".to_string());
        }
        if rep_seed.is_some() {
            columns.extend(["rep".to_string(), "seed".to_string()]);
            groups.push("rep".to_string());
        }
        let combos = level_combinations(&def, &level_factors);
        let total = combos.len() * points.len() * reps;
        let mut variants = Vec::with_capacity(total);
        let (mut scenes, mut described) = (Vec::with_capacity(total), Vec::with_capacity(total));
        for combo in &combos {
            for (p, point) in points.iter().enumerate() {
                for rep in 0..reps {
                    let id = variant_id(variants.len(), total);
                    let mut params = vec![Value::Null; def.factors.len()];
                    let mut base = 0;
                    let mut steps = Vec::new();
                    for (t, s) in def.set.iter().enumerate() {
                        steps.push(Step {
                            source: format!("set[{t}].value"),
                            target: &s.0,
                            value: s.1.clone(),
                        });
                    }
                    for (k, &f) in level_factors.iter().enumerate() {
                        let factor = &def.factors[f];
                        let level = combo[k];
                        match &factor.kind {
                            FactorKind::Scenes(bases) => {
                                base = bases[level];
                                params[f] = Value::from(def.bases[base].label.clone());
                            }
                            FactorKind::Values(values) => {
                                params[f] = values[level].clone();
                            }
                            FactorKind::Range(..) => unreachable!("level factors only"),
                        }
                    }
                    for (d, &f) in ranged.iter().enumerate() {
                        if let FactorKind::Range(lo, hi) = def.factors[f].kind {
                            params[f] = Value::from(lo + point[d] * (hi - lo));
                        }
                    }
                    // Factors apply in file order, after `set`.
                    for (f, factor) in def.factors.iter().enumerate() {
                        let source = match &factor.kind {
                            FactorKind::Scenes(_) => continue,
                            FactorKind::Values(_) => {
                                let level =
                                    combo[level_factors.iter().position(|&g| g == f).unwrap_or(0)];
                                format!("{}.values[{level}]", factor.field)
                            }
                            FactorKind::Range(..) => {
                                format!("{}.range (sample point {p})", factor.field)
                            }
                        };
                        for target in &factor.targets {
                            steps.push(Step {
                                source: source.clone(),
                                target,
                                value: params[f].clone(),
                            });
                        }
                    }
                    let mut cell = combo.clone();
                    if sampled {
                        cell.push(p);
                    }
                    let seed = rep_seed.map(|s| s.wrapping_add(rep as u64));
                    if let Some(seed) = seed {
                        params.push(Value::from(rep));
                        params.push(Value::from(seed));
                        cell.push(rep);
                    }
                    let describe = || {
                        columns
                            .iter()
                            .zip(&params)
                            .map(|(c, v)| format!("{c} = {}", value_text(v)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    };
                    let fail = |message: String| SweepError::Variant {
                        id: id.clone(),
                        params: describe(),
                        message,
                    };
                    let mut doc = def.bases[base].json.clone();
                    for step in &steps {
                        apply(&mut doc, step.target, &step.value).map_err(&fail)?;
                        // Parse after each change, so that a refused value is named by the
                        // change that brought it in.
                        parse_scene(&doc).map_err(|m| {
                            fail(format!(
                                "{} = {} at {}: the scene refuses it: {m}",
                                step.source,
                                show(&step.value),
                                step.target.pointer
                            ))
                        })?;
                    }
                    if let (Some(r), Some(seed)) = (&def.repetitions, seed) {
                        let mut rng = ChaCha8Rng::seed_from_u64(seed);
                        for (target, how) in &r.perturb {
                            perturb(&mut doc, target, *how, &mut rng).map_err(&fail)?;
                        }
                    }
                    let scene = parse_scene(&doc).map_err(&fail)?;
                    for m in &def.metrics {
                        m.check(&scene).map_err(&fail)?;
                    }
                    described.push(describe());
                    scenes.push(scene);
                    variants.push(Variant {
                        id,
                        params,
                        cell,
                        scene: doc,
                    });
                }
            }
        }
        // Checking a scene builds its world (the time step depends on the bodies): the costly
        // part, done on every core. The first refusal in id order is reported.
        let checks = in_parallel(&scenes, check_variant);
        if let Some((k, message)) = checks
            .into_iter()
            .enumerate()
            .find_map(|(k, e)| e.map(|e| (k, e)))
        {
            return Err(SweepError::Variant {
                id: variants[k].id.clone(),
                params: described[k].clone(),
                message,
            });
        }
        Ok(Plan {
            def,
            columns,
            groups,
            variants,
        })
    }
}

/// What would stop a variant's run before its first step, if anything: a scene that does not
/// build, or more steps than its step cap (`guards.max_steps`) allows, judged as
/// `rapier-rods run` judges them.
fn check_variant(scene: &Scene) -> Option<String> {
    let built = match scene.build() {
        Ok(built) => built,
        Err(e) => return Some(format!("the scene is invalid: {e}")),
    };
    let cap = scene.guards.unwrap_or_default().max_steps;
    crate::app::run::step_count(scene.duration, built.time_step, cap)
        .err()
        .map(|e| e.to_string())
}
