//! The three bulk flows of issue 10, run at full size and collected (see `docs/bulk.md`):
//!
//! ```text
//! cargo build --release --bin rapier-rods --example bulk
//! target/release/examples/bulk packing [--quick] [--work DIR]   # scenes/bulk_packing.json
//! target/release/examples/bulk hopper  [--quick] [--work DIR]   # scenes/bulk_hopper.json
//! target/release/examples/bulk shear   [--quick] [--work DIR]   # scenes/bulk_drum.json
//! ```
//!
//! Each variant is a scene derived from the shipped one, run as `rapier-rods run` in
//! `WORK/<case>/<variant>/` (default WORK: `out/bulk`); a variant whose folder already holds
//! the finished run of the same scene is not run again. The results go to
//! `validation/bulk_<case>/` (committed; `--quick` writes to `WORK/<case>-quick/` instead), where
//! `cargo run --release --example validate -- bulk_<case>` judges them.

mod common;
mod hopper;
mod packing;
mod shear;

use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let case = args.first().cloned().unwrap_or_default();
    let quick = args.iter().any(|a| a == "--quick");
    let work = args
        .iter()
        .position(|a| a == "--work")
        .and_then(|i| args.get(i + 1))
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("out/bulk"));
    // absolute: a discharge's scene names the fill's packing, read relative to the scene
    let work = std::path::absolute(&work).unwrap_or(work);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let results = |name: &str| {
        if quick {
            work.join(format!("{name}-quick"))
        } else {
            root.join("validation").join(format!("bulk_{name}"))
        }
    };
    let outcome = match case.as_str() {
        "packing" => packing::run(
            &root.join("scenes/bulk_packing.json"),
            &work.join("packing"),
            &results("packing"),
            quick,
        ),
        "hopper" => hopper::run(
            &root,
            &work.join("hopper"),
            &results("hopper"),
            quick,
            args.iter().any(|a| a == "--full"),
        ),
        "shear" => shear::run(&root, &work.join("shear"), &results("shear"), quick),
        other => Err(format!("unknown case {other:?}: packing, hopper or shear")),
    };
    if let Err(e) = outcome {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
