//! `probesim psm fk|ik`.

use crate::error::CliError;

/// Arguments of `probesim psm`.
#[derive(clap::Args)]
pub struct PsmArgs {}

/// Runs `probesim psm`, writing JSON to `out`.
pub fn run(_args: &PsmArgs, _out: &mut dyn std::io::Write) -> Result<(), CliError> {
    Err(CliError::Usage("not implemented yet".into()))
}
