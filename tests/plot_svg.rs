//! SVG figures: regions read off the predicates, and the structure of Fig. 1.
use riskstl::plot::{
    experiment_svg, histogram, panel_svg, quantile_of, regions, robustness_histogram_svg,
    time_plot_svg, time_series, trajectories_svg, workspace, Panel, RegionKind,
};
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
fn figure_has_two_panels_with_regions_trajectories_starts_and_a_legend() {
    let mut s = preset("paper").expect("preset");
    s.solver.node_limit = 8;
    let p = s.prepare().expect("valid");
    let mut r = results(&p, 2);
    // one violating run in each panel, the other satisfying
    for runs in [&mut r.nominal_runs, &mut r.tightened_runs] {
        runs[0].satisfied = true;
        runs[1].satisfied = false;
    }
    let svg = experiment_svg(&p, &r).expect("svg");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // per panel: one start circle per agent, one end dot per run and agent, and the
    // legend's start ring and end dot
    // (an end outside the frame is not drawn, and the panel then says so)
    let circles = count(&svg, "circle");
    assert!((2 * (2 + 2)..=2 * (2 + 2 * 2 + 2)).contains(&circles));
    assert!(circles == 2 * (2 + 2 * 2 + 2) || svg.contains("leave the frame"));
    assert!(svg.contains("Type 1 (nominal)") && svg.contains("Type 2 (risk-tightened)"));
    assert_eq!(svg.matches("x [m]").count(), 2);
    assert_eq!(svg.matches("y [m]").count(), 2);
    // the legend names the agents, the markers and the regions by their definitions
    for word in [
        "agent 1",
        "agent 2",
        "satisfies φ",
        "violates φ",
        "start",
        "end",
        "avoid1, avoid2",
        "reach",
    ] {
        let text = format!("\n{word}\n</text>");
        assert_eq!(svg.matches(&text).count(), 2, "{word} once per panel");
    }
    assert!(
        svg.contains("#D62728") && svg.contains("#2CA02C"),
        "obstacle red and goal green"
    );
    // satisfying runs blue (31,119,180), violating warm (230,85,13) and drawn later (on top)
    let last_blue = svg.rfind("#1F77B4").expect("a satisfying run");
    let first_warm = svg.find("#E6550D").expect("a violating run");
    let second_panel = svg.find("Type 2").expect("second caption");
    assert!(
        first_warm < second_panel && last_blue > first_warm,
        "two panels"
    );
    let first_panel = &svg[..second_panel];
    assert!(first_panel.rfind("#1F77B4") < first_panel.rfind("#E6550D"));
    // tick labels are 14 px
    // every text at least 12 px (plotters writes the asked size / 1.24)
    let sizes: Vec<f64> = svg
        .split("font-size=\"")
        .skip(1)
        .filter_map(|t| t.split('"').next()?.parse().ok())
        .collect();
    assert!(
        !sizes.is_empty() && sizes.iter().all(|&f| f >= 12.0),
        "{sizes:?}"
    );
    let hist = robustness_histogram_svg(&r).expect("histogram");
    assert!(hist.contains("robustness") && hist.contains("nominal") && hist.contains("tightened"));
}

#[test]
fn axes_on_the_workspace_and_runs_leaving_it_are_counted() {
    let mut s = preset("paper").expect("preset");
    s.solver.node_limit = 8;
    let p = s.prepare().expect("valid");
    let r = results(&p, 1);
    // 199 copies of a run and one that drifts 100 m to the right
    let base = r.nominal_runs[0].clone();
    let mut runs: Vec<_> = (0..200)
        .map(|i| {
            let mut run = base.clone();
            run.run = i;
            run
        })
        .collect();
    for st in &mut runs[199].fine_states {
        st[0] += 100.0;
    }
    let refs: Vec<_> = runs.iter().collect();
    let ((x0, x1), (y0, y1)) = workspace(&p, &refs);
    // the box of the regions and starts, x in [-2, 2.5], y in [-1, 0.5], is inside; the
    // drifting run is not
    assert!(
        x0 < -2.0 && x1 > 2.5 && y0 < -1.0 && y1 > 0.5,
        "{x0} {x1} {y0} {y1}"
    );
    assert!(x1 < 10.0, "the outlier does not stretch the axes: {x1}");
    let svg = trajectories_svg(&p, &[("runs", runs.as_slice())]).expect("svg");
    assert!(
        svg.contains("1 of 200 runs leave the frame"),
        "note under the panel"
    );
    let (_, info) = panel_svg(
        &p,
        &Panel {
            title: "t".into(),
            runs: &runs,
            highlight: Some(3),
        },
        workspace(&p, &refs),
        390,
    )
    .expect("panel");
    assert_eq!((info.clipped, info.runs), (1, 200));
    let [l, t, rr, b] = info.frame;
    assert!(l > 0 && t > 0 && rr <= 390 && b > t);
}

#[test]
fn time_plot_quantiles_by_hand() {
    // median, δ- and (1-δ)-quantiles with linear interpolation
    let v = [3.0, 1.0, 2.0, 5.0, 4.0];
    assert_eq!(quantile_of(&v, 0.5), Some(3.0));
    assert_eq!(quantile_of(&v, 0.1), Some(1.4));
    assert_eq!(quantile_of(&v, 0.9), Some(4.6));
    assert_eq!(quantile_of(&[], 0.5), None);
    let mut s = preset("reach-avoid").expect("preset");
    s.solver.node_limit = 8;
    let p = s.prepare().expect("valid");
    let r = results(&p, 3);
    let ts = time_series(&p, &r.tightened_runs, true);
    let avoid = ts.iter().find(|t| t.name == "avoid").expect("avoid");
    assert_eq!(avoid.delta, 0.05);
    assert_eq!(avoid.t.len(), p.problem.mpc.steps + 1);
    // at step 0 every run starts at (0, 1.5): avoid's robustness there is max(1 - 0, ...)
    // = the distance to the nearest half-plane x <= 1: 1 - 0 = 1
    assert_eq!(avoid.median[0], Some(1.0));
    assert!(avoid.margin.iter().all(|m| *m >= 0.0) && avoid.margin[0] == 0.0);
    assert!(
        avoid.margin.last() > Some(&0.0),
        "margins grow with the prediction"
    );
    let svg = time_plot_svg(&p, &r.tightened_runs, true, 700, "t").expect("svg");
    assert!(svg.contains("Lemma 1 margin") && svg.contains("median") && svg.contains("avoid"));
}
