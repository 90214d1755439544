//! `vipgran config`: the embedded default, or a check of a configuration file (errors, and
//! warnings for legal but suspicious settings).

use anyhow::{Context, Result};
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
        (false, Some(f)) => {
            let cfg = config::Config::from_file(&f)?;
            for w in pipeline::config_warnings(&cfg).with_context(|| f.display().to_string())? {
                eprintln!("warning: {}: {w}", f.display());
            }
            print!("{}", cfg.to_toml());
        }
        (false, None) => anyhow::bail!("give a configuration file to check, or --default"),
    }
    Ok(())
}
