#![warn(missing_docs)]
//! vipgran's configuration: the TOML schema shared by every stage (simulation, camera,
//! analysis), its validation with errors that name the key and line, the embedded default,
//! the piston geometry that the simulation, the renderer and the analysis all need, and the
//! per-frame [`Snapshot`] of the ensemble that flows between them.

mod geometry;
mod overrides;
mod schema;
mod snapshot;
mod validate;
mod view;

pub use geometry::{frames_per_period, paper_phase, Geometry, PhaseBins};
pub use schema::*;
pub use snapshot::{Checkpoint, Snapshot};
pub use validate::{MAX_IMAGE_PX, MAX_WINDOW_PX, MIN_SLICES};
pub use view::{ParseViewError, View};

use std::fmt;
use std::path::Path;

/// The embedded default: a small case of the paper's setup that runs end to end in minutes.
pub const DEFAULT_TOML: &str = include_str!("default.toml");

/// What is wrong with a configuration, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// The file (or "<config>" for text).
    pub source_name: String,
    /// 1-based line of the offending key, when known.
    pub line: Option<usize>,
    /// Dotted key path, e.g. `particles.restitution`.
    pub key: String,
    /// What is wrong with it.
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source_name)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": `{}`: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for ConfigError {}

/// A legal but suspicious setting.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigWarning {
    /// Dotted key path.
    pub key: String,
    /// Why it is suspicious.
    pub message: String,
}

impl fmt::Display for ConfigWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: {}", self.key, self.message)
    }
}

impl Config {
    /// Parses and validates TOML text; `source_name` names it in errors.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Config, ConfigError> {
        let cfg: Config = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| line_of(text, s.start));
            let message = e.message().trim().to_string();
            let key = unknown_key(&message).unwrap_or_default();
            ConfigError { source_name: source_name.to_string(), line, key, message }
        })?;
        if let Some((key, message)) = validate::first_error(&cfg) {
            let line = validate::line_of_key(text, &key);
            return Err(ConfigError { source_name: source_name.to_string(), line, key, message });
        }
        Ok(cfg)
    }

    /// Reads and validates a configuration file.
    pub fn from_file(path: &Path) -> Result<Config, ConfigError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            source_name: name.clone(),
            line: None,
            key: String::new(),
            message: format!("cannot read: {e}"),
        })?;
        Config::from_toml(&text, &name)
    }

    /// A path to a TOML file, or TOML text itself (as Python's `simulate(config)` accepts).
    pub fn from_path_or_text(arg: &str) -> Result<Config, ConfigError> {
        let looks_like_text = arg.contains('\n') || arg.contains('=') || arg.contains('[');
        if !looks_like_text && Path::new(arg).exists() {
            Config::from_file(Path::new(arg))
        } else if looks_like_text {
            Config::from_toml(arg, "<config>")
        } else {
            Err(ConfigError {
                source_name: arg.to_string(),
                line: None,
                key: String::new(),
                message: "no such file (and not TOML text)".into(),
            })
        }
    }

    /// The embedded default configuration.
    pub fn embedded_default() -> Config {
        Config::from_toml(DEFAULT_TOML, "<embedded default>").expect("embedded default is valid")
    }

    /// The resolved configuration as TOML (every key, defaults filled in).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("config serialises")
    }

    /// This configuration with `key=value` overrides (dotted keys, TOML values; a value that
    /// is not TOML is taken as a string), e.g. `camera.bottom.noise_sigma=0`; a numeric part
    /// indexes an array (`gravity.acceleration_m_s2.2=-9.81`) or an array of tables. Errors
    /// name the `--set` argument they come from.
    pub fn with_overrides(&self, sets: &[String]) -> Result<Config, ConfigError> {
        if sets.is_empty() {
            return Ok(self.clone());
        }
        let mut doc: toml_edit::DocumentMut = self.to_toml().parse().expect("resolved config parses");
        let mut keys = Vec::new();
        for s in sets {
            let bad = |key: &str, message: String| ConfigError {
                source_name: format!("--set {s}"),
                line: None,
                key: key.to_string(),
                message,
            };
            let (key, value) = s.split_once('=').ok_or_else(|| bad("", "expected key=value".into()))?;
            let key = key.trim();
            let value: toml_edit::Value = value.trim().parse().unwrap_or_else(|_| toml_edit::Value::from(value.trim()));
            overrides::set(&mut doc, key, value).map_err(|m| bad(key, m))?;
            keys.push(key);
        }
        let text = doc.to_string();
        Config::from_toml(&text, "--set").map_err(|e| overrides::blame(e, &text, sets, &keys))
    }

    /// This configuration validated again after a change in code (e.g. `simulate --frames`);
    /// errors cite `source_name` and the key, without a line.
    pub fn validated(self, source_name: &str) -> Result<Config, ConfigError> {
        match validate::first_error(&self) {
            Some((key, message)) => Err(ConfigError { source_name: source_name.to_string(), line: None, key, message }),
            None => Ok(self),
        }
    }

    /// Legal but suspicious settings (windows larger than the images, a threshold above the
    /// background) as warnings naming the key; `vipgran config FILE` prints them.
    pub fn warnings(&self) -> Vec<ConfigWarning> {
        validate::warnings(self).into_iter().map(|(key, message)| ConfigWarning { key, message }).collect()
    }

    /// The part of the configuration that determines the simulation (the cameras and the
    /// analysis set to their defaults), as TOML: two configs with the same text give the same
    /// trajectory.
    pub fn simulation_toml(&self) -> String {
        Config {
            camera: Cameras::default(),
            density: DensityAnalysis::default(),
            velocity: VelocityAnalysis::default(),
            ..self.clone()
        }
        .to_toml()
    }

    /// The geometry (in metres and seconds) that every stage shares.
    pub fn geometry(&self) -> Geometry {
        Geometry::from_config(self)
    }
}

fn line_of(text: &str, byte: usize) -> usize {
    text[..byte.min(text.len())].matches('\n').count() + 1
}

/// serde's "unknown field `x`, expected ..." names the key.
fn unknown_key(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(rest[..rest.find('`')?].to_string())
}

#[cfg(test)]
mod tests;
