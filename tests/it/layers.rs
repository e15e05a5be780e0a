//! The layers of README's map of the code: every `crate::` path in `src/` names its own
//! top-level module or one in a layer below it, so data flows one way and no stage knows the
//! stages after it. `src/lib.rs` states the same layers.

use std::fs;
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The layers of the first ```text block after "Layers, from the top" in `file`, lowest first;
/// each line names its layer's modules (`a | b`) before two spaces and a description.
fn stated_layers(file: &str) -> Vec<Vec<String>> {
    let text = fs::read_to_string(Path::new(ROOT).join(file)).unwrap();
    let after = text
        .split_once("Layers, from the top")
        .unwrap_or_else(|| panic!("{file} states no layers"))
        .1;
    let block = after.split_once("```text\n").expect("a text block").1;
    let block = block.split_once("```").expect("the block's end").0;
    let mut layers: Vec<Vec<String>> = block
        .lines()
        .map(|l| l.trim_start_matches("//!").trim())
        .filter(|l| !l.is_empty())
        .map(|l| {
            let names = l.split_once("  ").map_or(l, |(names, _)| names);
            names.split('|').map(|n| n.trim().to_string()).collect()
        })
        .collect();
    layers.reverse();
    layers
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of a file under `src/`: `render/resolve/sweep/image.rs` is
/// `[render, resolve, sweep, image]`, `render/mod.rs` is `[render]`.
fn module_path(relative: &Path) -> Vec<String> {
    let mut parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The top-level modules that the `crate::` paths of one line of code name: `crate::a::b` and
/// each first segment of `crate::{a::b, c}`.
fn crate_targets(code: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut targets = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let before = code[..i].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
            continue;
        }
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 0;
            let mut start = true;
            for (j, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && !c.is_whitespace() => {
                        targets.push(ident(&group[j..]));
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            targets.push(ident(rest));
        }
    }
    targets.retain(|t| !t.is_empty() && t != "self");
    targets
}

#[test]
fn readme_and_lib_rs_state_the_same_layers() {
    assert_eq!(stated_layers("README.md"), stated_layers("src/lib.rs"));
}

#[test]
fn every_crate_path_points_down_the_layers() {
    let layers = stated_layers("README.md");
    let layer_of = |m: &str| layers.iter().position(|l| l.iter().any(|n| n == m));
    let src = Path::new(ROOT).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut wrong = Vec::new();
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap();
        let path = module_path(relative);
        if matches!(path[0].as_str(), "lib" | "main") {
            continue;
        }
        let own = &path[0];
        let Some(own_layer) = layer_of(own) else {
            wrong.push(format!(
                "src/{}: `{own}` is in no layer",
                relative.display()
            ));
            continue;
        };
        // Inline modules (`mod tests {`) make `super::` one level shorter.
        let mut depth = path.len();
        let text = fs::read_to_string(file).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let at = format!("src/{}:{}", relative.display(), n + 1);
            let trimmed = code.trim_start();
            if trimmed.starts_with("mod ") || trimmed.starts_with("pub mod ") {
                depth += code.contains('{') as usize;
            }
            for target in crate_targets(code) {
                match layer_of(&target) {
                    _ if target == *own => {}
                    Some(l) if l < own_layer => {}
                    Some(l) if l == own_layer => {
                        wrong.push(format!("{at}: `{own}` uses `{target}`, beside it"))
                    }
                    Some(_) => wrong.push(format!("{at}: `{own}` uses `{target}`, above it")),
                    None => wrong.push(format!("{at}: `{target}` is in no layer")),
                }
            }
            let supers = code
                .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map(|word| word.matches("super::").count())
                .max()
                .unwrap_or(0);
            if supers >= depth {
                wrong.push(format!(
                    "{at}: `super::` climbs out of `{own}`; write `crate::`"
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layers of README's map:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_path_reader_sees_grouped_and_plain_paths() {
    assert_eq!(crate_targets("use crate::render::{lod, Mode};"), ["render"]);
    assert_eq!(
        crate_targets("use crate::{io::png, solid::{Aabb, levels::MAX}};"),
        ["io", "solid"]
    );
    assert_eq!(
        crate_targets("let x = crate::scene::load(&s); pub(crate) fn f()"),
        ["scene"]
    );
    assert!(crate_targets("$crate::x; foo_crate::y").is_empty());
}
