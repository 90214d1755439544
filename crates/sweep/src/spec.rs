//! SWEEP.toml: a base configuration (`base = "path.toml"`, relative to SWEEP.toml, or a
//! `[base]` table of config tables; the embedded default when left out), `seeds`, a `[grid]`
//! of dotted config keys to lists of values (cartesian product) and `[[case]]` tables of
//! explicit overrides.

use anyhow::{bail, Context, Result};
use config::Config;
use std::path::Path;

/// A parsed SWEEP.toml, before expansion into cases.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// The configuration every case starts from: `base`'s file or table, else the embedded
    /// default.
    pub base: Config,
    /// Seeds every case is run with; `None` keeps the base seed (and leaves it out of names).
    pub seeds: Option<Vec<u64>>,
    /// Dotted config key and its values, in key order.
    pub grid: Vec<(String, Vec<toml::Value>)>,
    /// Explicit cases: dotted key and value of each override.
    pub cases: Vec<Vec<(String, toml::Value)>>,
}

/// Flattens nested tables into dotted keys (`particles.count = 3` and `"particles.count" = 3`
/// are the same key).
fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => flatten(&key, t, out),
            _ => out.push((key, v.clone())),
        }
    }
}

impl SweepSpec {
    /// Reads and checks `path`; errors name the file and the key.
    pub fn from_file(path: &Path) -> Result<SweepSpec> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        SweepSpec::from_toml(&text, &path.display().to_string(), dir)
    }

    /// Parses SWEEP.toml text named `source` in errors; a `base` path is relative to `dir`.
    pub fn from_toml(text: &str, source: &str, dir: &Path) -> Result<SweepSpec> {
        let table: toml::Table =
            toml::from_str(text).map_err(|e| anyhow::anyhow!("{source}: {}", e.message().trim()))?;
        for key in table.keys() {
            if !["base", "seeds", "grid", "case"].contains(&key.as_str()) {
                bail!("{source}: unknown key `{key}` (a sweep has `base`, `seeds`, `[grid]` and `[[case]]`)");
            }
        }
        let base = match table.get("base") {
            None => Config::embedded_default(),
            Some(toml::Value::String(p)) => {
                let p = dir.join(p);
                Config::from_file(&p).with_context(|| format!("{source}: `base` = {}", p.display()))?
            }
            Some(toml::Value::Table(t)) => {
                let text = toml::to_string(t).context("`base` table")?;
                Config::from_toml(&text, &format!("{source} [base]"))?
            }
            Some(_) => bail!("{source}: `base` must be a config path or a [base] table"),
        };
        let seeds = match table.get("seeds") {
            None => None,
            Some(toml::Value::Array(a)) if !a.is_empty() => Some(
                a.iter()
                    .map(|v| v.as_integer().and_then(|i| u64::try_from(i).ok()))
                    .collect::<Option<Vec<u64>>>()
                    .with_context(|| format!("{source}: `seeds` must be non-negative integers"))?,
            ),
            Some(_) => bail!("{source}: `seeds` must be a non-empty list of integers"),
        };
        let mut grid = Vec::new();
        match table.get("grid") {
            None => {}
            Some(toml::Value::Table(t)) => {
                let mut flat = Vec::new();
                flatten("", t, &mut flat);
                for (key, v) in flat {
                    match v {
                        toml::Value::Array(values) if !values.is_empty() => grid.push((key, values)),
                        toml::Value::Array(_) => bail!("{source}: grid key `{key}` has no values"),
                        _ => bail!("{source}: grid key `{key}` needs a list of values, e.g. [1, 2]"),
                    }
                }
            }
            Some(_) => bail!("{source}: `grid` must be a table of key = [values]"),
        }
        let mut cases = Vec::new();
        match table.get("case") {
            None => {}
            Some(toml::Value::Array(a)) => {
                for (i, c) in a.iter().enumerate() {
                    let Some(t) = c.as_table() else { bail!("{source}: case {} is not a table", i + 1) };
                    let mut flat = Vec::new();
                    flatten("", t, &mut flat);
                    cases.push(flat);
                }
            }
            Some(_) => bail!("{source}: cases are [[case]] tables"),
        }
        if grid.is_empty() && cases.is_empty() && seeds.as_ref().is_none_or(|s| s.len() < 2) {
            bail!("{source}: nothing to sweep: give a [grid] of key = [values], [[case]] tables or several seeds");
        }
        Ok(SweepSpec { base, seeds, grid, cases })
    }
}
