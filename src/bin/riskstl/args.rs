//! The grammar of the command line (clap derive, laid out as ruff's `args.rs`): one
//! [`Command`] enum with one `*Args` struct per subcommand. Doc comments are the help
//! text; enums are `ValueEnum`s (the library's own where it has one). Value parsers check
//! ranges here, so that a bad flag is a usage error naming the flag (exit 2), never an
//! error from deep inside the library.
//!
//! Arguments are read with `args_os`: a path may be any byte string, and a non-UTF-8 value
//! where text is expected (a formula, a preset name) is a usage error.
//!
//! Growing the command line: a new subcommand is one more `Command` variant and one more
//! `*Args` struct; the Monte Carlo options shared by `experiment` and later commands that
//! run or merge experiments (`sweep`, `merge`, `--shard K/M`) are [`RunArgs`] and
//! [`OutputArgs`], flattened into each.
use clap::{Args, Parser, Subcommand, ValueEnum};
use clap_complete::Shell;
use riskstl::milp::LpEngine;
use riskstl::mpc::ControllerKind;
use riskstl::risk::{RiskMeasure, TighteningMethod};
use std::path::PathBuf;

/// Control design under risk-based Signal Temporal Logic.
///
/// Every command prints JSON on stdout (`completions` prints a shell script, `milp export`
/// without --out the MPS text). User errors go to stderr, parse errors with a caret under
/// the offending text, and exit with code 2.
#[derive(Debug, Parser)]
#[command(
    name = "riskstl",
    version,
    propagate_version = true,
    after_help = "FORMULA is the formula text itself or @path/to/file.stl.\n\
                  Examples of every command: README.md, section \"The command line\"."
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Parse a formula: its negation normal form, length, predicates and variables.
    Parse(ParseArgs),
    /// Evaluate a formula on a trace (CSV): satisfaction, robustness, robustness signal.
    Eval(EvalArgs),
    /// Tighten a formula's predicates against a stochastic linear system (Lemma 1 margins).
    Tighten(TightenArgs),
    /// The risk of violating a formula over sampled runs (Definition 1, Theorem 1).
    Risk(RiskArgs),
    /// Solve an MPS file with our branch and bound, or export an MPC step's MILP.
    #[command(subcommand)]
    Milp(MilpCommand),
    /// List, show and check scenarios (presets and scenario files).
    #[command(subcommand)]
    Scenario(ScenarioCommand),
    /// Closed-loop Monte Carlo of the nominal and the risk-tightened controller.
    ///
    /// Both controllers see the same disturbance realisations. The summary is printed on
    /// stdout as JSON; with --out DIR the files results.json, runs.json and figure.svg are
    /// written there as one set. Without --out nothing is written.
    #[command(visible_alias = "simulate")]
    Experiment(ExperimentArgs),
    /// δ sweep of one risk-bounded definition: the tightened controller's Monte Carlo
    /// at each δ (same seeds, common random numbers), the nominal controller once.
    ///
    /// Prints sweep.json on stdout; with --out DIR writes sweep.json and sweep.svg there.
    /// With --shard K/M --out DIR, runs only shard K of M of every point into
    /// DIR/sweep-shard-K-of-M.jsonl (merge the shards with `riskstl merge`).
    Sweep(SweepArgs),
    /// Merge the shard files of one experiment (`experiment --shard K/M`) or of one sweep
    /// (`sweep --shard K/M`) into its results.
    ///
    /// The kind is read from the files (one kind at a time). Checks that the shards
    /// belong together (same scenario hash, seed and N, for a sweep the same definition
    /// and δ list, every shard 0..M once, every run once) and streams them. With --out
    /// DIR, results.json and figure.svg (a sweep: sweep.json and sweep.svg) are written
    /// there as one set: the same as one process writes for the same scenario, seed and
    /// N, solve times aside.
    Merge(MergeArgs),
    /// Print a shell completion script, e.g. `riskstl completions bash > riskstl.bash`.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: Shell,
    },
}

/// A formula argument and the time step its intervals are read in.
#[derive(Debug, Args)]
pub struct FormulaArgs {
    /// The formula text, or @FILE to read it from a file.
    #[arg(value_name = "FORMULA", allow_hyphen_values = true)]
    pub formula: String,
    /// Sampling period: interval bounds are in time units and must be multiples of it.
    #[arg(long, value_name = "SECONDS", value_parser = positive, allow_negative_numbers = true)]
    pub dt: Option<f64>,
}

/// `riskstl parse`.
#[derive(Debug, Args)]
pub struct ParseArgs {
    #[command(flatten)]
    pub formula: FormulaArgs,
}

/// `riskstl eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    #[command(flatten)]
    pub formula: FormulaArgs,
    /// The trace: a CSV file with a header row naming the variables (other columns are
    /// ignored), one row per time step.
    #[arg(long, value_name = "FILE.csv")]
    pub trace: PathBuf,
    /// Also print the robustness at every time step.
    #[arg(long)]
    pub signal: bool,
}

/// `riskstl tighten`.
#[derive(Debug, Args)]
pub struct TightenArgs {
    /// The formula text, or @FILE; a JSON `Formula` (starting with `{`) is read as is.
    #[arg(value_name = "FORMULA", allow_hyphen_values = true)]
    pub formula: String,
    /// The system: dynamics and disturbance (docs/system-json.md).
    #[arg(long, value_name = "FILE.json")]
    pub system: PathBuf,
    /// Risk bound δ of predicates without a bound of their own.
    #[arg(long, value_name = "DELTA", default_value_t = 0.1, value_parser = probability, allow_negative_numbers = true)]
    pub delta: f64,
    /// How margins are computed.
    #[arg(long, value_enum, default_value_t = TighteningMethod::DrVar)]
    pub measure: TighteningMethod,
    /// Stop growing the margins after this many seconds of prediction (the paper: 1).
    #[arg(long, value_name = "SECONDS", value_parser = non_negative, allow_negative_numbers = true)]
    pub saturate_after: Option<f64>,
    /// Time step of the formula's intervals (default: the system's).
    #[arg(long, value_name = "SECONDS", value_parser = positive, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Seed of the empirical method's samples.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub seed: u64,
    /// Number of disturbance samples of the empirical method.
    #[arg(
        long,
        default_value_t = 10_000,
        value_parser = clap::value_parser!(u64).range(1..),
        allow_negative_numbers = true
    )]
    pub samples: u64,
    /// Also print the tightened formula as a JSON AST (with its margin vectors), which
    /// `tighten` and `risk` read back.
    #[arg(long)]
    pub ast: bool,
}

/// The risk measures of `riskstl risk` (the `kind` of `RiskMeasure` in JSON).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MeasureKind {
    /// E[X].
    Expectation,
    /// The essential supremum of X.
    WorstCase,
    /// E[X] + λ Var[X] (needs --lambda).
    MeanVariance,
    /// Value at risk VaR_δ (needs --delta).
    Var,
    /// Conditional value at risk CVaR_δ (needs --delta).
    Cvar,
    /// Entropic value at risk EVaR_δ (needs --delta).
    Evar,
    /// Distributionally robust VaR_δ over equal mean and variance (needs --delta).
    DrVar,
    /// Distributionally robust CVaR_δ (equal to DR-VaR; needs --delta).
    DrCvar,
}

impl MeasureKind {
    /// The measure with its parameter; `None` names the missing flag.
    pub fn with(
        self,
        delta: Option<f64>,
        lambda: Option<f64>,
    ) -> Result<RiskMeasure, &'static str> {
        let delta = || delta.ok_or("--delta");
        Ok(match self {
            MeasureKind::Expectation => RiskMeasure::Expectation,
            MeasureKind::WorstCase => RiskMeasure::WorstCase,
            MeasureKind::MeanVariance => RiskMeasure::MeanVariance {
                lambda: lambda.ok_or("--lambda")?,
            },
            MeasureKind::Var => RiskMeasure::Var { delta: delta()? },
            MeasureKind::Cvar => RiskMeasure::Cvar { delta: delta()? },
            MeasureKind::Evar => RiskMeasure::Evar { delta: delta()? },
            MeasureKind::DrVar => RiskMeasure::DrVar { delta: delta()? },
            MeasureKind::DrCvar => RiskMeasure::DrCvar { delta: delta()? },
        })
    }
}

/// `riskstl risk`.
#[derive(Debug, Args)]
pub struct RiskArgs {
    #[command(flatten)]
    pub formula: FormulaArgs,
    /// The sampled runs: {"variables": [...], "runs": [[[state at step 0], ...], ...]}
    /// (docs/risk.md).
    #[arg(long, value_name = "FILE.json")]
    pub runs: PathBuf,
    /// The risk measure applied to the violation (Definition 1).
    #[arg(long, value_enum, default_value_t = MeasureKind::Cvar)]
    pub measure: MeasureKind,
    /// Risk level δ of var, cvar, evar, dr-var and dr-cvar.
    #[arg(long, value_name = "DELTA", value_parser = probability, allow_negative_numbers = true)]
    pub delta: Option<f64>,
    /// Weight λ of mean-variance.
    #[arg(long, value_name = "LAMBDA", value_parser = positive, allow_negative_numbers = true)]
    pub lambda: Option<f64>,
    /// The time step (index) at which the formula is evaluated.
    #[arg(long, value_name = "STEP", default_value_t = 0)]
    pub t: usize,
}

/// `riskstl milp ...`.
#[derive(Debug, Subcommand)]
pub enum MilpCommand {
    /// Solve an MPS file; prints status, objective, bound, nodes and time.
    Solve(MilpSolveArgs),
    /// Write the MILP of one MPC step of run 0 as free MPS, to compare other solvers on
    /// the identical problem.
    Export(MilpExportArgs),
}

/// `riskstl milp solve`.
#[derive(Debug, Args)]
pub struct MilpSolveArgs {
    /// The problem in (free or fixed) MPS format.
    #[arg(value_name = "FILE.mps")]
    pub file: PathBuf,
    /// Wall-clock limit of the solve.
    #[arg(long, value_name = "SECONDS", value_parser = positive, allow_negative_numbers = true)]
    pub time_limit: Option<f64>,
    /// Relative optimality gap at which the search stops.
    #[arg(long, value_name = "GAP", value_parser = non_negative, allow_negative_numbers = true)]
    pub gap: Option<f64>,
    /// The solver of the node relaxations.
    #[arg(long, value_enum)]
    pub lp_engine: Option<LpEngine>,
    /// Any subset of the branch-and-bound settings as a JSON object, e.g.
    /// '{"node_limit": 1000}' (docs/milp.md); the other flags override it.
    #[arg(long, value_name = "JSON")]
    pub settings: Option<String>,
    /// No progress spinner.
    #[arg(long)]
    pub quiet: bool,
}

/// `riskstl milp export`.
#[derive(Debug, Args)]
pub struct MilpExportArgs {
    /// A preset name (`riskstl scenario list`) or a scenario file.
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    /// Which controller's problem.
    #[arg(long, value_enum, default_value_t = ControllerKind::Nominal)]
    pub kind: ControllerKind,
    /// The control step.
    #[arg(long, value_name = "STEP", default_value_t = 0)]
    pub step: usize,
    /// Write the MPS file here (and print a JSON summary) instead of printing it.
    #[arg(long, value_name = "FILE.mps")]
    pub out: Option<PathBuf>,
}

/// `riskstl scenario ...`.
#[derive(Debug, Subcommand)]
pub enum ScenarioCommand {
    /// The names of the presets.
    List,
    /// Print a preset as a scenario file (without NAME: the list of presets).
    Show {
        /// The preset.
        #[arg(value_parser = clap::builder::PossibleValuesParser::new(riskstl::scenario::PRESETS))]
        name: Option<String>,
    },
    /// Check a scenario (file or preset) and print what it prepares to.
    Check {
        /// A preset name or a scenario file.
        #[arg(value_name = "FILE|NAME")]
        scenario: PathBuf,
    },
}

/// `riskstl experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// A preset name (`riskstl scenario list`) or a scenario file.
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    #[command(flatten)]
    pub run: RunArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `riskstl sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A preset name (`riskstl scenario list`) or a scenario file.
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    /// The risk-bounded definition whose δ is swept (a `violation_rate` key).
    #[arg(long, value_name = "NAME")]
    pub definition: String,
    /// The risk bounds, comma-separated.
    #[arg(long, value_name = "D1,D2,...", value_delimiter = ',', required = true, value_parser = probability, allow_negative_numbers = true)]
    pub deltas: Vec<f64>,
    #[command(flatten)]
    pub run: RunArgs,
    /// Write sweep.json and sweep.svg into DIR (created if missing; replaced together).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar (it is shown only when stderr is a terminal).
    #[arg(long)]
    pub quiet: bool,
}

/// Which Monte Carlo runs: shared by the commands that run experiments.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Runs per controller (default: the scenario's `runs`).
    #[arg(
        long,
        value_name = "N",
        value_parser = clap::value_parser!(u64).range(1..),
        allow_negative_numbers = true
    )]
    pub runs: Option<u64>,
    /// Seed of the experiment (default: the scenario's `seed`).
    #[arg(long, value_name = "SEED", allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Run only shard K of M (0 <= K < M): the run indices floor(K*N/M)..floor((K+1)*N/M)
    /// of both controllers (of every point of a sweep). Needs --out DIR, which gets
    /// shard-K-of-M.jsonl (a sweep: sweep-shard-K-of-M.jsonl; merge the shards with
    /// `riskstl merge`).
    #[arg(long, value_name = "K/M")]
    pub shard: Option<riskstl::sim::shard::ShardSpec>,
}

/// `merge SHARD_FILES... [--out DIR]`
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard files (shard-K-of-M.jsonl or sweep-shard-K-of-M.jsonl), in any order.
    #[arg(value_name = "SHARD_FILES", required = true, num_args = 1..)]
    pub shards: Vec<PathBuf>,
    /// Write results.json and figure.svg (a sweep: sweep.json and sweep.svg) into DIR
    /// (created if missing), as one set.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also print the summary as a text table on stderr (experiment shards only).
    #[arg(long)]
    pub table: bool,
}

/// Where results go: shared by the commands that write result sets.
#[derive(Debug, Args)]
pub struct OutputArgs {
    /// Write results.json, runs.json and figure.svg into DIR (created if missing). The
    /// directory is checked before any run; the three files are replaced together.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also print the summary as a text table on stderr.
    #[arg(long)]
    pub table: bool,
    /// No progress bar (it is shown only when stderr is a terminal).
    #[arg(long)]
    pub quiet: bool,
}

/// A finite number > 0.
fn positive(s: &str) -> Result<f64, String> {
    number(s).and_then(|x| {
        if x > 0.0 {
            Ok(x)
        } else {
            Err(format!("{x} is not positive"))
        }
    })
}

/// A finite number >= 0.
fn non_negative(s: &str) -> Result<f64, String> {
    number(s).and_then(|x| {
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(format!("{x} is negative"))
        }
    })
}

/// A risk bound δ in (0, 1].
fn probability(s: &str) -> Result<f64, String> {
    number(s).and_then(|x| {
        if x > 0.0 && x <= 1.0 {
            Ok(x)
        } else {
            Err(format!("{x} is not in (0, 1]"))
        }
    })
}

fn number(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err("expected a finite number".to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_grammar_is_consistent() {
        Cli::command().debug_assert();
    }

    /// The `risk --measure` names are the `kind` names of `RiskMeasure` in JSON.
    #[test]
    fn measure_names_are_the_library_serde_names() {
        for kind in MeasureKind::value_variants() {
            let name = kind
                .to_possible_value()
                .expect("visible")
                .get_name()
                .to_string();
            let m = kind
                .with(Some(0.5), Some(1.0))
                .expect("both parameters given");
            let json = serde_json::to_value(m).expect("serialisable");
            assert_eq!(json["kind"], name.as_str());
        }
    }

    /// The library enums used as `ValueEnum`s keep their serde names on the command line.
    #[test]
    fn value_enum_names_are_the_serde_names() {
        fn check<T: ValueEnum + serde::Serialize>() {
            for v in T::value_variants() {
                let name = v
                    .to_possible_value()
                    .expect("visible")
                    .get_name()
                    .to_string();
                assert_eq!(
                    serde_json::to_value(v).expect("serialisable"),
                    name.as_str()
                );
            }
        }
        check::<TighteningMethod>();
        check::<LpEngine>();
        check::<ControllerKind>();
    }
}
