//! The validation suite of rapier-rods (issue 4).
//!
//! ```text
//! cargo run --release --example validate                 # every case, full size
//! cargo run --release --example validate -- --fast       # the fast subset (as in cargo test)
//! cargo run --release --example validate -- fig6 incline # some cases
//! cargo run --release --example validate -- --out DIR    # report folder
//! ```
//!
//! Prints PASS/FAIL per case with measured and expected numbers, and writes a markdown report
//! with PNG plots: `validation/report/` for a full run of every case, `validation/report-fast/`
//! with `--fast`, `validation/report-partial/` for a subset of cases (the last two are not
//! kept in git). Each case's parameters, expected values with their sources and tolerances
//! are in `validation/<case>/README.md`. Exit status 1 if a case fails.

#[path = "cases/mod.rs"]
mod cases;

use cases::{crate_root, CaseReport, Ctx};
use rapier_rods::app::output::write_atomic;
use std::path::PathBuf;
use std::time::Instant;

const LESSONS: &str = include_str!("lessons.md");

fn usage(names: &[&str]) -> String {
    format!(
        "usage: validate [--fast] [--out DIR] [CASE...]\ncases: {}",
        names.join(" ")
    )
}

fn main() {
    let all = cases::all();
    let names: Vec<&str> = all.iter().map(|c| c.0).collect();
    let mut fast = false;
    let mut out: Option<PathBuf> = None;
    let mut chosen: Vec<String> = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--fast" => fast = true,
            "--out" => match args.next() {
                Some(d) => out = Some(PathBuf::from(d)),
                None => {
                    eprintln!("--out needs a folder\n{}", usage(&names));
                    std::process::exit(2);
                }
            },
            "-h" | "--help" => {
                println!("{}", usage(&names));
                return;
            }
            name if names.contains(&name) => chosen.push(name.to_string()),
            other => {
                eprintln!("unknown case or option '{other}'\n{}", usage(&names));
                std::process::exit(2);
            }
        }
    }
    let subset = !chosen.is_empty();
    let out = out.unwrap_or_else(|| {
        let v = crate_root().join("validation");
        if fast {
            v.join("report-fast")
        } else if subset {
            v.join("report-partial")
        } else {
            v.join("report")
        }
    });
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("cannot create {}: {e}", out.display());
        std::process::exit(2);
    }
    if !subset {
        // a run of every case rewrites the whole folder: drop plots of earlier versions
        if let Ok(entries) = std::fs::read_dir(&out) {
            for e in entries.flatten() {
                if e.path().extension().is_some_and(|x| x == "png") {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
    }
    let ctx = Ctx {
        fast,
        out: Some(out.clone()),
    };
    let t0 = Instant::now();
    let mut reports: Vec<CaseReport> = Vec::new();
    for (name, f) in &all {
        if subset && !chosen.iter().any(|c| c == name) {
            continue;
        }
        println!("== {name} ...");
        let r = cases::run_timed(*f, &ctx);
        let (ok, n) = r.counts();
        println!(
            "== {name}: {} ({ok}/{n} checks pass, {:.1} s) {}",
            if r.passed() { "PASS" } else { "FAIL" },
            r.seconds,
            r.title
        );
        print!("{}", r.text_table());
        reports.push(r);
    }
    let total = t0.elapsed().as_secs_f64();
    let failed: Vec<&str> = reports
        .iter()
        .filter(|r| !r.passed())
        .map(|r| r.name.as_str())
        .collect();
    println!();
    for r in &reports {
        let (ok, n) = r.counts();
        println!(
            "{:<16} {}  {ok}/{n}  {:.1} s",
            r.name,
            if r.passed() { "PASS" } else { "FAIL" },
            r.seconds
        );
    }
    println!(
        "total {total:.1} s; report: {}",
        out.join("README.md").display()
    );
    let text = report_markdown(&reports, fast, subset, total);
    if let Err(e) = write_atomic(&out.join("README.md"), |w| w.write_all(text.as_bytes())) {
        eprintln!("{e}");
        std::process::exit(2);
    }
    if !failed.is_empty() {
        println!("FAILED: {}", failed.join(", "));
        std::process::exit(1);
    }
}

fn report_markdown(reports: &[CaseReport], fast: bool, subset: bool, total: f64) -> String {
    let mut s = String::from("# Validation report\n\n");
    s.push_str(&format!(
        "Written by `cargo run --release --example validate{}` ({} mode{}); total run time \
         {:.0} s on {} core(s). Each case's parameters, the sources of its expected values and \
         its tolerances are in `validation/<case>/README.md`; rows marked `report` are \
         measured without a pass/fail criterion, `(pass)`/`(fail)` rows are judged but do not \
         decide the case (the stock-rapier column of `stock_vs_paper`).\n\n",
        if fast { " -- --fast" } else { "" },
        if fast { "fast" } else { "full" },
        if subset {
            ", a subset of the cases"
        } else {
            ""
        },
        total,
        std::thread::available_parallelism().map_or(1, |n| n.get()),
    ));
    s.push_str("| case | result | checks passed | time (s) | what |\n|---|:---:|---:|---:|---|\n");
    for r in reports {
        let (ok, n) = r.counts();
        s.push_str(&format!(
            "| [{0}](#{0}) | {1} | {ok}/{n} | {2:.1} | {3} |\n",
            r.name,
            if r.passed() { "PASS" } else { "**FAIL**" },
            r.seconds,
            r.title
        ));
    }
    for r in reports {
        s.push_str(&format!(
            "\n## {}\n\n{} — **{}**. Parameters, sources, tolerances: [{}/README.md](../{}/README.md).\n\n",
            r.name,
            r.title,
            if r.passed() { "PASS" } else { "FAIL" },
            r.name,
            r.name
        ));
        s.push_str(&r.markdown_table());
        for e in &r.errors {
            s.push_str(&format!("\n**Error:** {e}\n"));
        }
        for n in &r.notes {
            s.push('\n');
            s.push_str(n);
            s.push('\n');
        }
        for (file, caption) in &r.plots {
            s.push_str(&format!("\n![{caption}]({file})\n\n*{caption}*\n"));
        }
    }
    s.push('\n');
    s.push_str(LESSONS);
    s
}
