//! What a command may write: never one of its inputs (the same file by device and inode,
//! whatever the name it is given by), and an existing file only with `--force`.

use anyhow::{bail, Result};
use std::path::{Path, PathBuf};

/// Whether `a` and `b` are the same existing file or folder (hard links and symbolic links
/// included).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        #[cfg(unix)]
        (Ok(x), Ok(y)) => {
            use std::os::unix::fs::MetadataExt;
            x.dev() == y.dev() && x.ino() == y.ino()
        }
        #[cfg(not(unix))]
        (Ok(_), Ok(_)) => a.canonicalize().ok().is_some_and(|x| b.canonicalize().ok() == Some(x)),
        _ => false,
    }
}

/// Refuses to write any of `outputs` when it is one of the `inputs` (named by what they are,
/// e.g. "trajectory"), or when it exists and `force` is not given.
pub fn check(inputs: &[(&str, &Path)], outputs: &[PathBuf], force: bool) -> Result<()> {
    check_not_inputs(inputs, outputs)?;
    if !force {
        if let Some(o) = outputs.iter().find(|o| o.exists()) {
            bail!("{} exists: pass --force to replace it, or write elsewhere", o.display());
        }
    }
    Ok(())
}

/// Refuses to write any of `outputs` when it is one of the `inputs`.
pub fn check_not_inputs(inputs: &[(&str, &Path)], outputs: &[PathBuf]) -> Result<()> {
    for o in outputs {
        if let Some((what, i)) = inputs.iter().find(|(_, i)| same_file(o, i)) {
            bail!(
                "the output {} is the {what} {} (the same file): writing it would destroy the input; write the output elsewhere",
                o.display(),
                i.display()
            );
        }
    }
    Ok(())
}
