//! The names of a mutation's kinds: a fixed-size list of `&'static str`.
//!
//! A kind is one way a mutation proposes (slide 26's "uniform" and "walk"),
//! indexed as in [`Proposal::kind`](crate::engine::Proposal::kind); the engine
//! counts acceptance per kind in [`MAX_KINDS`] counters. Names are static:
//! a name says which rule proposed, and the rule's parameters live with the
//! experiment's parameters, where they are written once. The list holds no
//! more than the counters do, so a mutation cannot declare a kind the engine
//! has no room to count.

use std::fmt;

/// Largest number of mutation kinds whose acceptance is counted separately.
pub const MAX_KINDS: usize = 8;
const _: () = assert!(
    MAX_KINDS.is_power_of_two(),
    "run_loop masks kinds with MAX_KINDS - 1"
);

/// A mutation's kind names, at most [`MAX_KINDS`] of them; `Copy`, no
/// allocation, so composing mutations composes their names for free.
///
/// # Example
/// ```
/// use metro::kinds::Kinds;
/// const SLIDE_26: Kinds = Kinds::new(&["uniform", "walk"]);
/// assert_eq!(SLIDE_26.len(), 2);
/// assert_eq!(SLIDE_26.get(1), Some("walk"));
/// let three = SLIDE_26.then(Kinds::one("ramp")).unwrap();
/// assert_eq!(three.as_slice(), ["uniform", "walk", "ramp"]);
/// ```
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Kinds {
    names: [&'static str; MAX_KINDS],
    len: usize,
}

/// Two lists that together name more kinds than the engine counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TooManyKinds(pub usize);

impl fmt::Display for TooManyKinds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} mutation kinds, more than the engine's {MAX_KINDS} counters",
            self.0
        )
    }
}

impl std::error::Error for TooManyKinds {}

impl Kinds {
    /// The names, in kind order. More than [`MAX_KINDS`] is a defect of the
    /// mutation's type: a compile error where `names` is a constant, a
    /// panic otherwise.
    pub const fn new(names: &[&'static str]) -> Kinds {
        assert!(
            names.len() <= MAX_KINDS,
            "more mutation kinds than the engine's MAX_KINDS counters"
        );
        let mut out = [""; MAX_KINDS];
        let mut i = 0;
        while i < names.len() {
            out[i] = names[i];
            i += 1;
        }
        Kinds {
            names: out,
            len: names.len(),
        }
    }

    /// A mutation of one kind.
    pub const fn one(name: &'static str) -> Kinds {
        Kinds::new(&[name])
    }

    /// These kinds, then `other`'s, numbered after them: the kinds of a
    /// mixture whose first components are these.
    pub fn then(self, other: Kinds) -> Result<Kinds, TooManyKinds> {
        let len = self.len + other.len;
        if len > MAX_KINDS {
            return Err(TooManyKinds(len));
        }
        let mut names = self.names;
        names[self.len..len].copy_from_slice(other.as_slice());
        Ok(Kinds { names, len })
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The name of kind `k`, if there is one.
    pub fn get(&self, k: usize) -> Option<&'static str> {
        self.as_slice().get(k).copied()
    }

    pub fn as_slice(&self) -> &[&'static str] {
        &self.names[..self.len]
    }

    pub fn iter(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.as_slice().iter().copied()
    }

    /// Owned copies, for a record that is written to and read from JSON.
    pub fn to_strings(&self) -> Vec<String> {
        self.iter().map(String::from).collect()
    }
}

impl fmt::Debug for Kinds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

/// The names joined by "+", as a mixture reads: "uniform+walk".
impl fmt::Display for Kinds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.as_slice().join("+"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn then_numbers_the_second_after_the_first_and_refuses_overflow() {
        let two = Kinds::new(&["uniform", "walk"]);
        let four = two.then(two).unwrap();
        assert_eq!(four.as_slice(), ["uniform", "walk", "uniform", "walk"]);
        assert_eq!(four.get(4), None);
        let eight = four.then(four).unwrap();
        assert_eq!(eight.len(), MAX_KINDS);
        assert_eq!(eight.then(Kinds::one("x")), Err(TooManyKinds(9)));
        assert_eq!(format!("{two}"), "uniform+walk");
        assert_eq!(format!("{two:?}"), r#"["uniform", "walk"]"#);
    }

    #[test]
    #[should_panic(expected = "MAX_KINDS")]
    fn new_refuses_more_than_the_counters() {
        let names = ["k"; MAX_KINDS + 1];
        let _ = Kinds::new(&names);
    }

    #[test]
    fn unused_slots_do_not_make_two_lists_differ() {
        let a = Kinds::new(&["a", "b"]);
        let b = Kinds::new(&["a", "b", "c"]);
        let c = Kinds::one("a").then(Kinds::one("b")).unwrap();
        assert_eq!(a, c);
        assert_ne!(a, b);
    }
}
