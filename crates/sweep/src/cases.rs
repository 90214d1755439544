//! The cases of a sweep: the grid's cartesian product and the explicit cases, each with
//! every seed, named from their parameters (`count=367,length_mm=3,seed=1`), and the
//! manifest `DIR/sweep.json` that freezes them for the tasks that run them.

use crate::spec::SweepSpec;
use anyhow::{bail, Context, Result};
use config::Config;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One run of a sweep.
#[derive(Debug, Clone)]
pub struct Case {
    /// Stable and readable: its parameters as `label=value`, joined by commas.
    pub name: String,
    /// Dotted config key and value (TOML) of each parameter, grid keys first.
    pub params: Vec<(String, String)>,
    /// The base configuration with the parameters applied.
    pub config: Config,
}

/// All cases of a sweep, in a fixed order (array task K runs case K).
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The cases, grid product first, then explicit cases, each repeated for every seed.
    pub cases: Vec<Case>,
}

/// What `DIR/sweep.json` holds: the case names and parameters; each case's resolved config
/// is `DIR/cases/<name>/config.toml`.
#[derive(Debug, Serialize, Deserialize)]
struct Manifest {
    software: String,
    cases: Vec<ManifestCase>,
}

#[derive(Debug, Serialize, Deserialize)]
struct ManifestCase {
    name: String,
    params: Vec<(String, String)>,
}

/// A value as it appears in a case name: integers and whole floats without a fraction
/// (3.0 → "3"), strings bare; characters that do not belong in a folder name become `_`.
fn name_value(v: &toml::Value) -> String {
    let text = match v {
        toml::Value::Float(f) if f.fract() == 0.0 && f.abs() < 1e15 => format!("{}", *f as i64),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    text.chars().map(|c| if c.is_ascii_alphanumeric() || "._-+".contains(c) { c } else { '_' }).collect()
}

/// The label of each key in names: its last part (`particles.count` → `count`), or the whole
/// key where two keys share their last part.
fn labels(keys: &[&str]) -> Vec<String> {
    let last = |k: &str| k.rsplit('.').next().unwrap_or(k).to_string();
    keys.iter()
        .map(|k| if keys.iter().filter(|o| last(o) == last(k)).count() > 1 { k.to_string() } else { last(k) })
        .collect()
}

impl Sweep {
    /// Expands `spec`: the grid's product (first key outermost), then the explicit cases,
    /// each with every seed; every case's config is checked, errors name the case and key.
    pub fn from_spec(spec: &SweepSpec) -> Result<Sweep> {
        // Each key on its own first, so that an error names the key as SWEEP.toml spells it.
        let single = spec.grid.iter().flat_map(|(k, vs)| vs.iter().map(move |v| ("grid key", k, v)));
        let explicit = spec.cases.iter().flatten().map(|(k, v)| ("case key", k, v));
        for (what, key, value) in single.chain(explicit) {
            spec.base
                .with_overrides(&[format!("{key}={value}")])
                .with_context(|| format!("{what} `{key}` = {value}"))?;
        }
        let mut points: Vec<Vec<(String, toml::Value)>> = Vec::new();
        if !spec.grid.is_empty() {
            points.push(Vec::new());
            for (key, values) in &spec.grid {
                points = points
                    .into_iter()
                    .flat_map(|p| {
                        values.iter().map(move |v| {
                            let mut p = p.clone();
                            p.push((key.clone(), v.clone()));
                            p
                        })
                    })
                    .collect();
            }
        }
        points.extend(spec.cases.iter().cloned());
        if points.is_empty() {
            points.push(Vec::new());
        }
        let seeds: Vec<Option<u64>> = match &spec.seeds {
            Some(s) => s.iter().map(|&s| Some(s)).collect(),
            None => vec![None],
        };
        let mut cases = Vec::new();
        for point in points {
            for &seed in &seeds {
                let mut params: Vec<(String, toml::Value)> = point.clone();
                if let Some(s) = seed {
                    params.retain(|(k, _)| k != "seed");
                    params.push(("seed".into(), toml::Value::Integer(s as i64)));
                }
                let keys: Vec<&str> = params.iter().map(|(k, _)| k.as_str()).collect();
                let name = if params.is_empty() {
                    "base".to_string()
                } else {
                    let parts: Vec<String> =
                        labels(&keys).iter().zip(&params).map(|(l, (_, v))| format!("{l}={}", name_value(v))).collect();
                    parts.join(",")
                };
                let params: Vec<(String, String)> = params.iter().map(|(k, v)| (k.clone(), v.to_string())).collect();
                let sets: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
                let config = spec.base.with_overrides(&sets).with_context(|| format!("case {name}"))?;
                cases.push(Case { name, params, config });
            }
        }
        let mut names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            bail!("two cases are both named {}: the grid, the cases and the seeds repeat a combination", w[0]);
        }
        Ok(Sweep { cases })
    }

    /// The folder of case `name` in sweep folder `dir`.
    pub fn case_dir(dir: &Path, name: &str) -> PathBuf {
        dir.join("cases").join(name)
    }

    /// The log of case `k` (its array task or local job).
    pub fn log_path(dir: &Path, k: usize) -> PathBuf {
        dir.join("logs").join(format!("case-{k}.log"))
    }

    /// Writes `dir/sweep.json` and each case's `config.toml` (a config that differs from the
    /// stored one replaces it; the case's run then reuses only what still matches).
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir.join("logs")).with_context(|| format!("cannot create {}", dir.display()))?;
        for c in &self.cases {
            let case_dir = Sweep::case_dir(dir, &c.name);
            std::fs::create_dir_all(&case_dir).with_context(|| format!("cannot create {}", case_dir.display()))?;
            formats::write_then_rename(&case_dir.join("config.toml"), c.config.to_toml().as_bytes())?;
        }
        let manifest = Manifest {
            software: format!("vipgran {}", env!("CARGO_PKG_VERSION")),
            cases: self.cases.iter().map(|c| ManifestCase { name: c.name.clone(), params: c.params.clone() }).collect(),
        };
        Ok(formats::write_then_rename(&dir.join("sweep.json"), serde_json::to_string_pretty(&manifest)?.as_bytes())?)
    }

    /// Reads the sweep written to `dir` by [`Sweep::write`].
    pub fn read(dir: &Path) -> Result<Sweep> {
        let path = dir.join("sweep.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("{} is not a sweep folder (no readable sweep.json)", dir.display()))?;
        let manifest: Manifest = serde_json::from_str(&text).with_context(|| format!("{}", path.display()))?;
        let cases = manifest
            .cases
            .into_iter()
            .map(|m| {
                let config = Config::from_file(&Sweep::case_dir(dir, &m.name).join("config.toml"))?;
                Ok(Case { name: m.name, params: m.params, config })
            })
            .collect::<Result<Vec<Case>>>()?;
        Ok(Sweep { cases })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> SweepSpec {
        SweepSpec::from_toml(text, "test.toml", Path::new(".")).unwrap()
    }

    #[test]
    fn names_are_short_stable_and_unique() {
        let s = spec(
            "seeds = [3]\n[grid]\nparticles.length_mm = [3.0, 6.5]\n\"camera.bottom.noise_sigma\" = [0.0]\n\
             \"camera.front.noise_sigma\" = [2.0]\nvelocity.mode = [\"rods\"]\n",
        );
        let names: Vec<String> = Sweep::from_spec(&s).unwrap().cases.into_iter().map(|c| c.name).collect();
        // Keys sort; labels are the last part unless two keys share it.
        assert_eq!(
            names,
            [
                "camera.bottom.noise_sigma=0,camera.front.noise_sigma=2,length_mm=3,mode=rods,seed=3",
                "camera.bottom.noise_sigma=0,camera.front.noise_sigma=2,length_mm=6.5,mode=rods,seed=3",
            ]
        );
    }

    #[test]
    fn the_grid_is_a_product_and_cases_add_to_it() {
        let s = spec("seeds = [1, 2]\n[grid]\n\"particles.count\" = [10, 20, 30]\n[[case]]\n\"particles.count\" = 92\n\"particles.length_mm\" = 6.0\n");
        let sweep = Sweep::from_spec(&s).unwrap();
        assert_eq!(sweep.cases.len(), (3 + 1) * 2);
        let last = sweep.cases.last().unwrap();
        assert_eq!(last.name, "count=92,length_mm=6,seed=2");
        assert_eq!((last.config.particles.count, last.config.particles.length_mm, last.config.seed), (92, 6.0, 2));
        assert_eq!(sweep.cases[2].config.particles.count, 20);
    }
}
