//! `riskstl` subcommands (SKELETON).
use crate::CliError;

/// `run`
pub fn run(_argv: &[String]) -> Result<(), CliError> {
    Err(CliError::user("not implemented yet"))
}
