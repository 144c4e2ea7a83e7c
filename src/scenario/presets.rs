//! Built-in scenarios: the paper's experiment (Section VI, eq. ex_formula) and two
//! smaller single-agent problems.
//!
//! Each preset is one JSON file in `src/scenario/presets/` (the format of
//! `docs/scenario.md`), compiled in with `include_str!`; the tests read the same files.
//! Choices the paper leaves open (initial states, input bounds, the formation's risk
//! bound, the exact goal cost, state bounds, solver limits) follow issue 5 and are listed
//! in each preset's `description` and in `docs/scenario.md`.

use super::format::Scenario;

/// Names accepted by [`preset`]: `src/scenario/presets/NAME.json`.
pub const PRESETS: &[&str] = &["paper", "reach-avoid", "narrow-passage"];

/// The JSON text of each preset, in [`PRESETS`] order.
const FILES: [&str; 3] = [
    include_str!("presets/paper.json"),
    include_str!("presets/reach-avoid.json"),
    include_str!("presets/narrow-passage.json"),
];

/// The JSON text of the built-in scenario `name`, as compiled in.
pub fn preset_json(name: &str) -> Option<&'static str> {
    let i = PRESETS.iter().position(|n| *n == name)?;
    FILES.get(i).copied()
}

/// The built-in scenario of that name.
///
/// ```
/// let s = riskstl::scenario::preset("reach-avoid").unwrap();
/// assert_eq!(s.agents.len(), 1);
/// assert!(riskstl::scenario::preset("nope").is_none());
/// ```
pub fn preset(name: &str) -> Option<Scenario> {
    let parsed = Scenario::from_json(preset_json(name)?);
    // every file is read by tests/scenario_fixtures.rs, so it parses
    debug_assert!(parsed.is_ok(), "preset {name}: {parsed:?}");
    parsed.ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_name_has_a_file_and_parses() {
        assert_eq!(PRESETS.len(), FILES.len());
        for name in PRESETS {
            let s = preset(name).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(s.name, *name);
        }
    }
}
