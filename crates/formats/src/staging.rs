//! Files that belong together (a run's profiles, figures, metrics and report), written into a
//! staging folder and moved into place by one commit. The commit first writes a list of what
//! it replaces; a commit stopped half way is finished by the next [`Staging::begin`], so the
//! folder never keeps a mix of two sets.

use crate::error::Context;
use crate::{FormatError, Result};
use std::path::{Path, PathBuf};

/// The staging folder inside the destination folder.
const STAGE: &str = ".staging";
/// The commit list in the staging folder: `+name` (moved into place) or `-name` (removed).
const COMMIT: &str = "COMMIT";

/// A set of files being written for `dir`.
pub struct Staging {
    dir: PathBuf,
    stage: PathBuf,
}

fn remove(path: &Path) -> Result<()> {
    let done = match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => std::fs::remove_dir_all(path),
        Ok(_) => std::fs::remove_file(path),
        Err(_) => Ok(()),
    };
    done.at(path, "cannot remove")
}

impl Staging {
    /// Starts a new set for `dir` in `dir/.staging`, after finishing a commit that was
    /// stopped half way (it says so) and dropping a set that was never committed.
    pub fn begin(dir: &Path) -> Result<Staging> {
        let s = Staging { dir: dir.to_path_buf(), stage: dir.join(STAGE) };
        if s.stage.join(COMMIT).exists() {
            eprintln!("{}: finishing the commit of a run stopped while committing its results", dir.display());
            s.roll_forward()?;
        }
        remove(&s.stage)?;
        std::fs::create_dir_all(&s.stage).at(&s.stage, "cannot create folder")?;
        Ok(s)
    }

    /// Where the new set is written.
    pub fn path(&self) -> &Path {
        &self.stage
    }

    /// Carries the committed `name` of the folder into the new set unchanged (a hard link,
    /// or a copy where links are not possible); a missing file is skipped.
    pub fn keep(&self, name: &str) -> Result<()> {
        let (from, to) = (self.dir.join(name), self.stage.join(name));
        if !from.is_file() {
            return Ok(());
        }
        if std::fs::hard_link(&from, &to).is_err() {
            std::fs::copy(&from, &to).at(&to, "cannot copy into the staging folder")?;
        }
        Ok(())
    }

    /// Commits the set: each of `members` (file or folder names) written into the staging
    /// folder replaces the folder's own; the others are removed from the folder.
    pub fn commit(self, members: &[&str]) -> Result<()> {
        let list: Vec<String> =
            members.iter().map(|m| format!("{}{m}", if self.stage.join(m).exists() { '+' } else { '-' })).collect();
        crate::write_then_rename(&self.stage.join(COMMIT), (list.join("\n") + "\n").as_bytes())?;
        self.roll_forward()?;
        remove(&self.stage)
    }

    /// Carries out the commit list (again: each step can be repeated).
    fn roll_forward(&self) -> Result<()> {
        let path = self.stage.join(COMMIT);
        let list = std::fs::read_to_string(&path).at(&path, "cannot read the commit list")?;
        for line in list.lines().filter(|l| !l.is_empty()) {
            let (op, name) = line.split_at(1);
            if name.contains('/') || name.contains("..") {
                return Err(FormatError::new(&path, format!("names {name:?}, not a member of the folder")));
            }
            let (staged, target) = (self.stage.join(name), self.dir.join(name));
            match op {
                "+" if staged.exists() => {
                    remove(&target)?;
                    std::fs::rename(&staged, &target).at(&target, "cannot move into place")?;
                }
                "+" => {} // moved by the commit that was stopped
                "-" => remove(&target)?,
                _ => return Err(FormatError::new(&path, format!("unknown line {line:?}"))),
            }
        }
        Ok(())
    }
}
