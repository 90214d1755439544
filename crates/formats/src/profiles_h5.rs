//! Writing profiles.h5 / density.h5 / velocity.h5 / truth.h5 (docs/model.md, "Contract:
//! files"): named [P, S] matrices and vectors with every analysis parameter as an attribute,
//! written under a temporary name and renamed into place.

use crate::error::Context;
use crate::h5util::*;
use crate::{Attr, FormatError, Result, SOFTWARE};
use hdf5::{File, OpenMode};
use std::path::{Path, PathBuf};

/// Writes a profiles file.
pub struct ProfilesWriter {
    path: PathBuf,
    tmp: PathBuf,
    file: File,
}

impl ProfilesWriter {
    /// Starts `path` as `path.partial`, with the root attributes `format` (e.g.
    /// "vipgran.sweep") and `software`.
    pub fn create(path: &Path, format: &str) -> Result<ProfilesWriter> {
        crate::create_parent(path)?;
        let tmp = crate::partial_path(path);
        crate::ensure_room(&tmp, 0, "creating the profiles")?;
        let file = open_h5(&tmp, OpenMode::Create).at(&tmp, "cannot create")?;
        set_attr_str(&file, "format", format).at(&tmp, "attribute")?;
        set_attr_str(&file, "software", SOFTWARE).at(&tmp, "attribute")?;
        Ok(ProfilesWriter { path: path.to_path_buf(), tmp, file })
    }

    fn group_of(&self, name: &str) -> hdf5::Result<(hdf5::Group, String)> {
        let mut g = self.file.as_group()?;
        let parts: Vec<&str> = name.split('/').filter(|p| !p.is_empty()).collect();
        let Some((last, groups)) = parts.split_last() else {
            return Err(hdf5::Error::from(format!("dataset name {name:?} names no dataset")));
        };
        for p in groups {
            g = if g.link_exists(p) { g.group(p)? } else { g.create_group(p)? };
        }
        Ok((g, last.to_string()))
    }

    /// A [rows, cols] matrix (all rows equally long).
    pub fn matrix(&mut self, name: &str, rows: &[Vec<f64>]) -> Result<()> {
        let cols = rows.first().map_or(0, |r| r.len());
        if rows.iter().any(|r| r.len() != cols) {
            return Err(FormatError::new(&self.tmp, format!("{name}: ragged rows")));
        }
        self.array(name, &[rows.len(), cols], &rows.concat())
    }

    /// A one-dimensional array; `name` may hold groups (`bottom/x_mm`), created as needed.
    pub fn vector(&mut self, name: &str, v: &[f64]) -> Result<()> {
        self.array(name, &[v.len()], v)
    }

    /// An array of any rank, `data` in row-major order.
    pub fn array(&mut self, name: &str, shape: &[usize], data: &[f64]) -> Result<()> {
        if shape.iter().product::<usize>() != data.len() {
            return Err(FormatError::new(&self.tmp, format!("{name}: {} values for shape {shape:?}", data.len())));
        }
        crate::ensure_room(&self.tmp, 8 * data.len() as u64, name)?;
        let a = ndarray::ArrayD::from_shape_vec(shape.to_vec(), data.to_vec()).expect("shape checked");
        let w = || -> hdf5::Result<()> {
            let (g, leaf) = self.group_of(name)?;
            g.new_dataset_builder().with_data(&a).create(leaf.as_str())?;
            Ok(())
        };
        w().at(&self.tmp, &format!("cannot write {name}"))
    }

    /// A vector of strings (variable-length UTF-8).
    pub fn strings(&mut self, name: &str, v: &[String]) -> Result<()> {
        crate::ensure_room(&self.tmp, v.iter().map(|s| s.len() as u64 + 16).sum(), name)?;
        let w = || -> hdf5::Result<()> {
            let text: Vec<hdf5::types::VarLenUnicode> = v
                .iter()
                .map(|s| s.parse().map_err(|e| hdf5::Error::from(format!("{e:?}"))))
                .collect::<hdf5::Result<_>>()?;
            let (g, leaf) = self.group_of(name)?;
            g.new_dataset_builder().with_data(&text).create(leaf.as_str())?;
            Ok(())
        };
        w().at(&self.tmp, &format!("cannot write {name}"))
    }

    /// The slice axis every profile is binned on: `/x_mm` (the slices' centres) and
    /// `/edges_mm`.
    pub fn slices(&mut self, edges_mm: &[f64]) -> Result<()> {
        let x: Vec<f64> = edges_mm.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        self.vector("x_mm", &x)?;
        self.vector("edges_mm", edges_mm)
    }

    /// A root attribute `name` (an analysis parameter, e.g. `slice_px`).
    pub fn attr(&mut self, name: &str, value: Attr) -> Result<()> {
        match value {
            Attr::Number(v) => set_attr_f64(&self.file, name, v),
            Attr::Text(s) => set_attr_str(&self.file, name, &s),
        }
        .at(&self.tmp, &format!("cannot write attribute {name}"))
    }

    /// Closes the file and renames it into place.
    pub fn finish(self) -> Result<()> {
        self.file.close().at(&self.tmp, "cannot close")?;
        std::fs::rename(&self.tmp, &self.path).at(&self.path, "cannot rename into place")
    }
}
