//! Every ```json block of docs/system-json.md parses and builds; the paper example equals
//! the preset.
use riskstl::system::presets::{paper_agents, paper_disturbance};
use riskstl::system::SystemSpec;

fn json_blocks() -> Vec<String> {
    let doc = include_str!("../docs/system-json.md");
    let mut out = Vec::new();
    let mut current: Option<String> = None;
    for line in doc.lines() {
        match (&mut current, line.trim_start()) {
            (None, "```json") => current = Some(String::new()),
            (Some(_), "```") => out.extend(current.take()),
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            _ => {}
        }
    }
    out
}

#[test]
fn every_documented_example_builds() {
    let blocks = json_blocks();
    assert_eq!(blocks.len(), 4);
    for b in &blocks {
        let spec = SystemSpec::from_json(b).unwrap_or_else(|e| panic!("{e}\n{b}"));
        spec.build().unwrap_or_else(|e| panic!("{e}\n{b}"));
    }
    // The continuous example is the ZOH of the first one.
    let (d, _) = SystemSpec::from_json(&blocks[0]).unwrap().build().unwrap();
    let (c, _) = SystemSpec::from_json(&blocks[1]).unwrap().build().unwrap();
    assert!((d.a_at(0) - c.a_at(0)).abs().max() < 1e-15);
    assert!((d.b_at(0) - c.b_at(0)).abs().max() < 1e-15);
}

#[test]
fn documented_paper_example_is_the_preset() {
    let blocks = json_blocks();
    let (sys, w) = SystemSpec::from_json(&blocks[3]).unwrap().build().unwrap();
    let (ps, pw) = (paper_agents().unwrap(), paper_disturbance().unwrap());
    assert_eq!(sys.variables(), ps.variables());
    assert_eq!(sys.inputs(), ps.inputs());
    assert!((sys.a_at(0) - ps.a_at(0)).abs().max() < 1e-15);
    assert!((sys.b_at(0) - ps.b_at(0)).abs().max() < 1e-15);
    assert_eq!(w.unwrap(), pw);
}
