//! JSON helpers for the tests of machine-readable output.

/// The keys of a JSON object, sorted (panics if `value` is not an object).
pub fn sorted_keys(value: &serde_json::Value) -> Vec<&str> {
    let mut keys: Vec<&str> = value
        .as_object()
        .expect("a JSON object")
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    keys
}
