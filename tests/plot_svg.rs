//! SVG figures: regions read off the predicates, and the structure of Fig. 1.
use riskstl::plot::{experiment_svg, histogram, regions, robustness_histogram_svg, RegionKind};
use riskstl::scenario::{preset, Prepared};
use riskstl::sim::{run_experiment, ExperimentResults};

fn prepared(name: &str) -> Prepared {
    preset(name).expect("preset").prepare().expect("valid")
}

#[test]
fn paper_regions_are_the_obstacle_and_the_goal() {
    let r = regions(&prepared("paper"));
    // avoid1 and avoid2 describe the same square: drawn once
    assert_eq!(r.len(), 2, "{r:?}");
    let obstacle = r
        .iter()
        .find(|b| b.kind == RegionKind::Obstacle)
        .expect("obstacle");
    assert_eq!((obstacle.x, obstacle.y), ((-0.5, 0.5), (-0.5, 0.5)));
    let goal = r.iter().find(|b| b.kind == RegionKind::Goal).expect("goal");
    assert_eq!((goal.x, goal.y), ((1.5, 2.5), (-0.5, 0.5)));
}

#[test]
fn open_sides_stay_infinite() {
    let r = regions(&prepared("narrow-passage"));
    let top = r.iter().find(|b| b.name == "wall_top").expect("top wall");
    assert_eq!(top.kind, RegionKind::Obstacle);
    assert_eq!((top.x, top.y), ((1.0, 2.0), (0.3, f64::INFINITY)));
    let bottom = r
        .iter()
        .find(|b| b.name == "wall_bottom")
        .expect("bottom wall");
    assert_eq!(bottom.y, (f64::NEG_INFINITY, -0.3));
}

#[test]
fn histogram_counts_by_hand() {
    // bins of width 0.5 over [0, 2): 0.1, 0.2 | 0.7 | - | 1.9 ; 2.0 and NaN are outside
    let c = histogram(&[0.1, 0.2, 0.7, 1.9, 2.0, f64::NAN], (0.0, 2.0), 4);
    assert_eq!(c, [2, 1, 0, 1]);
}

fn results(p: &Prepared, runs: usize) -> ExperimentResults {
    run_experiment(&p.problem, runs, &mut |_| true).expect("runs")
}

fn count(svg: &str, tag: &str) -> usize {
    svg.matches(&format!("<{tag}")).count()
}

#[test]
fn figure_has_two_panels_with_regions_trajectories_and_starts() {
    let mut s = preset("paper").expect("preset");
    s.solver.node_limit = 8;
    let p = s.prepare().expect("valid");
    let r = results(&p, 2);
    let svg = experiment_svg(&p, &r).expect("svg");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // one start circle per agent per panel
    assert_eq!(count(&svg, "circle"), 2 * 2);
    // both captions, both axis labels in each panel
    assert!(svg.contains("Type 1 (nominal)") && svg.contains("Type 2 (risk-tightened)"));
    assert_eq!(svg.matches("x [m]").count(), 2);
    assert_eq!(svg.matches("y [m]").count(), 2);
    // obstacle red (214,39,40) and goal green (44,160,44) appear
    assert!(
        svg.contains("#D62728") && svg.contains("#2CA02C"),
        "colours"
    );
    // agent 1 solid blue lines: one polyline per run per panel
    let blue = svg
        .lines()
        .filter(|l| l.contains("<polyline") && l.contains("#1F77B4"))
        .count();
    assert_eq!(blue, 2 * 2);
    // agent 2 is dashed: many short orange segments
    let orange = svg.lines().filter(|l| l.contains("#FF7F0E")).count();
    assert!(orange > 2 * 2, "dashes: {orange}");
    let hist = robustness_histogram_svg(&r).expect("histogram");
    assert!(hist.contains("robustness") && hist.contains("nominal") && hist.contains("tightened"));
}
