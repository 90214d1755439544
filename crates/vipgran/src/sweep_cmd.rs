//! `vipgran sweep`: a grid of runs from SWEEP.toml, locally side by side or as a Slurm job
//! array (docs/sweeps.md); `--case K` runs one case (what each array task does);
//! `sweep collect DIR` gathers the cases into sweep.csv, sweep.h5, figures and a report.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use sweep::{collect, run_case, run_local, write_sbatch, CaseOutcome, SlurmOptions, Sweep, SweepSpec};

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    /// SWEEP.toml to start a sweep (with -o), or a sweep folder to resume or to run one --case of.
    input: Option<PathBuf>,
    /// The sweep folder (cases/, logs/, sweep.csv, sweep.h5, report.html).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Cases run at once locally (default: the number of cores), or the array's %M limit with --slurm.
    #[arg(long)]
    jobs: Option<usize>,
    /// Write DIR/sweep.sbatch (one array task per case) instead of running locally.
    #[arg(long)]
    slurm: bool,
    /// With --slurm: submit the script with sbatch and print the job id.
    #[arg(long, requires = "slurm")]
    submit: bool,
    /// With --slurm: a further #SBATCH option, e.g. --sbatch-arg=--partition=short (repeatable).
    #[arg(long = "sbatch-arg", allow_hyphen_values = true, requires = "slurm")]
    sbatch_args: Vec<String>,
    /// Print the cases (and the job script) without writing or running anything.
    #[arg(long)]
    dry_run: bool,
    /// Run case K of the sweep folder INPUT (what each Slurm array task runs).
    #[arg(long, value_name = "K")]
    case: Option<usize>,
    /// No progress bars.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(clap::Subcommand)]
enum SweepCommand {
    /// Gather the sweep folder DIR into sweep.csv, sweep.h5, figures and report.html.
    Collect {
        dir: PathBuf,
        #[arg(short, long)]
        quiet: bool,
    },
}

fn print_collected(dir: &Path, quiet: bool) -> Result<usize> {
    let c = collect(dir)?;
    let count = |s: &str| c.rows.iter().filter(|r| r.status == s).count();
    let failed = count("failed");
    if !quiet {
        eprintln!(
            "{} cases: {} finished, {failed} failed, {} running, {} missing; {}, {}, {}",
            c.rows.len(),
            count("ok"),
            count("running"),
            count("missing"),
            c.csv.display(),
            c.h5.display(),
            c.report.display()
        );
    }
    for r in c.rows.iter().filter(|r| r.status == "failed") {
        eprintln!("failed: {}: {} (log: {})", r.name, r.error, dir.join(&r.log).display());
    }
    Ok(failed)
}

fn slurm_options(a: &Args) -> Result<SlurmOptions> {
    let program = std::env::current_exe().context("cannot find the vipgran binary's path")?;
    Ok(SlurmOptions { program, max_parallel: a.jobs, cpus_per_task: 2, extra: a.sbatch_args.clone() })
}

/// Submits `script` with sbatch and returns the job id.
fn submit(script: &Path) -> Result<String> {
    let out = std::process::Command::new("sbatch")
        .arg("--parsable")
        .arg(script)
        .output()
        .context("cannot run sbatch (is Slurm installed and on PATH?)")?;
    if !out.status.success() {
        bail!("sbatch {} failed: {}", script.display(), String::from_utf8_lossy(&out.stderr).trim());
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().split(';').next().unwrap_or_default().to_string())
}

pub fn run(a: Args) -> Result<()> {
    if let Some(SweepCommand::Collect { dir, quiet }) = &a.command {
        print_collected(dir, *quiet)?;
        return Ok(());
    }
    let Some(input) = a.input.clone() else {
        bail!("give a SWEEP.toml with -o DIR, a sweep folder, or `sweep collect DIR`")
    };
    if let Some(k) = a.case {
        return match run_case(&input, k, a.quiet)? {
            CaseOutcome::Skipped => {
                eprintln!("case {k}: finished before, skipped");
                Ok(())
            }
            CaseOutcome::Finished { seconds } => {
                eprintln!("case {k}: finished in {seconds:.1} s");
                Ok(())
            }
            CaseOutcome::Busy { holder } => bail!("case {k} was not run: {holder}"),
            CaseOutcome::Failed { error, .. } => bail!("case {k} failed: {error}"),
        };
    }
    let dir = if input.is_dir() {
        if a.output.is_some() {
            bail!("{} is a sweep folder: resume it without -o, or start from a SWEEP.toml", input.display());
        }
        Sweep::read(&input)?;
        input
    } else {
        let Some(dir) = a.output.clone() else { bail!("give the sweep folder with -o DIR") };
        let sweep = Sweep::from_spec(&SweepSpec::from_file(&input)?)?;
        if a.dry_run {
            for (k, c) in sweep.cases.iter().enumerate() {
                println!("case {k}: {} -> {}", c.name, Sweep::case_dir(&dir, &c.name).display());
            }
            if a.slurm {
                println!("would write {}:", dir.join("sweep.sbatch").display());
                print!("{}", sweep::sbatch_script(&dir, &sweep, &slurm_options(&a)?)?);
                if a.submit {
                    println!("would run: sbatch --parsable {}", dir.join("sweep.sbatch").display());
                }
            }
            return Ok(());
        }
        sweep.write(&dir)?;
        dir
    };
    if a.slurm {
        let (path, _) = write_sbatch(&dir, &slurm_options(&a)?)?;
        if a.submit {
            let id = submit(&path)?;
            println!("{id}");
            eprintln!(
                "submitted {} as job {id}; when it is done: vipgran sweep collect {}",
                path.display(),
                dir.display()
            );
        } else {
            eprintln!("wrote {}; submit it with: sbatch {}", path.display(), path.display());
        }
        return Ok(());
    }
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let program = std::env::current_exe().context("cannot find the vipgran binary's path")?;
    run_local(&dir, &program, a.jobs.unwrap_or(cores), a.quiet)?;
    let failed = print_collected(&dir, a.quiet)?;
    if failed > 0 {
        bail!("{failed} case(s) failed; see {}", dir.join("sweep.csv").display());
    }
    Ok(())
}
