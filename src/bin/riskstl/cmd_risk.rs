//! `riskstl` subcommands (SKELETON).
use crate::CliError;

/// `tighten`
pub fn tighten(_argv: &[String]) -> Result<(), CliError> {
    Err(CliError::user("not implemented yet"))
}

/// `risk`
pub fn risk(_argv: &[String]) -> Result<(), CliError> {
    Err(CliError::user("not implemented yet"))
}
