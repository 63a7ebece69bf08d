//! The line a dotted key path (`fluid_block[0].lo`) sits on, for messages.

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
