//! Declarative parameters: each parameter's doc, its full and quick defaults
//! and its allowed range stand together, once, in a [`params!`] block;
//! validation, `metro params` (TOML with every doc and range as comments),
//! `--set` and `--config` all come from that one place.
//!
//! ```ignore
//! metro::params! {
//!     /// Parameters of an experiment.
//!     pub struct Params (quick) {
//!         /// Independent runs averaged in each curve.
//!         runs: usize = if quick { 16 } else { 64 }, in_range(2, 100_000);
//!         /// Probability of the uniform mutation.
//!         p_uniform: f64 = 0.1, probability();
//!     }
//!     check(p) {
//!         if p.runs > 10 && p.p_uniform == 0.0 { return Err("…".into()) }
//!         Ok(())
//!     }
//! }
//! ```

use std::fmt::{Display, Write as _};

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{Error, Result};

/// A parameter set declared with [`params!`].
pub trait ParamSet: Serialize + DeserializeOwned + Clone + PartialEq {
    /// The defaults of the full run, or of `--quick`.
    fn defaults(quick: bool) -> Self;
    /// Every field: name, doc, allowed range, nested table.
    fn fields() -> Vec<Field>;
    /// Check every field's range and the relations between fields; messages
    /// name keys as the user sets them (`setup.width`).
    fn validate_at(&self, prefix: &str) -> Result<()>;
    fn validate(&self) -> Result<()> {
        self.validate_at("")
    }
    /// Complete the overrides of this table before the defaults fill the
    /// rest (a field that follows another the user set alone: a film height
    /// that keeps the scene's aspect), nested tables first; what the user
    /// should know about the overrides, one line each. `prefix` names the
    /// table as the user sets it (`setup`). The `complete(o, at)` block of
    /// [`params!`].
    fn complete_at(overrides: &mut Overrides, prefix: &str) -> Result<Vec<String>>;
}

/// The `--set` and `--config` values of a parameter set, as typed.
pub type Overrides = toml::Table;

/// A field of a parameter set, for `metro params` and error hints.
#[derive(Debug, Clone)]
pub struct Field {
    pub name: &'static str,
    pub doc: String,
    /// The allowed values in words.
    pub allowed: String,
    /// The fields of a nested table.
    pub nested: Option<fn() -> Vec<Field>>,
}

impl Field {
    pub fn new<T, R: Rule<T>>(name: &'static str, doc: &[&str], rule: &R) -> Field {
        Field {
            name,
            doc: doc
                .iter()
                .map(|l| l.trim())
                .collect::<Vec<_>>()
                .join(" ")
                .trim()
                .to_string(),
            allowed: rule.describe(),
            nested: rule.nested(),
        }
    }
}

/// What values a field accepts.
pub trait Rule<T> {
    /// Err(message naming `key`) unless `v` is allowed.
    fn check(&self, key: &str, v: &T) -> Result<()>;
    /// The allowed values in words ("2 ..= 100000").
    fn describe(&self) -> String;
    /// The fields of a nested table.
    fn nested(&self) -> Option<fn() -> Vec<Field>> {
        None
    }
    /// [`ParamSet::complete_at`] of a nested table's overrides.
    fn complete(&self, _key: &str, _overrides: &mut Overrides) -> Result<Vec<String>> {
        Ok(Vec::new())
    }
}

/// `prefix.name`, or `name` at the top level.
pub fn key(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// Run `rule` on a field (what [`params!`] expands to).
pub fn check_field<T, R: Rule<T>>(rule: &R, key: &str, v: &T) -> Result<()> {
    rule.check(key, v)
}

/// Complete a field's overrides through its rule (what [`params!`] expands to).
pub fn complete_field<T, R: Rule<T>>(
    rule: &R,
    key: &str,
    overrides: &mut Overrides,
) -> Result<Vec<String>> {
    rule.complete(key, overrides)
}

fn bad(key: &str, allowed: &str, got: impl Display) -> Error {
    Error::bad(format!("{key} must be {allowed}, got {got}"))
}

/// Any value of the type.
pub struct Any;
pub fn any() -> Any {
    Any
}
impl<T> Rule<T> for Any {
    fn check(&self, _: &str, _: &T) -> Result<()> {
        Ok(())
    }
    fn describe(&self) -> String {
        "any value".into()
    }
}

/// `lo <= v <= hi` (integers or numbers).
pub struct InRange<T>(T, T);
pub fn in_range<T>(lo: T, hi: T) -> InRange<T> {
    InRange(lo, hi)
}
/// Debug, not Display: Display spells 1e-300 out in 300 digits.
impl<T: PartialOrd + std::fmt::Debug> Rule<T> for InRange<T> {
    fn check(&self, key: &str, v: &T) -> Result<()> {
        if *v >= self.0 && *v <= self.1 {
            Ok(())
        } else {
            Err(bad(
                key,
                &format!("in {:?}..={:?}", self.0, self.1),
                format!("{v:?}"),
            ))
        }
    }
    fn describe(&self) -> String {
        format!("{:?} ..= {:?}", self.0, self.1)
    }
}

/// A finite number between `lo` and `hi`, each end open or closed.
pub struct Bounds {
    lo: f64,
    hi: f64,
    lo_open: bool,
    hi_open: bool,
}

impl Bounds {
    fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        let below = if self.hi_open {
            v < self.hi
        } else {
            v <= self.hi
        };
        above && below && v.is_finite()
    }
    fn words(&self) -> String {
        if self.hi == f64::INFINITY {
            return format!(
                "a finite number {} {:?}",
                if self.lo_open { ">" } else { ">=" },
                self.lo
            );
        }
        format!(
            "a number in {}{:?}, {:?}{}",
            if self.lo_open { "(" } else { "[" },
            self.lo,
            self.hi,
            if self.hi_open { ")" } else { "]" }
        )
    }
}

/// `lo < v < hi`.
pub fn open(lo: f64, hi: f64) -> Bounds {
    Bounds {
        lo,
        hi,
        lo_open: true,
        hi_open: true,
    }
}
/// `lo < v <= hi`.
pub fn left_open(lo: f64, hi: f64) -> Bounds {
    Bounds {
        lo,
        hi,
        lo_open: true,
        hi_open: false,
    }
}
/// `v > lo` and finite.
pub fn above(lo: f64) -> Bounds {
    Bounds {
        lo,
        hi: f64::INFINITY,
        lo_open: true,
        hi_open: true,
    }
}
/// A finite number > 0.
pub fn positive() -> Bounds {
    above(0.0)
}
impl Rule<f64> for Bounds {
    fn check(&self, key: &str, v: &f64) -> Result<()> {
        if self.contains(*v) {
            Ok(())
        } else {
            Err(bad(
                key,
                &self
                    .words()
                    .replacen("a number ", "", 1)
                    .replacen("a finite number ", "", 1),
                v,
            ))
        }
    }
    fn describe(&self) -> String {
        self.words()
    }
}

/// A probability in [0, 1].
pub struct Probability;
pub fn probability() -> Probability {
    Probability
}
impl Rule<f64> for Probability {
    fn check(&self, key: &str, v: &f64) -> Result<()> {
        if (0.0..=1.0).contains(v) {
            Ok(())
        } else {
            Err(bad(key, "a probability in [0, 1]", v))
        }
    }
    fn describe(&self) -> String {
        "a probability in [0, 1]".into()
    }
}

/// A list of `min ..= max` entries, each allowed by the inner rule.
pub struct List<R>(usize, usize, R);
pub fn list<R>(min: usize, max: usize, each: R) -> List<R> {
    List(min, max, each)
}
impl<T, R: Rule<T>> Rule<Vec<T>> for List<R> {
    fn check(&self, key: &str, v: &Vec<T>) -> Result<()> {
        if v.len() < self.0 || v.len() > self.1 {
            return Err(Error::bad(format!(
                "{key} must list {} to {} values, got {}",
                self.0,
                self.1,
                v.len()
            )));
        }
        for x in v {
            self.2.check(&format!("{key} values"), x)?;
        }
        Ok(())
    }
    fn describe(&self) -> String {
        format!(
            "a list of {} to {} values, each {}",
            self.0,
            self.1,
            self.2.describe()
        )
    }
}

/// A nested table of parameters (`--set setup.width=576`).
pub struct Table;
pub fn table() -> Table {
    Table
}
impl<T: ParamSet> Rule<T> for Table {
    fn check(&self, key: &str, v: &T) -> Result<()> {
        v.validate_at(key)
    }
    fn describe(&self) -> String {
        "a table".into()
    }
    fn nested(&self) -> Option<fn() -> Vec<Field>> {
        Some(T::fields)
    }
    fn complete(&self, key: &str, overrides: &mut Overrides) -> Result<Vec<String>> {
        T::complete_at(overrides, key)
    }
}

/// Declare a parameter set: each field's doc, default (`quick` names the
/// size flag inside the default expressions) and allowed values together;
/// an optional `check(p) { … }` block returns `Result<(), String>` for
/// relations between fields; an optional `complete(o, at) { … }` block
/// completes the overrides `o` of the table the user calls `at`
/// ([`ParamSet::complete_at`]) and returns `Result<Vec<String>, String>`.
#[macro_export]
macro_rules! params {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident ($quick:ident) {
            $(
                $(#[doc = $doc:literal])*
                $field:ident : $ty:ty = $default:expr , $rule:expr ;
            )*
        }
        $( check ($p:ident) $check:block )?
        $( complete ($o:ident, $at:ident) $complete:block )?
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, ::serde::Serialize, ::serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        $vis struct $name {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }

        impl $crate::params::ParamSet for $name {
            #[allow(unused_variables)]
            fn defaults($quick: bool) -> Self {
                $name { $( $field: $default, )* }
            }
            fn fields() -> Vec<$crate::params::Field> {
                vec![ $( $crate::params::Field::new::<$ty, _>(
                    stringify!($field), &[$($doc),*], &$rule,
                ), )* ]
            }
            fn validate_at(&self, prefix: &str) -> $crate::error::Result<()> {
                $( $crate::params::check_field(
                    &$rule, &$crate::params::key(prefix, stringify!($field)), &self.$field,
                )?; )*
                $( {
                    let $p = self;
                    let relations: ::std::result::Result<(), String> = (|| $check)();
                    relations.map_err(|m| $crate::error::Error::bad(
                        if prefix.is_empty() { m } else { format!("{prefix}: {m}") }
                    ))?;
                } )?
                Ok(())
            }
            #[allow(unused_mut)]
            fn complete_at(
                overrides: &mut $crate::params::Overrides,
                prefix: &str,
            ) -> $crate::error::Result<Vec<String>> {
                let mut notes = Vec::new();
                $( if let Some(sub) = overrides.get_mut(stringify!($field)).and_then(|v| v.as_table_mut()) {
                    notes.extend($crate::params::complete_field::<$ty, _>(
                        &$rule, &$crate::params::key(prefix, stringify!($field)), sub,
                    )?);
                } )*
                $( {
                    let ($o, $at) = (&mut *overrides, prefix);
                    let own: ::std::result::Result<Vec<String>, String> = (|| $complete)();
                    notes.extend(own.map_err($crate::error::Error::bad)?);
                } )?
                Ok(notes)
            }
        }
    };
}

/// The parameters as a TOML file that explains itself: each field preceded by
/// its doc, its allowed values and (when it differs) its `--quick` default.
pub fn commented_toml<P: ParamSet>(p: &P, quick: &P, header: &str) -> Result<String> {
    let value = toml::Table::try_from(p).map_err(|e| Error::failed(e.to_string()))?;
    let quick = toml::Table::try_from(quick).map_err(|e| Error::failed(e.to_string()))?;
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "# {line}");
    }
    write_table(&mut s, "", &P::fields(), &value, Some(&quick));
    Ok(s)
}

fn write_table(
    s: &mut String,
    prefix: &str,
    fields: &[Field],
    value: &toml::Table,
    quick: Option<&toml::Table>,
) {
    for f in fields.iter().filter(|f| f.nested.is_none()) {
        let Some(v) = value.get(f.name) else { continue };
        s.push('\n');
        for line in wrap(&f.doc, 76) {
            let _ = writeln!(s, "# {line}");
        }
        let mut allowed = format!("Allowed: {}.", f.allowed);
        if let Some(q) = quick.and_then(|q| q.get(f.name)).filter(|q| *q != v) {
            let _ = write!(allowed, " --quick: {q}.");
        }
        for line in wrap(&allowed, 76) {
            let _ = writeln!(s, "# {line}");
        }
        let _ = writeln!(s, "{} = {v}", f.name);
    }
    for f in fields.iter().filter(|f| f.nested.is_some()) {
        let (Some(toml::Value::Table(sub)), Some(nested)) = (value.get(f.name), f.nested) else {
            continue;
        };
        let k = key(prefix, f.name);
        let _ = write!(s, "\n# {}\n[{k}]\n", f.doc);
        let q = quick.and_then(|q| q.get(f.name)).and_then(|v| v.as_table());
        write_table(s, &k, &nested(), sub, q);
    }
}

/// Words of `text` in lines of at most `width` characters.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for w in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + w.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(w);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Every override key that names no field, as `Err` with a hint: the full
/// dotted key when the name exists in a nested table (`width` →
/// `setup.width`), else the closest top-level name.
pub fn check_keys(name: &str, fields: &[Field], overrides: &toml::Table) -> Result<()> {
    check_keys_at(name, "", fields, fields, overrides)
}

fn check_keys_at(
    name: &str,
    prefix: &str,
    top: &[Field],
    fields: &[Field],
    overrides: &toml::Table,
) -> Result<()> {
    for (k, v) in overrides {
        let full = key(prefix, k);
        match fields.iter().find(|f| f.name == k) {
            Some(f) => match (f.nested, v) {
                (Some(nested), toml::Value::Table(sub)) => {
                    check_keys_at(name, &full, top, &nested(), sub)?
                }
                (Some(_), _) => {
                    return Err(Error::bad(format!(
                        "{name}: {full} is a table of parameters; set one of them as {full}.KEY=VALUE (see `metro params {name}`)"
                    )));
                }
                _ => {}
            },
            None => {
                let hint = find_nested(top, "", k)
                    .map(|p| format!("; did you mean {p}?"))
                    .unwrap_or_default();
                return Err(Error::bad(format!(
                    "{name}: unknown parameter {full}{hint} (see `metro params {name}`)"
                )));
            }
        }
    }
    Ok(())
}

fn find_nested(fields: &[Field], prefix: &str, name: &str) -> Option<String> {
    for f in fields {
        let k = key(prefix, f.name);
        if let Some(nested) = f.nested {
            let sub = nested();
            if sub.iter().any(|s| s.name == name) {
                return Some(key(&k, name));
            }
            if let Some(found) = find_nested(&sub, &k, name) {
                return Some(found);
            }
        }
    }
    None
}

/// Defaults for the size, merged with the overrides, parsed and validated.
///
/// A value of the wrong type is reported with the key it was given for
/// (`runs = -1: ...`), found by applying the overrides one at a time.
/// Keys that name no parameter are refused first, with the full dotted key
/// when the name belongs to a nested table; then the overrides are
/// completed ([`ParamSet::complete_at`]).
pub fn resolve<P: ParamSet>(name: &str, quick: bool, overrides: &toml::Table) -> Result<P> {
    resolve_noting(name, quick, overrides).map(|(p, _)| p)
}

/// [`resolve`], and the notes of [`ParamSet::complete_at`]: what the user
/// should know about the overrides, one line each.
pub fn resolve_noting<P: ParamSet>(
    name: &str,
    quick: bool,
    overrides: &toml::Table,
) -> Result<(P, Vec<String>)> {
    check_keys(name, &P::fields(), overrides)?;
    let mut completed = overrides.clone();
    let notes =
        P::complete_at(&mut completed, "").map_err(|e| Error::bad(format!("{name}: {e}")))?;
    let overrides = &completed;
    let defaults =
        toml::Table::try_from(P::defaults(quick)).map_err(|e| Error::failed(e.to_string()))?;
    let parse = |t: toml::Table| -> std::result::Result<P, String> {
        toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| friendly(&one_line(e.message())))
    };
    let mut table = defaults.clone();
    merge(&mut table, overrides);
    let p = match parse(table) {
        Ok(p) => p,
        Err(msg) => {
            let culprit = leaves(overrides, "").into_iter().find_map(|(key, v)| {
                let mut t = defaults.clone();
                merge(&mut t, &nested(&key, v.clone()));
                parse(t).err().map(|m| (key, v, m))
            });
            return Err(match culprit {
                Some((key, v, m)) => {
                    Error::bad(format!("{name}: {} = {}: {m}", one_line(&key), shown(&v)))
                }
                None => Error::bad(format!("{name}: {msg}")),
            });
        }
    };
    p.validate()
        .map_err(|e| Error::bad(format!("{name}: {e}")))?;
    Ok((p, notes))
}

/// The parameters of `value` that differ from `defaults`, as dotted keys
/// with their values (what `--set` would have to say).
pub fn differences(value: &toml::Table, defaults: &toml::Table) -> Vec<(String, toml::Value)> {
    let d: std::collections::BTreeMap<String, toml::Value> =
        leaves(defaults, "").into_iter().collect();
    leaves(value, "")
        .into_iter()
        .filter(|(k, v)| d.get(k) != Some(v))
        .collect()
}

/// Every leaf of a table as (dotted key, value); arrays are leaves.
fn leaves(t: &toml::Table, prefix: &str) -> Vec<(String, toml::Value)> {
    let mut out = Vec::new();
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(sub) if !sub.is_empty() => out.extend(leaves(sub, &key)),
            _ => out.push((key, v.clone())),
        }
    }
    out
}

/// The table holding only `value` at dotted `key`.
fn nested(key: &str, value: toml::Value) -> toml::Table {
    let mut v = value;
    for part in key.rsplit('.') {
        let mut t = toml::Table::new();
        t.insert(part.to_string(), v);
        v = toml::Value::Table(t);
    }
    match v {
        toml::Value::Table(t) => t,
        _ => toml::Table::new(),
    }
}

/// A value as the user typed it, cut short if long.
fn shown(v: &toml::Value) -> String {
    let s = one_line(&v.to_string());
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// serde's Rust type names in words a user of the CLI knows.
fn friendly(msg: &str) -> String {
    let mut s = msg.to_string();
    for (rust, words) in [
        ("expected usize", "expected a whole number >= 0"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected u16", "expected a whole number >= 0"),
        ("expected u8", "expected a whole number >= 0"),
        ("expected i64", "expected a whole number"),
        ("expected i32", "expected a whole number"),
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
        ("expected a sequence", "expected a list [a, b, ...]"),
    ] {
        if let Some(rest) = s.strip_suffix(rust) {
            s = format!("{rest}{words}");
        }
    }
    s
}

/// Overlay `top` on `base`, table by table.
pub fn merge(base: &mut toml::Table, top: &toml::Table) {
    for (k, v) in top {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => merge(b, t),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Parse `key=value` (key may be dotted) into a table; the value is TOML
/// (`3`, `0.5`, `[1, 2]`, `true`, `"text"`), or else taken as a string.
pub fn parse_set(arg: &str) -> Result<toml::Table> {
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| Error::bad(format!("--set {arg:?}: expected key=value")))?;
    let key = key.trim();
    if key.chars().any(char::is_control) {
        return Err(Error::bad(format!(
            "--set {arg:?}: the key has a control character"
        )));
    }
    if key.is_empty() || key.split('.').any(|k| k.is_empty()) {
        return Err(Error::bad(format!("--set {arg:?}: empty key")));
    }
    let value = value.trim();
    if value.contains(['\n', '\r']) {
        return Err(Error::bad(format!(
            "--set {key}: the value must be on one line"
        )));
    }
    let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut table = toml::Table::new();
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = &mut table;
    for p in &parts[..parts.len() - 1] {
        cur = cur
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .expect("just inserted a table");
    }
    cur.insert(parts[parts.len() - 1].to_string(), parsed);
    Ok(table)
}

/// Read a parameter file.
pub fn read_config(path: &std::path::Path) -> Result<toml::Table> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::bad(format!("--config {}: {e}", path.display())))?;
    toml::from_str(&text).map_err(|e: toml::de::Error| {
        let at = e.span().map_or(String::new(), |s| {
            let end = s.start.min(text.len());
            let line = text.as_bytes()[..end]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            format!("line {line}: ")
        });
        Error::bad(format!(
            "--config {}: {at}{}",
            path.display(),
            one_line(e.message())
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::params! {
        /// A nested table.
        pub struct Inner (quick) {
            /// Film width in pixels.
            width: usize = if quick { 96 } else { 576 }, in_range(8, 4096);
        }
    }

    crate::params! {
        /// Test parameters.
        pub struct Outer (quick) {
            /// Independent runs.
            runs: usize = if quick { 4 } else { 64 }, in_range(2, 1000);
            /// Probabilities swept.
            sweep: Vec<f64> = vec![0.0, 0.5], list(1, 9, probability());
            /// The shared set-up.
            setup: Inner = Inner::defaults(quick), table();
        }
        check(p) {
            if p.runs < p.sweep.len() {
                return Err(format!("runs must be >= the sweep's length {}", p.sweep.len()));
            }
            Ok(())
        }
    }

    #[test]
    fn defaults_validate_and_ranges_name_the_full_key() {
        assert!(Outer::defaults(false).validate().is_ok());
        let mut p = Outer::defaults(true);
        p.setup.width = 3;
        let e = p.validate().unwrap_err().to_string();
        assert_eq!(e, "setup.width must be in 8..=4096, got 3");
        p.setup.width = 100;
        p.sweep = vec![2.0];
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("sweep values must be a probability")
        );
        p.sweep = vec![0.1, 0.2, 0.3, 0.4, 0.5];
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("runs must be >=")
        );
    }

    #[test]
    fn commented_toml_explains_and_parses_back() {
        let full = Outer::defaults(false);
        let text = commented_toml(&full, &Outer::defaults(true), "test").unwrap();
        assert!(
            text.contains("# Independent runs.\n# Allowed: 2 ..= 1000. --quick: 4.\nruns = 64"),
            "{text}"
        );
        assert!(text.contains("[setup]\n"), "{text}");
        assert!(text.contains("# Film width in pixels."), "{text}");
        let back: Outer = toml::from_str(&text).unwrap();
        assert_eq!(back, full);
    }

    #[test]
    fn unknown_keys_get_the_nested_hint() {
        let mut o = toml::Table::new();
        o.insert("width".into(), toml::Value::Integer(576));
        let e = check_keys("motion-blur", &Outer::fields(), &o)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unknown parameter width; did you mean setup.width?"),
            "{e}"
        );
        let mut o = toml::Table::new();
        o.insert("setup".into(), toml::Value::Integer(1));
        let e = check_keys("x", &Outer::fields(), &o)
            .unwrap_err()
            .to_string();
        assert!(e.contains("setup is a table"), "{e}");
    }
}
