//! Cross-platform reproducibility pins: FNV-1a hashes of the bits of seeded samples,
//! prediction covariances, G/H/L, a ZOH discretisation and a coarsening.
//!
//! These pins are NOT correctness checks (the other system tests check values against
//! closed forms and Monte Carlo); they were computed natively on x86-64 (with FMA) and
//! confirmed equal on wasm32 in Node. The same file runs natively (`cargo test`) and under
//! wasm-bindgen-test, so a platform that rounds differently fails here. A deliberate
//! change of the sampling algorithm must update the pins.
use nalgebra::{DMatrix, DVector};
use riskstl::system::presets::{paper_agents, paper_disturbance};
use riskstl::system::{discretise_zoh, Disturbance, NoiseModel};

fn fnv(h: &mut u64, values: impl IntoIterator<Item = f64>) {
    for x in values {
        for b in x.to_bits().to_le_bytes() {
            *h ^= u64::from(b);
            *h = h.wrapping_mul(0x100000001b3);
        }
    }
}

const OFFSET: u64 = 0xcbf29ce484222325;

#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
#[cfg_attr(not(target_arch = "wasm32"), test)]
fn paper_student_t_samples_are_pinned() {
    let mut h = OFFSET;
    let mut s = paper_disturbance().unwrap().sampler(42).unwrap();
    for x in s.samples(2000) {
        fnv(&mut h, x.iter().copied());
    }
    assert_eq!(h, 7597213047383198157);
}

#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
#[cfg_attr(not(target_arch = "wasm32"), test)]
fn gaussian_uniform_student_samples_are_pinned() {
    let mut h = OFFSET;
    let f = DMatrix::from_fn(3, 3, |i, j| ((i * 7 + j * 3) % 5) as f64 / 3.0 - 0.4);
    let cov = &f * f.transpose();
    let mean = DVector::from_vec(vec![0.1, -0.2, 0.3]);
    for model in [
        NoiseModel::Gaussian,
        NoiseModel::Uniform,
        NoiseModel::StudentT { nu: 4.5 },
    ] {
        let d = Disturbance::new(mean.clone(), cov.clone(), model).unwrap();
        for x in d.sampler(7).unwrap().samples(2000) {
            fnv(&mut h, x.iter().copied());
        }
    }
    assert_eq!(h, 2622736120617832239);
}

#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
#[cfg_attr(not(target_arch = "wasm32"), test)]
fn covariances_and_ghl_are_pinned() {
    let mut h = OFFSET;
    let sys = paper_agents().unwrap();
    let w = paper_disturbance().unwrap();
    for p in sys.prediction_covariances(w.cov(), 0, 30).unwrap() {
        fnv(&mut h, p.iter().copied());
    }
    let (g, hh, l) = sys.ghl(20);
    fnv(&mut h, g.iter().chain(hh.iter()).chain(l.iter()).copied());
    assert_eq!(h, 3205934319245452277);
}

#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
#[cfg_attr(not(target_arch = "wasm32"), test)]
fn zoh_and_coarsen_are_pinned() {
    let mut h = OFFSET;
    let ac = DMatrix::from_fn(8, 8, |i, j| ((i * 3 + j * 5) % 7) as f64 / 4.0 - 0.7);
    let bc = DMatrix::from_fn(8, 4, |i, j| ((i + 2 * j) % 3) as f64 - 1.0);
    let (ad, bd) = discretise_zoh(&ac, &bc, 0.3).unwrap();
    fnv(&mut h, ad.iter().chain(bd.iter()).copied());
    let c = paper_agents().unwrap().coarsen(2).unwrap();
    fnv(&mut h, c.a_at(0).iter().chain(c.b_at(0).iter()).copied());
    assert_eq!(h, 4070257506735240580);
}
