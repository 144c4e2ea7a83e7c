//! Writes the STL planning benchmark suite (`problems.rs`) as scenario files for
//! `scripts/bench-stl-suite`, which exports each first MPC step to MPS and compares our
//! branch and bound with HiGHS and Gurobi on it.
//!
//! ```text
//! cargo bench --bench stl-suite -- list  [quick|full|fixtures]
//! cargo bench --bench stl-suite -- write DIR [quick|full|fixtures|sweep]
//! cargo bench --bench stl-suite -- fixtures
//! ```
//! `write` creates `DIR/NAME.json` per instance and `DIR/index.json`, the list of
//! `{name, family, t, cost, seed, file}`; `fixtures` rewrites
//! `tests/fixtures/scenarios/suite/` (scenario files only, pinned by
//! `tests/suite_fixtures.rs`). Without arguments (a plain `cargo bench`) it lists the
//! quick set.

#[allow(dead_code)]
mod problems;

use problems::{Instance, Set};
use std::path::Path;

fn usage() -> ! {
    eprintln!("usage: cargo bench --bench stl-suite -- list|write DIR [quick|full|fixtures|sweep] | fixtures");
    std::process::exit(2)
}

fn set(name: Option<&str>) -> Vec<Instance> {
    match name.map(Set::parse) {
        None => Set::Quick.instances(),
        Some(Some(s)) => s.instances(),
        Some(None) => usage(),
    }
}

/// The fixture directory, relative to the crate root (where `cargo bench` runs).
const FIXTURES: &str = "tests/fixtures/scenarios/suite";

fn write_scenarios(dir: &Path, instances: &[Instance]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for i in instances {
        std::fs::write(dir.join(format!("{}.json", i.name())), i.scenario_json())?;
    }
    Ok(())
}

fn write(dir: &Path, instances: &[Instance]) -> std::io::Result<()> {
    write_scenarios(dir, instances)?;
    let mut index = Vec::new();
    for i in instances {
        let file = format!("{}.json", i.name());
        index.push(serde_json::json!({
            "name": i.name(),
            "family": i.family.name(),
            "t": i.t,
            "cost": i.cost.tag(),
            "seed": i.seed,
            "file": file,
        }));
    }
    let text = serde_json::to_string_pretty(&index).expect("plain data serialises");
    std::fs::write(dir.join("index.json"), text + "\n")
}

fn main() {
    // `cargo bench` passes `--bench` to harness-less benchmarks
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args.as_slice() {
        [] | ["list"] | ["list", _] => {
            for i in set(args.get(1).copied()) {
                println!("{}", i.name());
            }
        }
        ["write", dir] | ["write", dir, _] => {
            let instances = set(args.get(2).copied());
            if let Err(e) = write(Path::new(dir), &instances) {
                eprintln!("cannot write {dir}: {e}");
                std::process::exit(1);
            }
            println!(
                "wrote {} scenarios and index.json to {dir}",
                instances.len()
            );
        }
        ["fixtures"] => {
            let instances = Set::Fixtures.instances();
            if let Err(e) = write_scenarios(Path::new(FIXTURES), &instances) {
                eprintln!("cannot write {FIXTURES}: {e}");
                std::process::exit(1);
            }
            println!("wrote {} scenarios to {FIXTURES}", instances.len());
        }
        _ => usage(),
    }
}
