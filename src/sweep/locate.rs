//! Finds the line of a dotted key in a sweep file's source, so that a value that parses but is
//! wrong can be reported where the user wrote it.

use toml::de::{DeTable, DeValue};

/// 1-based line of the dotted `path` (`vehicle.sprung_mass`, `axis[1].range.steps`) in `src`,
/// or of its nearest enclosing table that is present.
pub fn line_of(src: &str, path: &str) -> Option<usize> {
    let doc = DeTable::parse(src).ok()?;
    let mut best = None;
    let mut table: &DeTable = doc.get_ref();
    let mut parts = path.split('.').peekable();
    while let Some(part) = parts.next() {
        let (name, index) = match part.find('[') {
            Some(i) => (
                &part[..i],
                part[i + 1..].trim_end_matches(']').parse::<usize>().ok(),
            ),
            None => (part, None),
        };
        let Some((key, value)) = table.iter().find(|(k, _)| k.get_ref().as_ref() == name) else {
            break;
        };
        best = Some(key.span().start);
        let mut v = value;
        if let (Some(i), DeValue::Array(a)) = (index, v.get_ref()) {
            v = a.get(i)?;
            best = Some(v.span().start);
        }
        match v.get_ref() {
            DeValue::Table(t) if parts.peek().is_some() => table = t,
            _ => {
                if parts.peek().is_none() {
                    best = Some(key.span().start);
                    if index.is_some() {
                        best = Some(v.span().start);
                    }
                }
                break;
            }
        }
    }
    best.map(|offset| src[..offset.min(src.len())].matches('\n').count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_tables_and_array_items() {
        let src = "name = \"x\"\n\n[vehicle]\nsprung_mass = -3.0\nunsprung_mass = 40\n\n[[axis]]\nparameter = \"a\"\n\n[[axis]]\nparameter = \"b\"\nrange = { from = 1, to = 2, steps = 0 }\n";
        assert_eq!(line_of(src, "vehicle.sprung_mass"), Some(4));
        assert_eq!(line_of(src, "vehicle.unsprung_mass"), Some(5));
        assert_eq!(line_of(src, "vehicle.gravity"), Some(3));
        assert_eq!(line_of(src, "axis[1].range.steps"), Some(12));
        assert_eq!(line_of(src, "axis[0].parameter"), Some(8));
        assert_eq!(line_of(src, "nothing.here"), None);
    }
}
