//! `--set key=value`: one value put into the resolved configuration at a dotted key, and the
//! `--set` argument an error after the merge comes from.

use crate::ConfigError;
use toml_edit::{DocumentMut, Item, Table, TableLike, Value};

/// Puts `value` at the dotted `key` of `doc`; a missing table is created (the schema check
/// then names an unknown key), a value in the way or a bad array index is an error.
pub fn set(doc: &mut DocumentMut, key: &str, value: Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').map(str::trim).collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err("expected a dotted key such as particles.count".into());
    }
    let (last, path) = parts.split_last().expect("split gives at least one part");
    let mut table: &mut dyn TableLike = doc.as_table_mut();
    let mut i = 0;
    while i < path.len() {
        let here = parts[..=i].join(".");
        if i + 1 == path.len() {
            if let Some(a) = table.get_mut(path[i]).and_then(Item::as_array_mut) {
                let k = index(last, a.len(), &here)?;
                a.replace(k, value);
                return Ok(());
            }
        }
        let item = table.entry(path[i]).or_insert(Item::Table(Table::new()));
        table = match item {
            Item::ArrayOfTables(a) => {
                i += 1;
                let (len, next) = (a.len(), parts[i]);
                let k = index(next, len, &here)?;
                a.get_mut(k).expect("index checked")
            }
            Item::Table(t) => t,
            Item::Value(Value::InlineTable(t)) => t,
            _ => return Err(format!("`{here}` is a value, not a table, so `{key}` names no key")),
        };
        i += 1;
    }
    if table.get(last).is_some_and(|it| it.is_table_like() || it.is_array_of_tables()) {
        return Err(format!("`{key}` is a table: set one of its keys"));
    }
    table.insert(last, Item::Value(value));
    Ok(())
}

/// Part `part` of a key as an index into an array of `len` at `here`.
fn index(part: &str, len: usize, here: &str) -> Result<usize, String> {
    part.parse::<usize>()
        .ok()
        .filter(|&k| k < len)
        .ok_or_else(|| format!("`{here}` is an array of {len}: index it with 0..{len}, got {part:?}"))
}

/// The error of the merged configuration `text`, cited as the `--set` argument it comes from
/// (the one whose key, or line in `text`, it names; all of them when none does), never by a
/// line of `text`, which the user never saw.
pub fn blame(e: ConfigError, text: &str, sets: &[String], keys: &[&str]) -> ConfigError {
    let related = |k: &str| {
        !e.key.is_empty()
            && (k == e.key
                || k.starts_with(&format!("{}.", e.key))
                || e.key.starts_with(&format!("{k}."))
                || k.ends_with(&format!(".{}", e.key)))
    };
    let by_line = |k: &str| e.line.is_some() && crate::validate::line_of_key(text, k) == e.line;
    let culprit = keys.iter().rposition(|k| related(k)).or_else(|| keys.iter().rposition(|k| by_line(k)));
    let source_name = match culprit {
        Some(i) => format!("--set {}", sets[i]),
        None => sets.iter().map(|s| format!("--set {s}")).collect::<Vec<_>>().join(" "),
    };
    ConfigError { source_name, line: None, ..e }
}
