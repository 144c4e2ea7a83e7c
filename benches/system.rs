//! Timings of the system layer (plain harness; run with
//! `cargo bench --no-default-features --bench system`): sampling the paper's Student-t
//! disturbance, prediction covariances over a 30-step horizon, G/H/L, ZOH of the 8-state
//! system and one coarsening.
use nalgebra::DMatrix;
use riskstl::system::presets::{paper_agents, paper_disturbance};
use riskstl::system::{discretise_zoh, Disturbance, NoiseModel};
use std::hint::black_box;
use std::time::Instant;

/// Run `f` `reps` times and print the mean time per call.
fn time<T>(name: &str, reps: u32, mut f: impl FnMut() -> T) {
    black_box(f()); // warm-up
    let start = Instant::now();
    for _ in 0..reps {
        black_box(f());
    }
    let per = start.elapsed().as_secs_f64() / f64::from(reps);
    println!("{name:<48} {:>12.3} us", per * 1e6);
}

fn main() {
    let sys = paper_agents().expect("preset");
    let w = paper_disturbance().expect("preset");
    let gauss =
        Disturbance::new(w.mean().clone(), w.cov().clone(), NoiseModel::Gaussian).expect("valid");
    let mut st = w.sampler(1).expect("valid");
    let mut sg = gauss.sampler(1).expect("valid");
    time("sample 10^4 Student-t (nu=3), 8 states", 20, || {
        st.samples(10_000)
    });
    time("sample 10^4 Gaussian, 8 states", 20, || sg.samples(10_000));
    time("prediction_covariances 8 states, k = 30", 200, || {
        sys.prediction_covariances(w.cov(), 0, 30)
    });
    time("ghl(30) 8 states, 4 inputs", 200, || sys.ghl(30));
    let mut ac = DMatrix::zeros(8, 8);
    let mut bc = DMatrix::zeros(8, 4);
    for agent in 0..2 {
        for axis in 0..2 {
            ac[(4 * agent + axis, 4 * agent + 2 + axis)] = 1.0;
            bc[(4 * agent + 2 + axis, 2 * agent + axis)] = 1.0;
        }
    }
    time("discretise_zoh 8 states, 4 inputs", 2000, || {
        discretise_zoh(&ac, &bc, 0.1)
    });
    time("coarsen(2) + Disturbance::coarsen", 2000, || {
        (sys.coarsen(2), w.coarsen(&sys, 2))
    });
}
