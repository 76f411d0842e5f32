//! The deck's variables: `set NAME NUMBER` gives a name a value, and
//! `$NAME` (or `-$NAME`) stands for that number on any card after it.

use std::collections::HashMap;

use crate::suggest::nearest;

/// The variables set so far, in reading order.
#[derive(Debug, Default)]
pub(crate) struct Vars {
    values: HashMap<String, f64>,
    /// The names in the order they were first set (for suggestions).
    names: Vec<String>,
}

impl Vars {
    /// Sets (or sets again) `name` to `value`.
    pub(crate) fn set(&mut self, name: &str, value: f64) {
        if self.values.insert(name.to_string(), value).is_none() {
            self.names.push(name.to_string());
        }
    }

    /// The value of `name`, if a `set` card has given it one.
    pub(crate) fn get(&self, name: &str) -> Option<f64> {
        self.values.get(name).copied()
    }

    /// The variable set so far whose name is nearest `name`.
    pub(crate) fn nearest(&self, name: &str) -> Option<&str> {
        nearest(name, self.names.iter().map(String::as_str)).map(|(n, _)| n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_get_and_suggest() {
        let mut v = Vars::default();
        v.set("speed", 2.0);
        v.set("knee", 30.0);
        v.set("speed", 3.0);
        assert_eq!(v.get("speed"), Some(3.0));
        assert_eq!(v.get("Speed"), None);
        assert_eq!(v.nearest("sped"), Some("speed"));
        assert_eq!(v.names, ["speed", "knee"]);
    }
}
