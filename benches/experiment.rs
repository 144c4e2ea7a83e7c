//! The paper's full experiment (2 × RUNS closed-loop runs of len(φ) = 15 MPC solves each):
//! wall time and per-solve statistics. `cargo bench --bench experiment` (RUNS=100 by
//! default; e.g. `RUNS=10 cargo bench --bench experiment` for a quick look).
use riskstl::scenario::preset;
use riskstl::sim::run_experiment;
use std::time::Instant;

fn main() {
    let runs: usize = std::env::var("RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100);
    let Some(scenario) = preset("paper") else {
        eprintln!("paper preset missing");
        return;
    };
    let prepared = match scenario.prepare() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            return;
        }
    };
    let threads = if cfg!(feature = "parallel") {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        1
    };
    let started = Instant::now();
    let results = match run_experiment(&prepared.problem, runs, &mut |_| true) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            return;
        }
    };
    let wall = started.elapsed().as_secs_f64();
    println!("paper experiment: 2 x {runs} runs, {threads} threads: wall {wall:.2} s");
    for r in [&results.nominal, &results.tightened] {
        let s = &r.solve_ms;
        println!(
            "  {:<9} satisfied {:>3}/{}  fallbacks {:>3}  solves {:>5}  solve ms median {:.2} p95 {:.2} max {:.2} mean {:.2}  nodes median {} max {}",
            r.controller.as_str(),
            r.satisfied,
            r.runs,
            r.fallbacks,
            s.count,
            s.median,
            s.p95,
            s.max,
            s.mean,
            r.nodes.median,
            r.nodes.max
        );
    }
}
