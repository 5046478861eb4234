//! Writes a synthetic measurement for checking a calibration: the positions of chosen rods
//! from a run's trajectory.csv at every sample, plus seeded Gaussian noise.
//!
//!     cargo run --release --example synthetic_measurement -- TRAJECTORY.csv OUT.csv \
//!         [--rods 0,1] [--axes x,y] [--noise 0.0005] [--seed 7]

use rapier_rods::app::calibrate::synthetic::write_measurement;
use std::path::PathBuf;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: synthetic_measurement TRAJECTORY.csv OUT.csv [--rods 0,1] [--axes x] \
                 [--noise METRES] [--seed N]";
    let trajectory = PathBuf::from(args.next().ok_or(usage)?);
    let out = PathBuf::from(args.next().ok_or(usage)?);
    let (mut rods, mut axes, mut noise, mut seed) =
        (vec![0usize], vec!["x".to_string()], 5e-4, 7u64);
    while let Some(flag) = args.next() {
        let value = args
            .next()
            .ok_or_else(|| format!("{flag}: needs a value"))?;
        let bad = |what: &str| format!("{flag} {value}: {what}");
        match flag.as_str() {
            "--rods" => {
                rods = value
                    .split(',')
                    .map(|r| r.parse().map_err(|_| bad("rod indices, e.g. 0,1")))
                    .collect::<Result<_, _>>()?
            }
            "--axes" => {
                axes = value.split(',').map(str::to_string).collect();
                if axes.iter().any(|a| !["x", "y", "z"].contains(&a.as_str())) {
                    return Err(bad("axes among x, y, z"));
                }
            }
            "--noise" => {
                noise = value
                    .parse()
                    .map_err(|_| bad("a standard deviation in metres"))?;
                if !(noise >= 0.0 && f64::is_finite(noise)) {
                    return Err(bad("must be >= 0"));
                }
            }
            "--seed" => seed = value.parse().map_err(|_| bad("a whole number >= 0"))?,
            _ => return Err(format!("unknown flag {flag}; {usage}")),
        }
    }
    let axes: Vec<&str> = axes.iter().map(String::as_str).collect();
    let rows = write_measurement(&trajectory, &rods, &axes, noise, seed, &out)
        .map_err(|e| e.to_string())?;
    println!("{rows} rows written to {}", out.display());
    Ok(())
}
