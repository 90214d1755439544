//! `vipgran config`: the embedded default, or a check of a configuration file.

use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Print the embedded default configuration.
    #[arg(long)]
    default: bool,
    /// Check this file and print it resolved (every key, defaults filled in).
    file: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    match (a.default, a.file) {
        (true, _) => print!("{}", config::DEFAULT_TOML),
        (false, Some(f)) => print!("{}", config::Config::from_file(&f)?.to_toml()),
        (false, None) => anyhow::bail!("give a configuration file to check, or --default"),
    }
    Ok(())
}
