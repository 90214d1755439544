//! Reading profiles.h5 / density.h5 / velocity.h5 / truth.h5: every numeric dataset and root
//! attribute, with typed look-ups whose errors name the file and the dataset.

use crate::error::{open_error, Context};
use crate::h5util::*;
use crate::{FormatError, Result};
use hdf5::OpenMode;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// An attribute value.
#[derive(Debug, Clone, PartialEq)]
pub enum Attr {
    /// A number, stored as a float64 attribute.
    Number(f64),
    /// A text, stored as a UTF-8 string attribute.
    Text(String),
}

/// A profiles file in memory: arrays by path (`bottom/density`) with their shapes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Profiles {
    /// The file it was read from (named by the errors of the look-ups).
    pub path: PathBuf,
    /// Every numeric dataset by path without the leading `/`: (shape, values row-major).
    pub arrays: BTreeMap<String, (Vec<usize>, Vec<f64>)>,
    /// Every root attribute (analysis parameters, `format`, `software`) by name.
    pub attrs: BTreeMap<String, Attr>,
}

impl Profiles {
    /// Whether dataset `name` is present.
    pub fn has(&self, name: &str) -> bool {
        self.arrays.contains_key(name)
    }

    fn array(&self, name: &str) -> Result<&(Vec<usize>, Vec<f64>)> {
        self.arrays.get(name).ok_or_else(|| FormatError::new(&self.path, format!("has no dataset /{name}")))
    }

    /// The values of dataset `name`, flattened.
    pub fn vector(&self, name: &str) -> Result<Vec<f64>> {
        Ok(self.array(name)?.1.clone())
    }

    /// The rows of dataset `name` (its last axis as the columns: `[P][S]` for a profile).
    pub fn matrix(&self, name: &str) -> Result<Vec<Vec<f64>>> {
        let (shape, v) = self.array(name)?;
        let cols = *shape.last().unwrap_or(&0);
        Ok(v.chunks(cols.max(1)).map(|c| c.to_vec()).collect())
    }

    /// Row `phase` of the [P, S] profile `name` with its `x_mm`, when both are present and
    /// of matching sizes.
    pub fn profile_at(&self, name: &str, phase: usize) -> Option<(Vec<f64>, Vec<f64>)> {
        let (x_shape, x) = self.arrays.get("x_mm")?;
        let (shape, v) = self.arrays.get(name)?;
        let s = *x_shape.first()?;
        (shape.len() == 2 && shape[1] == s && phase < shape[0])
            .then(|| (x.clone(), v[phase * s..(phase + 1) * s].to_vec()))
    }

    /// The slices' centres, mm.
    pub fn x_mm(&self) -> Result<Vec<f64>> {
        self.vector("x_mm")
    }

    /// The slices' edges, mm.
    pub fn edges_mm(&self) -> Result<Vec<f64>> {
        self.vector("edges_mm")
    }

    /// Numeric attribute `name`, if present.
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.attrs.get(name) {
            Some(Attr::Number(v)) => Some(*v),
            _ => None,
        }
    }

    /// Text attribute `name`, if present.
    pub fn text(&self, name: &str) -> Option<&str> {
        match self.attrs.get(name) {
            Some(Attr::Text(s)) => Some(s),
            _ => None,
        }
    }

    /// The `frames_per_period` attribute, checked to be a whole number ≥ 1.
    pub fn frames_per_period(&self) -> Result<usize> {
        match self.number("frames_per_period") {
            Some(v) if v >= 1.0 && v.fract() == 0.0 => Ok(v as usize),
            v => Err(FormatError::new(
                &self.path,
                format!(
                    "attribute frames_per_period is {}, not a whole number ≥ 1 (not written by this version?): \
                     delete the file to analyse again",
                    v.map_or("missing".into(), |v| v.to_string())
                ),
            )),
        }
    }
}

/// Reads every numeric dataset and root attribute of a profiles file.
pub fn read_profiles(path: &Path) -> Result<Profiles> {
    let file = open_h5(path, OpenMode::Read).map_err(|e| open_error(path, e, "cannot open as HDF5"))?;
    let mut out = Profiles { path: path.to_path_buf(), ..Profiles::default() };
    fn walk(g: &hdf5::Group, out: &mut Profiles) -> hdf5::Result<()> {
        for ds in g.datasets()? {
            if let Ok(v) = ds.read_raw::<f64>() {
                out.arrays.insert(ds.name().trim_start_matches('/').to_string(), (ds.shape(), v));
            }
        }
        for sub in g.groups()? {
            walk(&sub, out)?;
        }
        Ok(())
    }
    walk(&file.as_group().at(path, "root")?, &mut out).at(path, "cannot read")?;
    for name in file.attr_names().at(path, "attributes")? {
        let value = match attr_f64(&file, &name) {
            Ok(v) => Attr::Number(v),
            Err(_) => match attr_str(&file, &name) {
                Ok(s) => Attr::Text(s),
                Err(_) => continue,
            },
        };
        out.attrs.insert(name, value);
    }
    Ok(out)
}
