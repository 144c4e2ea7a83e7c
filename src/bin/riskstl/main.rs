//! The `riskstl` command line: argument parsing (clap, [`args`]) and I/O only; the logic
//! lives in the library.
//!
//! Every subcommand prints JSON on stdout. Usage errors (clap's, with suggestions for
//! misspelt commands and options) and user errors (unreadable files, parse errors with a
//! caret, invalid scenarios) are rendered on stderr and exit with code 2; `--help` and
//! `--version` exit with 0.

mod args;
mod cmd_experiment;
mod cmd_merge;
mod cmd_milp;
mod cmd_risk;
mod cmd_scenario;
mod cmd_stl;
mod cmd_sweep;
mod output;
mod progress;

/// mimalloc instead of the system allocator. A closed loop builds and drops a MILP, its
/// presolved copy, its LU factors and its search tree at every step: under glibc's
/// allocator, malloc and free took 8% of the cycles of `experiment paper` (perf), and with
/// mimalloc the run took 0.95x the wall time (median of 7 interleaved pairs of `--runs 100`,
/// 2026-12-25), with the same results bit for bit.
#[cfg(not(target_arch = "wasm32"))]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use args::{Cli, Command};
use clap::{CommandFactory, Parser};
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

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<riskstl::Error> for CliError {
    fn from(e: riskstl::Error) -> Self {
        CliError::user(e.to_string())
    }
}

fn run(command: &Command) -> Result<(), CliError> {
    match command {
        Command::Parse(args) => cmd_stl::parse(args),
        Command::Eval(args) => cmd_stl::eval(args),
        Command::Tighten(args) => cmd_risk::tighten(args),
        Command::Risk(args) => cmd_risk::risk(args),
        Command::Milp(command) => cmd_milp::run(command),
        Command::Scenario(command) => cmd_scenario::run(command),
        Command::Experiment(args) => cmd_experiment::run(args),
        Command::Sweep(args) => cmd_sweep::run(args),
        Command::Merge(args) => cmd_merge::run(args),
        Command::Completions { shell } => {
            let mut out = std::io::stdout().lock();
            clap_complete::generate(*shell, &mut Cli::command(), "riskstl", &mut out);
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse_from(std::env::args_os()) {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with exit 0, usage errors to stderr with 2.
            let _ = e.print();
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
    };
    match run(&cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}", e.message);
            ExitCode::from(e.code)
        }
    }
}
