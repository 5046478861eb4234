//! The fast subset of the validation suite (`cargo run --release --example validate -- --fast`)
//! inside `cargo test --release`: the same case code (`validation/cases/`), small sizes, no
//! plots. Each case is its own test, so the cases run in parallel.
//!
//! A case passes when every gating row passes, except the rows listed in [`KNOWN_FAILURES`]:
//! findings of the validation about the model itself (they stay FAIL in the report), which
//! must go on failing here so that the list stays true.

#[path = "../validation/cases/mod.rs"]
mod cases;

use cases::Ctx;

/// (case, start of the row's quantity, why it fails).
const KNOWN_FAILURES: &[(&str, &str, &str)] = &[
    (
        "tangential",
        "Mindlin, 2.0275° from the normal: v_t'/v_t",
        "the no-slip spring returns tangential energy the partially slipping contact of \
         Kharaz's sphere takes (0.95 against 0.79)",
    ),
    (
        "tangential",
        "Mindlin, 3.9282° from the normal: v_t'/v_t",
        "the same micro-slip range (0.92 against 0.75)",
    ),
    (
        "tangential",
        "Mindlin, 0.2397° from the normal: rebound angle",
        "the same micro-slip range: the rebound angle follows v_t'/v_t (0.24° against 0.12°)",
    ),
    (
        "tangential",
        "Mindlin, 2.2945° from the normal: rebound angle",
        "the same (2.22° against 1.76°)",
    ),
    (
        "tangential",
        "Mindlin, 4.2922° from the normal: rebound angle",
        "the same (3.98° against 2.96°)",
    ),
    (
        "tangential",
        "Mindlin, 6.0025° from the normal: rebound spin",
        "the same micro-slip range: the no-slip spring spins the sphere less (56 against 136 rad/s)",
    ),
];

fn check(name: &str) {
    let f = cases::all()
        .into_iter()
        .find(|c| c.0 == name)
        .unwrap_or_else(|| panic!("no case {name}"))
        .1;
    let report = cases::run_timed(f, &Ctx::fast_no_plots());
    assert!(report.errors.is_empty(), "{name}: {:?}", report.errors);
    let known: Vec<_> = KNOWN_FAILURES.iter().filter(|k| k.0 == name).collect();
    let mut unexpected = Vec::new();
    for row in report.failures() {
        if !known.iter().any(|k| row.quantity.starts_with(k.1)) {
            unexpected.push(row.quantity.clone());
        }
    }
    for k in &known {
        let still_failing = report
            .failures()
            .iter()
            .any(|r| r.quantity.starts_with(k.1));
        assert!(
            still_failing,
            "{name}: the known failure '{}' passes now ({}); remove it from KNOWN_FAILURES \
             and from the case's README",
            k.1, k.2
        );
    }
    assert!(
        unexpected.is_empty(),
        "{name}: {} check(s) fail:\n{}",
        unexpected.len(),
        report.text_table()
    );
    let (ok, n) = report.counts();
    println!("{name}: {ok}/{n} checks pass in {:.1} s", report.seconds);
}

#[test]
fn fig4_fig5() {
    check("fig4_fig5");
}

#[test]
fn fig6() {
    check("fig6");
}

#[test]
fn force_map() {
    check("force_map");
}

#[test]
fn restitution() {
    check("restitution");
}

#[test]
fn chung_ooi() {
    check("chung_ooi");
}

#[test]
fn tangential() {
    check("tangential");
}

#[test]
fn incline() {
    check("incline");
}

#[test]
fn energy_switches() {
    check("energy_switches");
}

#[test]
fn rotation() {
    check("rotation");
}

#[test]
fn stock_vs_paper() {
    check("stock_vs_paper");
}

#[test]
fn convergence() {
    check("convergence");
}

#[test]
fn energy_balance() {
    check("energy_balance");
}
