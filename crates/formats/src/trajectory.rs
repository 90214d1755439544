//! trajectory.h5 (docs/model.md, "Contract: files"): frames appended to extendable chunked
//! datasets with a full-precision checkpoint, so that a killed run leaves a readable file and
//! `--resume` continues it. Frames are held in memory between checkpoints and the file is
//! touched only at a checkpoint (frames, then the checkpoint, then a flush): a kill between
//! checkpoints cannot leave HDF5's metadata half written.

use crate::error::{open_error, Context};
use crate::h5util::*;
use crate::{FormatError, Result, SOFTWARE};
use config::{Checkpoint, Config, Snapshot};
use hdf5::{Dataset, File, OpenMode};
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "vipgran.trajectory";
pub const FORMAT_VERSION: u64 = 1;

/// The root attributes of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryInfo {
    /// The resolved configuration, TOML.
    pub config_toml: String,
    /// The integrator's time step, s.
    pub dt_s: f64,
    /// Frames stored per simulated second.
    pub fps: f64,
    /// Piston frequency, Hz.
    pub frequency_hz: f64,
    /// Rods per frame.
    pub n_particles: usize,
}

struct Datasets {
    time: Dataset,
    piston_x: Dataset,
    position: Dataset,
    axis: Dataset,
    velocity: Dataset,
    angular_velocity: Dataset,
}

impl Datasets {
    fn open(file: &File) -> hdf5::Result<Datasets> {
        Ok(Datasets {
            time: file.dataset("time")?,
            piston_x: file.dataset("piston_x")?,
            position: file.dataset("particles/position")?,
            axis: file.dataset("particles/axis")?,
            velocity: file.dataset("particles/velocity")?,
            angular_velocity: file.dataset("particles/angular_velocity")?,
        })
    }

    fn all(&self) -> [&Dataset; 6] {
        [&self.time, &self.piston_x, &self.position, &self.axis, &self.velocity, &self.angular_velocity]
    }

    /// Frames present in every dataset.
    fn complete_rows(&self) -> usize {
        self.all().iter().map(|d| d.shape()[0]).min().unwrap_or(0)
    }
}

fn flat(v: &[[f64; 3]]) -> &[f64] {
    v.as_flattened()
}

fn triples(v: Vec<f64>) -> Vec<[f64; 3]> {
    v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

/// Appends frames to trajectory.h5. A new file is written as `NAME.partial` and renamed into
/// place at its first checkpoint, so that a run killed before it (during the warm-up) leaves
/// no file that looks like a trajectory and replaces nothing.
pub struct TrajectoryWriter {
    path: PathBuf,
    /// Where the file is until its first checkpoint (`None` once it is in place).
    partial: Option<PathBuf>,
    file: File,
    ds: Datasets,
    n: usize,
    /// Frames in the file.
    written: usize,
    /// Frames appended since the last checkpoint, not yet in the file.
    pending: Vec<Snapshot>,
    /// The checkpoint slot the next checkpoint goes to (the one not holding the last).
    next_slot: usize,
}

impl TrajectoryWriter {
    /// Creates a new file under `NAME.partial`; it replaces any file at `path` at the first
    /// checkpoint.
    pub fn create(path: &Path, info: &TrajectoryInfo) -> Result<TrajectoryWriter> {
        crate::create_parent(path)?;
        crate::ensure_room(path, info.config_toml.len() as u64, "creating the trajectory")?;
        let tmp = crate::partial_path(path);
        let file = open_h5(&tmp, OpenMode::Create).at(&tmp, "cannot create")?;
        let n = info.n_particles;
        let build = || -> hdf5::Result<Datasets> {
            set_attr_str(&file, "format", FORMAT)?;
            set_attr_u64(&file, "format_version", FORMAT_VERSION)?;
            set_attr_str(&file, "software", SOFTWARE)?;
            set_attr_str(&file, "config_toml", &info.config_toml)?;
            set_attr_f64(&file, "dt_s", info.dt_s)?;
            set_attr_f64(&file, "fps", info.fps)?;
            set_attr_f64(&file, "frequency_hz", info.frequency_hz)?;
            set_attr_u64(&file, "complete", 0)?;
            let p = file.create_group("particles")?;
            Ok(Datasets {
                time: extendable::<f64>(&file, "time", &[])?,
                piston_x: extendable::<f64>(&file, "piston_x", &[2])?,
                position: extendable::<f64>(&p, "position", &[n, 3])?,
                axis: extendable::<f64>(&p, "axis", &[n, 3])?,
                velocity: extendable::<f64>(&p, "velocity", &[n, 3])?,
                angular_velocity: extendable::<f64>(&p, "angular_velocity", &[n, 3])?,
            })
        };
        let ds = build().at(&tmp, "cannot lay out the trajectory")?;
        Ok(TrajectoryWriter {
            path: path.to_path_buf(),
            partial: Some(tmp),
            file,
            ds,
            n,
            written: 0,
            pending: Vec::new(),
            next_slot: 0,
        })
    }

    /// Opens an interrupted file to continue it: frames after its last checkpoint are dropped.
    pub fn resume(path: &Path) -> Result<(TrajectoryWriter, TrajectoryInfo, Checkpoint)> {
        let file = open_h5(path, OpenMode::ReadWrite).map_err(|e| open_error(path, e, "cannot open to resume"))?;
        let info = read_info(&file, path)?;
        let ds = Datasets::open(&file).at(path, "not a vipgran trajectory")?;
        let (cp, slot) = read_checkpoint(&file).map_err(|_| {
            FormatError::new(path, "has no checkpoint to resume from (was it written by `vipgran simulate`?)")
        })?;
        let frames = cp.frames_done as usize;
        if ds.complete_rows() < frames {
            return Err(FormatError::new(
                path,
                format!("checkpoint says {frames} frames but only {} are stored", ds.complete_rows()),
            ));
        }
        for d in ds.all() {
            set_rows(d, frames).at(path, "cannot truncate to the checkpoint")?;
        }
        let n = info.n_particles;
        let w = TrajectoryWriter {
            path: path.to_path_buf(),
            partial: None,
            file,
            ds,
            n,
            written: frames,
            pending: Vec::new(),
            next_slot: slot.map_or(0, |s| 1 - s),
        };
        Ok((w, info, cp))
    }

    /// Frames appended so far (written or pending).
    pub fn frames(&self) -> usize {
        self.written + self.pending.len()
    }

    /// Bytes of frames held in memory until the next checkpoint.
    pub fn pending_bytes(&self) -> usize {
        self.pending.len() * (self.n * 12 + 3) * 8
    }

    /// Appends one frame; it reaches the file at the next [`TrajectoryWriter::checkpoint`].
    pub fn append(&mut self, s: &Snapshot) -> Result<()> {
        if s.len() != self.n {
            return Err(FormatError::new(
                &self.path,
                format!("frame {} has {} particles, the file {}", self.frames(), s.len(), self.n),
            ));
        }
        self.pending.push(s.clone());
        Ok(())
    }

    /// Fails with "disk full" unless the disk has room for the pending frames and `extra`
    /// bytes, before anything is written: the file then still ends at its last checkpoint.
    fn ensure_room(&self, extra: usize) -> Result<()> {
        let what = format!(
            "writing frames {}..{} (the file keeps its checkpoint at frame {}, which `--resume` continues)",
            self.written,
            self.frames(),
            self.written
        );
        crate::ensure_room(&self.path, (self.pending_bytes() + extra) as u64, &what)
    }

    fn write_pending(&mut self) -> Result<()> {
        for s in std::mem::take(&mut self.pending) {
            let k = self.written;
            let write = || -> hdf5::Result<()> {
                write_row(&self.ds.position, k, flat(&s.position))?;
                write_row(&self.ds.axis, k, flat(&s.axis))?;
                write_row(&self.ds.velocity, k, flat(&s.velocity))?;
                write_row(&self.ds.angular_velocity, k, flat(&s.angular_velocity))?;
                write_row(&self.ds.piston_x, k, &s.piston_x)?;
                write_row(&self.ds.time, k, &[s.time])
            };
            write().at(&self.path, &format!("cannot write frame {k}"))?;
            self.written += 1;
        }
        Ok(())
    }

    /// Writes the pending frames and flushes them to disk, then stores the checkpoint (of the
    /// state after them) in the slot that does not hold the last one, and flushes again: the
    /// checkpoint never claims frames not on disk, and a kill while it is written leaves the
    /// last one whole (two slots, `/checkpoint/state_a` and `state_b`, alternate).
    pub fn checkpoint(&mut self, c: &Checkpoint) -> Result<()> {
        self.ensure_room(c.state.len() * 8 + 64)?;
        self.write_pending()?;
        self.file.flush().at(&self.path, "cannot flush the frames")?;
        let slot = CHECKPOINT_SLOTS[self.next_slot];
        let write = || -> hdf5::Result<()> {
            let g = match self.file.group("checkpoint") {
                Ok(g) => g,
                Err(_) => self.file.create_group("checkpoint")?,
            };
            if g.link_exists(slot) {
                g.unlink(slot)?;
            }
            g.new_dataset_builder().with_data(&checkpoint_record(c)[..]).create(slot)?;
            self.file.flush()
        };
        write().at(&self.path, "cannot write the checkpoint")?;
        self.next_slot = 1 - self.next_slot;
        self.put_in_place()
    }

    /// Writes the pending frames, marks the file complete and closes it.
    pub fn finish(mut self) -> Result<()> {
        self.ensure_room(0)?;
        self.write_pending()?;
        set_attr_u64(&self.file, "complete", 1).at(&self.path, "cannot finish")?;
        self.file.flush().at(&self.path, "cannot flush")?;
        self.put_in_place()
    }

    /// Renames a new file from `NAME.partial` to its name (once, after it was flushed).
    fn put_in_place(&mut self) -> Result<()> {
        match self.partial.take() {
            Some(tmp) => std::fs::rename(&tmp, &self.path).at(&self.path, "cannot rename into place"),
            None => Ok(()),
        }
    }
}

fn read_info(file: &File, path: &Path) -> Result<TrajectoryInfo> {
    let format = attr_str(file, "format").unwrap_or_default();
    if format != FORMAT {
        return Err(FormatError::new(path, format!("not a vipgran trajectory (format = {format:?})")));
    }
    let read = || -> hdf5::Result<TrajectoryInfo> {
        Ok(TrajectoryInfo {
            config_toml: attr_str(file, "config_toml")?,
            dt_s: attr_f64(file, "dt_s")?,
            fps: attr_f64(file, "fps")?,
            frequency_hz: attr_f64(file, "frequency_hz")?,
            n_particles: file.dataset("particles/position")?.shape()[1],
        })
    };
    read().at(path, "incomplete trajectory header")
}

/// The two datasets of `/checkpoint` that checkpoints alternate between. Each holds one
/// whole record, [`checkpoint_record`]: a checkpoint is written into the slot not holding the
/// last one, so that a kill while HDF5 writes it (dataset, data, metadata in any order) leaves
/// the last one whole; the reader takes the valid record with the most frames.
const CHECKPOINT_SLOTS: [&str; 2] = ["state_a", "state_b"];

/// Marks a checkpoint record (the ASCII of "vipgran1").
const RECORD_MAGIC: u64 = 0x7669_7067_7261_6e31;

/// FNV-1a over the bits of `values`: a torn record fails it.
fn checksum(values: impl Iterator<Item = u64>) -> u64 {
    values.fold(0xcbf2_9ce4_8422_2325, |h, v| {
        v.to_le_bytes().iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
    })
}

/// A checkpoint as one array of f64: magic, frames done, steps, time, the state's checksum,
/// then the state (integers stored by their bits, so nothing is rounded).
fn checkpoint_record(c: &Checkpoint) -> Vec<f64> {
    let head = [RECORD_MAGIC, c.frames_done, c.steps, c.time.to_bits()];
    let sum = checksum(head.iter().copied().chain(c.state.iter().map(|v| v.to_bits())));
    head.iter().map(|&b| f64::from_bits(b)).chain([f64::from_bits(sum)]).chain(c.state.iter().copied()).collect()
}

/// The checkpoint in a record, when the record is whole.
fn parse_record(r: &[f64]) -> Option<Checkpoint> {
    if r.len() < 5 {
        return None;
    }
    let bits = |i: usize| r[i].to_bits();
    let head = [bits(0), bits(1), bits(2), bits(3)];
    let state = &r[5..];
    let whole =
        head[0] == RECORD_MAGIC && checksum(head.iter().copied().chain(state.iter().map(|v| v.to_bits()))) == bits(4);
    whole.then(|| Checkpoint {
        time: f64::from_bits(head[3]),
        steps: head[2],
        frames_done: head[1],
        state: state.to_vec(),
    })
}

/// The last whole checkpoint and its slot (`None` for the single checkpoint of files written
/// before the slots, whose `state` dataset carries its numbers as attributes).
fn read_checkpoint(file: &File) -> hdf5::Result<(Checkpoint, Option<usize>)> {
    let g = file.group("checkpoint")?;
    let slots: Vec<(Checkpoint, usize)> = CHECKPOINT_SLOTS
        .iter()
        .enumerate()
        .filter_map(|(k, name)| Some((parse_record(&g.dataset(name).ok()?.read_raw::<f64>().ok()?)?, k)))
        .collect();
    if let Some((c, k)) = slots.into_iter().max_by_key(|(c, _)| c.frames_done) {
        return Ok((c, Some(k)));
    }
    let legacy = Checkpoint {
        time: attr_f64(&g, "time_s")?,
        steps: attr_u64(&g, "steps")?,
        frames_done: attr_u64(&g, "frames_done")?,
        state: g.dataset("state")?.read_raw()?,
    };
    Ok((legacy, None))
}

/// Reads trajectory.h5 frame by frame.
pub struct TrajectoryReader {
    path: PathBuf,
    file: File,
    ds: Datasets,
    info: TrajectoryInfo,
    frames: usize,
}

impl TrajectoryReader {
    /// Opens trajectory.h5 for reading, complete or not (a killed run's file holds the
    /// frames up to its last checkpoint; see [`TrajectoryReader::is_complete`]).
    pub fn open(path: &Path) -> Result<TrajectoryReader> {
        let file = open_h5(path, OpenMode::Read).map_err(|e| open_error(path, e, "cannot open as HDF5"))?;
        let info = read_info(&file, path)?;
        let ds = Datasets::open(&file).at(path, "not a vipgran trajectory")?;
        let frames = ds.complete_rows();
        Ok(TrajectoryReader { path: path.to_path_buf(), file, ds, info, frames })
    }

    /// The file being read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file's root attributes.
    pub fn info(&self) -> &TrajectoryInfo {
        &self.info
    }

    /// The configuration the trajectory was simulated with.
    pub fn config(&self) -> Result<Config> {
        Config::from_toml(&self.info.config_toml, &format!("{} (config_toml)", self.path.display()))
            .map_err(|e| FormatError::new(&self.path, e.to_string()))
    }

    /// Frames stored (all datasets agree up to here).
    pub fn len(&self) -> usize {
        self.frames
    }

    /// Whether no frame is stored.
    pub fn is_empty(&self) -> bool {
        self.frames == 0
    }

    /// Whether the simulation finished writing the file.
    pub fn is_complete(&self) -> bool {
        attr_u64(&self.file, "complete").unwrap_or(0) == 1
    }

    /// The checkpoint stored in the file, if any.
    pub fn checkpoint(&self) -> Option<Checkpoint> {
        read_checkpoint(&self.file).ok().map(|(c, _)| c)
    }

    /// All frame times, s.
    pub fn times(&self) -> Result<Vec<f64>> {
        let mut t: Vec<f64> = self.ds.time.read_raw().at(&self.path, "cannot read /time")?;
        t.truncate(self.frames);
        Ok(t)
    }

    /// Frame `k`.
    pub fn snapshot(&self, k: usize) -> Result<Snapshot> {
        if k >= self.frames {
            return Err(FormatError::new(&self.path, format!("frame {k} out of range (0..{})", self.frames)));
        }
        let read = || -> hdf5::Result<Snapshot> {
            let p: Vec<f64> = read_row(&self.ds.piston_x, k)?;
            Ok(Snapshot {
                time: read_row::<f64>(&self.ds.time, k)?[0],
                piston_x: [p[0], p[1]],
                position: triples(read_row(&self.ds.position, k)?),
                axis: triples(read_row(&self.ds.axis, k)?),
                velocity: triples(read_row(&self.ds.velocity, k)?),
                angular_velocity: triples(read_row(&self.ds.angular_velocity, k)?),
            })
        };
        let s = read().at(&self.path, &format!("cannot read frame {k}"))?;
        let finite = |v: &[[f64; 3]]| v.iter().flatten().all(|x| x.is_finite());
        let values = [&s.position, &s.axis, &s.velocity, &s.angular_velocity];
        if let Some(i) = (0..s.len()).find(|&i| !values.iter().all(|v| finite(&v[i..i + 1]))) {
            return Err(FormatError::new(
                &self.path,
                format!("frame {k}: rod {i} has a value that is not finite (NaN or infinite): the file is damaged"),
            ));
        }
        if !(s.time.is_finite() && s.piston_x.iter().all(|x| x.is_finite())) {
            return Err(FormatError::new(&self.path, format!("frame {k}: its time or piston position is not finite")));
        }
        Ok(s)
    }
}
