//! A seeded fuzz test of the command line: a few hundred mutations of the shipped scenes
//! (numbers swapped for hostile values, keys deleted or added, types changed, arrays emptied
//! or duplicated), each run for a few steps with files. Each must end, within a time limit,
//! in exit code 0 with a finite summary or in exit code 1 with one clear error line; never a
//! panic or a signal; every file it leaves is whole. At least 95% of the errors name the
//! mutated field (JSON type errors by their path, e.g. `rods[3].axis`); the others name a
//! consequence (the rod an axis change makes overlap a wall). `FUZZ_SHOW=1` prints those.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const MUTATIONS: usize = 300;
const WORKERS: usize = 3;
const TIME_LIMIT: Duration = Duration::from_secs(30);

/// A step into a JSON value.
#[derive(Clone, Debug)]
enum Key {
    Field(String),
    Index(usize),
}

fn paths(v: &Value, prefix: &mut Vec<Key>, out: &mut Vec<Vec<Key>>) {
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                prefix.push(Key::Field(k.clone()));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                prefix.push(Key::Index(i));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[Key]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k {
        Key::Field(f) => &mut v[f.as_str()],
        Key::Index(i) => &mut v[*i],
    })
}

const HOSTILE: [f64; 14] = [
    0.0, -1.0, 1e-320, 5e-324, 1e308, -1e308, 1e-300, 1e300, 1e-9, 1e9, 0.5, 2.0, 1e-3, 1e3,
];

/// Mutates one place of `scene`; returns the name of the field it touched (the last object
/// key on its path).
fn mutate(scene: &mut Value, rng: &mut ChaCha8Rng) -> String {
    let mut all = Vec::new();
    paths(scene, &mut Vec::new(), &mut all);
    let path = all[rng.random_range(0..all.len())].clone();
    let field = path
        .iter()
        .rev()
        .find_map(|k| match k {
            Key::Field(f) => Some(f.clone()),
            Key::Index(_) => None,
        })
        .unwrap_or_default();
    let target = at(scene, &path);
    let choice = rng.random_range(0..10);
    *target = match (choice, target.clone()) {
        (0..=4, Value::Number(n)) => {
            let x = n.as_f64().unwrap();
            let scaled = [x * 1e6, x * 1e-6, -x, x + 1e-9][rng.random_range(0..4)];
            let v = if rng.random_bool(0.6) {
                HOSTILE[rng.random_range(0..HOSTILE.len())]
            } else {
                scaled
            };
            json!(v)
        }
        (0..=2, Value::String(_)) => {
            let texts = ["", "unknown", "-", "brass-abs", "auto", "paper"];
            json!(texts[rng.random_range(0..texts.len())])
        }
        (0..=2, Value::Array(mut items)) if !items.is_empty() => {
            match rng.random_range(0..3) {
                0 => items.clear(),
                1 => {
                    let first = items[0].clone();
                    items.push(first);
                }
                _ => {
                    items.pop();
                }
            }
            Value::Array(items)
        }
        (0..=1, Value::Object(mut map)) => {
            if rng.random_bool(0.5) && !map.is_empty() {
                let k = map
                    .keys()
                    .nth(rng.random_range(0..map.len()))
                    .unwrap()
                    .clone();
                map.remove(&k);
            } else {
                map.insert("unexpected_key".to_string(), json!(1));
            }
            Value::Object(map)
        }
        _ => {
            let others = [
                json!(null),
                json!("text"),
                json!(true),
                json!([]),
                json!({}),
                json!([1, 2]),
                json!(-3),
            ];
            others[rng.random_range(0..others.len())].clone()
        }
    };
    field
}

#[derive(Debug)]
enum Outcome {
    Ran,
    Refused { named: bool },
}

fn check_whole(dir: &Path, label: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut files: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
    if let Ok(vtk) = std::fs::read_dir(dir.join("vtk")) {
        files.extend(vtk.map(|e| e.unwrap().path()));
    }
    for p in files {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "{label}: {name} left behind");
        if name.ends_with(".csv") {
            let text = std::fs::read_to_string(&p).unwrap();
            assert!(text.ends_with('\n'), "{label}: {name} ends mid-row");
            let width = text.lines().next().unwrap().split(',').count();
            assert!(
                text.lines().all(|l| l.split(',').count() == width),
                "{label}: {name}"
            );
        }
        if name.ends_with(".json") || name.ends_with(".series") || name.ends_with(".pvd") {
            let text = std::fs::read_to_string(&p).unwrap();
            assert!(!text.is_empty(), "{label}: {name} is empty");
        }
    }
}

fn run_one(k: usize, scene: &Value, fields: &[String], root: &Path) -> Outcome {
    let label = format!("mutation {k} ({fields:?})");
    let dir = root.join(format!("m{k}"));
    let file = root.join(format!("m{k}.json"));
    std::fs::write(&file, scene.to_string()).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rapier-rods"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&dir)
        .args(["--quiet", "--steps", "20"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if started.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            panic!("{label}: still running after {TIME_LIMIT:?}: {scene}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert!(!stderr.contains("panicked"), "{label}: {stderr}\n{scene}");
    check_whole(&dir, &label);
    match status.code() {
        Some(0) => {
            let summary: Value =
                serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                    .unwrap();
            let energy = summary["energy_end"].as_f64();
            assert!(energy.is_some_and(f64::is_finite), "{label}: {summary}");
            Outcome::Ran
        }
        Some(1) => {
            let errors: Vec<&str> = stderr
                .lines()
                .filter(|l| l.starts_with("error: "))
                .collect();
            assert_eq!(errors.len(), 1, "{label}: {stderr}");
            assert!(!dir.join("summary.json").exists(), "{label}");
            let named = fields
                .iter()
                .any(|f| !f.is_empty() && errors[0].contains(f.as_str()));
            if !named && std::env::var_os("FUZZ_SHOW").is_some() {
                let shown: String = errors[0].chars().take(300).collect();
                eprintln!("UNNAMED {fields:?}: {shown}");
            }
            Outcome::Refused { named }
        }
        other => panic!("{label}: exit {other:?}: {stderr}\n{scene}"),
    }
}

#[test]
fn mutated_scenes_end_in_a_clear_error_or_a_finite_run() {
    let root = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rapier-rods-fuzz");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let scenes: Vec<Value> = ["a", "b", "c"]
        .iter()
        .flat_map(|arr| ["brass", "acrylic"].map(|m| format!("chute_{m}_{arr}.json")))
        .map(|name| {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenes")
                .join(name);
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let cases: Vec<(usize, Value, Vec<String>)> = (0..MUTATIONS)
        .map(|k| {
            let mut scene = scenes[k % scenes.len()].clone();
            let mut fields = vec![mutate(&mut scene, &mut rng)];
            if rng.random_bool(0.3) {
                fields.push(mutate(&mut scene, &mut rng));
            }
            (k, scene, fields)
        })
        .collect();
    let started = Instant::now();
    let outcomes: Vec<(String, Outcome)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..WORKERS)
            .map(|w| {
                let (cases, root) = (&cases, &root);
                s.spawn(move || {
                    cases
                        .iter()
                        .skip(w)
                        .step_by(WORKERS)
                        .map(|(k, scene, fields)| {
                            (fields.join("+"), run_one(*k, scene, fields, root))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    let ran = outcomes
        .iter()
        .filter(|(_, o)| matches!(o, Outcome::Ran))
        .count();
    let refused = outcomes.len() - ran;
    let named = outcomes
        .iter()
        .filter(|(_, o)| matches!(o, Outcome::Refused { named: true }))
        .count();
    println!(
        "{} mutations in {:.1} s: {ran} finite runs, {refused} errors ({named} naming the mutated field)",
        outcomes.len(),
        started.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&root);
    assert_eq!(outcomes.len(), MUTATIONS);
    // the mix is not degenerate: both outcomes occur
    assert!(
        ran > MUTATIONS / 10 && refused > MUTATIONS / 10,
        "{ran} / {refused}"
    );
    // the rest name a consequence: a changed axis or length makes rods[i] overlap a wall
    assert!(
        named * 20 >= refused * 19,
        "only {named} of {refused} errors name the field"
    );
}
