//! `vipgran simulate`: one or several simulations (configs × seeds × counts) into
//! trajectory.h5 files, run at once so both cores work.

use anyhow::{bail, Context, Result};
use config::Config;
use pipeline::{simulate_to_file, SimulateOptions};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Configuration file(s) (TOML); several run at once.
    #[arg(required = true)]
    configs: Vec<PathBuf>,
    /// Output trajectory.h5 (a directory when several runs are asked for).
    #[arg(short, long)]
    output: PathBuf,
    /// Continue an interrupted output file from its checkpoint.
    #[arg(long)]
    resume: bool,
    /// Replace existing output files.
    #[arg(long)]
    force: bool,
    /// One run per seed (comma-separated), overriding `seed`.
    #[arg(long, value_delimiter = ',')]
    seeds: Vec<u64>,
    /// One run per particle count (comma-separated), overriding `particles.count`.
    #[arg(long, value_delimiter = ',')]
    counts: Vec<usize>,
    /// Override `run.frames`.
    #[arg(long)]
    frames: Option<usize>,
    /// Threads per simulation (default: all cores from 2,000 rods on, else one; one each
    /// when several run at once). The frames are bitwise the same for any number.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bars.
    #[arg(short, long)]
    quiet: bool,
}

struct Job {
    cfg: Config,
    out: PathBuf,
}

fn jobs(a: &Args) -> Result<Vec<Job>> {
    let mut jobs = Vec::new();
    let many = a.configs.len() * a.seeds.len().max(1) * a.counts.len().max(1) > 1;
    for path in &a.configs {
        let base = Config::from_file(path)?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or("run".into());
        let seeds: Vec<Option<u64>> =
            if a.seeds.is_empty() { vec![None] } else { a.seeds.iter().map(|&s| Some(s)).collect() };
        let counts: Vec<Option<usize>> =
            if a.counts.is_empty() { vec![None] } else { a.counts.iter().map(|&c| Some(c)).collect() };
        for &seed in &seeds {
            for &count in &counts {
                let mut cfg = base.clone();
                let mut name = stem.clone();
                if let Some(n) = count {
                    if !cfg.initial.particles.is_empty() {
                        bail!("{}: --counts cannot change a config with [[initial.particles]]", path.display());
                    }
                    cfg.particles.count = n;
                    name.push_str(&format!("-n{n}"));
                }
                if let Some(s) = seed {
                    cfg.seed = s;
                    name.push_str(&format!("-s{s}"));
                }
                if let Some(f) = a.frames {
                    cfg.run.frames = f;
                }
                // re-validate the overridden values, citing the flags that changed them
                let cfg = cfg.validated(&format!("{} with --seeds/--counts/--frames", path.display()))?;
                let out = if many { a.output.join(format!("{name}.h5")) } else { a.output.clone() };
                jobs.push(Job { cfg, out });
            }
        }
    }
    let configs: Vec<(&str, &Path)> = a.configs.iter().map(|c| ("configuration", c.as_path())).collect();
    let outs: Vec<PathBuf> = jobs.iter().map(|j| j.out.clone()).collect();
    crate::outputs::check_not_inputs(&configs, &outs)?;
    if many {
        std::fs::create_dir_all(&a.output).with_context(|| format!("cannot create {}", a.output.display()))?;
    }
    Ok(jobs)
}

fn run_one(job: &Job, opt: &SimulateOptions) -> Result<()> {
    let r = simulate_to_file(&job.cfg, &job.out, opt)?;
    if !opt.quiet {
        eprintln!("{}: {} frames in {:.1} s", job.out.display(), r.frames, r.wall_seconds);
    }
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    let mut opt =
        SimulateOptions { resume: a.resume, force: a.force, quiet: a.quiet, threads: a.threads, ..Default::default() };
    let jobs = jobs(&a)?;
    if jobs.len() == 1 {
        return run_one(&jobs[0], &opt);
    }
    opt.threads = Some(a.threads.unwrap_or(1));
    let failures: Vec<String> =
        jobs.par_iter().filter_map(|j| run_one(j, &opt).err().map(|e| format!("{}: {e:#}", display(&j.out)))).collect();
    if !failures.is_empty() {
        bail!("{} of {} runs failed:\n{}", failures.len(), jobs.len(), failures.join("\n"));
    }
    Ok(())
}

fn display(p: &Path) -> String {
    p.display().to_string()
}
