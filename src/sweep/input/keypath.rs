//! Dotted key paths into a TOML document (`rotor.rotor_speed_rad_s`, `wing.modes.q2.stiffness`):
//! the one way the sweep specification, the fit's fitted-aircraft writer and the workstation
//! address aircraft keys, in values ([`get`], [`set_existing`]) and in documents edited with
//! their comments kept ([`edit_slot_mut`], [`edit_leaf_mut`]).
//!
//! A path is a list of segments separated by dots. A segment into a table is a key; a segment
//! into an array (of tables) is a numeric index or the `name` of an element, so
//! `wing.modes.q2.stiffness` and `wing.modes.1.stiffness` both name the stiffness of the wing
//! mode called `q2` when it is the second one.

use toml_edit::{Item, TableLike, Value};

use crate::model::input::Validator;

/// The index of the element that `segment` names among `count` elements whose `name` keys are
/// `names`: a numeric index in range, or the element whose `name` equals the segment. The one
/// rule for array segments, in values and in edited documents.
fn element_position<'a>(
    mut names: impl Iterator<Item = Option<&'a str>>,
    count: usize,
    segment: &str,
) -> Option<usize> {
    segment
        .parse::<usize>()
        .ok()
        .filter(|&i| i < count)
        .or_else(|| names.position(|n| n == Some(segment)))
}

/// The index of the element of `items` that `segment` names ([`element_position`]).
fn element_index(items: &[toml::Value], segment: &str) -> Option<usize> {
    element_position(
        items
            .iter()
            .map(|item| item.get("name").and_then(toml::Value::as_str)),
        items.len(),
        segment,
    )
}

/// The value at dotted `path` of `root`, if the path exists.
#[must_use]
pub fn get<'a>(root: &'a toml::Value, path: &str) -> Option<&'a toml::Value> {
    let mut node = root;
    for segment in path.split('.') {
        node = match node {
            toml::Value::Table(table) => table.get(segment)?,
            toml::Value::Array(items) => &items[element_index(items, segment)?],
            _ => return None,
        };
    }
    Some(node)
}

/// The number a value holds: a float, or an integer as a float.
#[must_use]
pub fn as_number(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The number (float, or integer as a float) at dotted `path` of `root`.
#[must_use]
pub fn number_at(root: &toml::Value, path: &str) -> Option<f64> {
    as_number(get(root, path)?)
}

/// The array of numbers `table.name` of the table at `key`. A missing array is an issue at
/// `key.name`, an element that is not a number an issue at `key.name[i]` (shown by `show`) and
/// left out.
pub fn number_list(
    v: &mut Validator,
    key: &str,
    table: &toml::Table,
    name: &str,
    show: fn(&toml::Value) -> String,
) -> Vec<f64> {
    let Some(items) = table.get(name).and_then(toml::Value::as_array) else {
        v.issue(&format!("{key}.{name}"), "", "missing: an array of numbers");
        return Vec::new();
    };
    items
        .iter()
        .enumerate()
        .filter_map(|(i, x)| {
            let n = as_number(x);
            if n.is_none() {
                v.issue(&format!("{key}.{name}[{i}]"), show(x), "must be a number");
            }
            n
        })
        .collect()
}

/// True when the value at dotted `path` of `root` exists and is an integer.
#[must_use]
pub fn is_integer_at(root: &toml::Value, path: &str) -> bool {
    get(root, path).is_some_and(toml::Value::is_integer)
}

/// Sets the existing leaf at dotted `path` in `root` to `value`, creating nothing. Returns the
/// reason on failure (naming the missing key and what the table has instead). Integers are
/// accepted for floats, and whole floats for integers.
pub fn set_existing(root: &mut toml::Value, path: &str, value: &toml::Value) -> Result<(), String> {
    let mut node = root;
    let segments: Vec<&str> = path.split('.').collect();
    for (depth, segment) in segments.iter().enumerate() {
        let here = segments[..depth].join(".");
        node = match node {
            toml::Value::Table(table) => {
                if !table.contains_key(*segment) {
                    let mut known: Vec<&str> = table.keys().map(String::as_str).collect();
                    known.sort_unstable();
                    let place = if here.is_empty() {
                        "at the top level".to_string()
                    } else {
                        format!("in `{here}`")
                    };
                    return Err(format!(
                        "no key `{segment}` {place} of the aircraft (it has: {})",
                        known.join(", ")
                    ));
                }
                table
                    .get_mut(*segment)
                    .ok_or_else(|| format!("no key `{segment}`"))?
            }
            toml::Value::Array(items) => {
                let len = items.len();
                let index = element_index(items, segment).ok_or_else(|| {
                    format!(
                        "`{here}` is an array of {len}; `{segment}` is neither an index into it \
                         nor the name of an element"
                    )
                })?;
                &mut items[index]
            }
            _ => {
                return Err(format!(
                    "`{here}` is a value, not a table: it has no `{segment}`"
                ));
            }
        };
    }
    let new = match (&*node, value) {
        (toml::Value::Table(_), _) => {
            return Err(format!("`{path}` is a table; override the keys inside it"));
        }
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
        (toml::Value::Integer(_), toml::Value::Float(f)) => {
            if f.fract() == 0.0 && f.abs() < 9.0e15 {
                toml::Value::Integer(*f as i64)
            } else {
                return Err(format!("`{path}` is an integer in the aircraft"));
            }
        }
        (old, new) if old.same_type(new) => new.clone(),
        (old, new) => {
            return Err(format!(
                "`{path}` is a {} in the aircraft, not a {}",
                old.type_str(),
                new.type_str()
            ));
        }
    };
    *node = new;
    Ok(())
}

/// The key path of `key` inside the table at path `prefix` (empty at the root).
fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Flattens a table of overrides (dotted keys, quoted or as nested tables) into (key path,
/// value) pairs, in the table's key order.
#[must_use]
pub fn flatten(table: &toml::Table) -> Vec<(String, toml::Value)> {
    fn walk(table: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
        for (key, value) in table {
            let path = join(prefix, key);
            match value {
                toml::Value::Table(t) => walk(t, &path, out),
                _ => out.push((path, value.clone())),
            }
        }
    }
    let mut out = Vec::new();
    walk(table, "", &mut out);
    out
}

/// The leaf at flattened key path `path` (as [`flatten`] names it) of a table of a document
/// being edited with its comments kept (toml_edit), wherever it is written: as nested tables,
/// dotted or quoted keys.
pub fn edit_leaf_mut<'a>(table: &'a mut dyn TableLike, path: &str) -> Option<&'a mut Item> {
    fn walk<'a>(table: &'a mut dyn TableLike, prefix: &str, path: &str) -> Option<&'a mut Item> {
        for (key, item) in table.iter_mut() {
            let full = join(prefix, key.get());
            if full == path && !item.is_table_like() {
                return Some(item);
            }
            if path.starts_with(&format!("{full}."))
                && let Some(inner) = item.as_table_like_mut()
                && let Some(found) = walk(inner, &full, path)
            {
                return Some(found);
            }
        }
        None
    }
    walk(table, "", path)
}

/// A place a dotted key path leads to in a document edited with `toml_edit`.
pub enum EditSlot<'a> {
    /// A `key = value` line (it can carry a comment).
    Line(&'a mut Item),
    /// A value inside an inline table or an array (no comment of its own).
    Inner(&'a mut Value),
}

/// The place dotted `path` names in an edited `table`, with array elements (of tables or of
/// inline tables) by index or `name` as in [`get`]: nested tables as written.
pub fn edit_slot_mut<'a>(table: &'a mut dyn TableLike, path: &str) -> Option<EditSlot<'a>> {
    let segments: Vec<&str> = path.split('.').collect();
    edit_find(table, &segments)
}

fn edit_find<'a>(table: &'a mut dyn TableLike, segments: &[&str]) -> Option<EditSlot<'a>> {
    let (first, rest) = segments.split_first()?;
    let item = table.get_mut(first)?;
    if rest.is_empty() {
        return Some(EditSlot::Line(item));
    }
    match item {
        Item::Table(t) => edit_find(t, rest),
        Item::ArrayOfTables(tables) => {
            let names: Vec<Option<String>> = tables
                .iter()
                .map(|t| t.get("name").and_then(Item::as_str).map(str::to_string))
                .collect();
            let i = element_position(names.iter().map(Option::as_deref), names.len(), rest[0])?;
            if rest.len() < 2 {
                return None;
            }
            edit_find(tables.get_mut(i)?, &rest[1..])
        }
        Item::Value(v) => edit_find_inner(v, rest),
        Item::None => None,
    }
}

fn edit_find_inner<'a>(value: &'a mut Value, segments: &[&str]) -> Option<EditSlot<'a>> {
    let Some((first, rest)) = segments.split_first() else {
        return Some(EditSlot::Inner(value));
    };
    let child = match value {
        Value::InlineTable(t) => t.get_mut(first)?,
        Value::Array(items) => {
            let names: Vec<Option<String>> = items
                .iter()
                .map(|v| {
                    v.as_inline_table()
                        .and_then(|t| t.get("name"))
                        .and_then(Value::as_str)
                        .map(str::to_string)
                })
                .collect();
            let i = element_position(names.iter().map(Option::as_deref), names.len(), first)?;
            items.get_mut(i)?
        }
        _ => return None,
    };
    edit_find_inner(child, rest)
}

/// Replaces the value of `item`, keeping the comment and spacing around it.
pub fn set_keeping_decor(item: &mut Item, value: impl Into<toml_edit::Value>) {
    let mut value = value.into();
    if let Some(old) = item.as_value() {
        *value.decor_mut() = old.decor().clone();
    }
    *item = Item::Value(value);
}

/// Sets the leaf at flattened `path` of an edited `table` where it is written (keeping its
/// comment, [`edit_leaf_mut`]), or adds it as one quoted dotted key
/// (`"rotor.rotor_speed_rad_s" = 40.0`).
pub fn edit_set(table: &mut dyn TableLike, path: &str, value: impl Into<toml_edit::Value>) {
    if let Some(item) = edit_leaf_mut(table, path) {
        set_keeping_decor(item, value);
    } else {
        table.insert(path, Item::Value(value.into()));
    }
}

/// A value as messages show it: strings quoted, everything else as TOML writes it.
#[must_use]
pub fn show(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn aircraft() -> toml::Value {
        toml::from_str(
            "[rotor]\nblades = 3\nrotor_speed_rad_s = 48.0\n\
             [[wing.modes]]\nname = \"q1\"\nstiffness = 1.0\n\
             [[wing.modes]]\nname = \"q2\"\nstiffness = 2.0\n",
        )
        .unwrap()
    }

    #[test]
    fn array_elements_are_addressed_by_index_or_name() {
        let a = aircraft();
        assert_eq!(number_at(&a, "wing.modes.q2.stiffness"), Some(2.0));
        assert_eq!(number_at(&a, "wing.modes.1.stiffness"), Some(2.0));
        assert_eq!(number_at(&a, "wing.modes.q3.stiffness"), None);
        assert_eq!(number_at(&a, "rotor.blades"), Some(3.0));
        assert!(is_integer_at(&a, "rotor.blades"));
        assert!(!is_integer_at(&a, "rotor.rotor_speed_rad_s"));
    }

    #[test]
    fn setting_creates_nothing_and_says_why() {
        let mut a = aircraft();
        set_existing(&mut a, "wing.modes.q2.stiffness", &toml::Value::Integer(5)).unwrap();
        assert_eq!(
            get(&a, "wing.modes.q2.stiffness"),
            Some(&toml::Value::Float(5.0))
        );
        let err = set_existing(&mut a, "rotor.radius", &toml::Value::Float(1.0)).unwrap_err();
        assert!(err.contains("no key `radius` in `rotor`"), "{err}");
        assert!(err.contains("blades, rotor_speed_rad_s"), "{err}");
        let err = set_existing(&mut a, "rotor.blades", &toml::Value::Float(2.5)).unwrap_err();
        assert!(err.contains("is an integer"), "{err}");
        let err =
            set_existing(&mut a, "wing.modes.x.stiffness", &toml::Value::Float(1.0)).unwrap_err();
        assert!(
            err.contains("neither an index into it nor the name"),
            "{err}"
        );
    }

    #[test]
    fn nested_and_dotted_overrides_flatten_alike() {
        let nested: toml::Table = toml::from_str("[rotor]\nblades = 4\n").unwrap();
        let dotted: toml::Table = toml::from_str("\"rotor.blades\" = 4\n").unwrap();
        assert_eq!(flatten(&nested), flatten(&dotted));
        assert_eq!(
            flatten(&nested),
            vec![("rotor.blades".to_string(), toml::Value::Integer(4))]
        );
    }
}
