//! The `riskstl` command line: argument parsing and I/O only; logic lives in the library.
//!
//! Every subcommand prints JSON on stdout. User errors are rendered on stderr and exit
//! with code 2.

mod args;
mod cmd_experiment;
mod cmd_milp;
mod cmd_risk;
mod cmd_scenario;
mod cmd_stl;

use std::process::ExitCode;

/// A failure to report: the rendered message and the exit code.
pub struct CliError {
    /// Rendered message (may span several lines).
    pub message: String,
    /// Exit code (2 for user errors).
    pub code: u8,
}

impl CliError {
    /// A user error (exit code 2).
    pub fn user(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            code: 2,
        }
    }
}

impl From<riskstl::Error> for CliError {
    fn from(e: riskstl::Error) -> Self {
        CliError::user(e.to_string())
    }
}

const USAGE: &str = "usage: riskstl <command> [args]

commands:
  parse FORMULA                      NNF, len, predicates and variables as JSON
  eval FORMULA --trace T.csv [--dt D] [--signal]
  tighten FORMULA --system S.json --delta D [--measure M] [--saturate-after S]
  risk FORMULA --runs R.json --measure M --delta D
  milp solve FILE.mps [--time-limit S] [--gap G] [--lp-engine E] [--settings JSON]
  milp export SCENARIO [--kind nominal|tightened] [--step T] [--out FILE.mps]
  scenario show [NAME] | scenario check FILE|NAME
  experiment paper|FILE.json [--runs N] [--seed S] [--out DIR] [--quiet]
  simulate SCENARIO.json [--runs N] [--seed S] [--out DIR] [--quiet]   (same as experiment)

FORMULA is the text itself or @path/to/file.stl";

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let result = match argv.first().map(String::as_str) {
        Some("parse") => cmd_stl::parse(&argv[1..]),
        Some("eval") => cmd_stl::eval(&argv[1..]),
        Some("tighten") => cmd_risk::tighten(&argv[1..]),
        Some("risk") => cmd_risk::risk(&argv[1..]),
        Some("milp") => cmd_milp::run(&argv[1..]),
        Some("scenario") => cmd_scenario::run(&argv[1..]),
        Some("experiment") | Some("simulate") => cmd_experiment::run(&argv[1..]),
        Some("-h") | Some("--help") | Some("help") => {
            println!("{USAGE}");
            Ok(())
        }
        _ => Err(CliError::user(USAGE)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}", e.message);
            ExitCode::from(e.code)
        }
    }
}
