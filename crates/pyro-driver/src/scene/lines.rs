//! The line a dotted key path (`fluid_block[0].lo`) sits on, for messages.

use super::SceneError;
use std::path::Path;
use toml::de::{DeTable, DeValue};

/// 1-based line of the dotted key path (`fluid_block[0].lo`), or of the
/// deepest part of it that exists.
pub fn line_of(source: &str, key: &str) -> Option<usize> {
    let root = DeTable::parse(source).ok()?;
    let mut span = root.span();
    let mut table: Option<&DeTable> = Some(root.get_ref());
    let mut array_value: Option<&DeValue> = None;
    for part in key.split('.') {
        let (name, index) = match part.find('[') {
            Some(i) => (
                &part[..i],
                part[i + 1..].trim_end_matches(']').parse::<usize>().ok(),
            ),
            None => (part, None),
        };
        let t = match (table, array_value) {
            (Some(t), _) => t,
            (None, Some(DeValue::Table(t))) => t,
            _ => break,
        };
        let Some((k, v)) = t.iter().find(|(k, _)| k.get_ref().as_ref() == name) else {
            break;
        };
        span = k.span();
        table = None;
        array_value = None;
        match (v.get_ref(), index) {
            (DeValue::Array(items), Some(i)) => {
                let Some(item) = items.get(i) else { break };
                span = item.span();
                if let DeValue::Table(inner) = item.get_ref() {
                    table = Some(inner);
                }
            }
            (DeValue::Table(inner), None) => table = Some(inner),
            (other, _) => array_value = Some(other),
        }
    }
    Some(source[..span.start.min(source.len())].matches('\n').count() + 1)
}

/// A table whose keys are shared with the models' own key structs (a
/// `[[material]]` holds the heat model's `conductivity`) is read through
/// serde's `flatten`, which reports an unknown key at the table's first
/// line and without the list of known keys. This finds the key's own line
/// in that table and says so; `None` for every other error.
pub fn unknown_key_in_table(source: &str, e: &toml::de::Error, path: &Path) -> Option<SceneError> {
    let message = e.message();
    let key = message
        .strip_prefix("unknown field `")?
        .split('`')
        .next()?
        .to_owned();
    if message.contains("expected") {
        return None; // toml already points at the key and lists the known ones
    }
    let table_line = source[..e.span()?.start.min(source.len())]
        .matches('\n')
        .count()
        + 1;
    let line = source
        .lines()
        .enumerate()
        .skip(table_line)
        .take_while(|(_, l)| !l.trim_start().starts_with('['))
        .find(|(_, l)| {
            let l = l.trim_start();
            l.strip_prefix(key.as_str())
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map_or(table_line, |(i, _)| i + 1);
    Some(SceneError::Invalid {
        path: path.to_owned(),
        key,
        line: Some(line),
        reason: format!("unknown key in the table that starts at line {table_line}"),
    })
}
