//! `riskstl` subcommands (SKELETON).
use crate::CliError;

/// `parse`
pub fn parse(_argv: &[String]) -> Result<(), CliError> {
    Err(CliError::user("not implemented yet"))
}

/// `eval`
pub fn eval(_argv: &[String]) -> Result<(), CliError> {
    Err(CliError::user("not implemented yet"))
}
