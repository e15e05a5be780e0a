//! The one-line prompt of `O` (open a file): editing, path completion on Tab, and the note
//! after the text (the choices a completion left, the load in progress, or why it failed).

use std::path::{Path, PathBuf};

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use crate::tui::sanitize::sanitize;

/// Most choices a completion lists.
const CHOICES_SHOWN: usize = 8;

/// What the prompt says after the text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Note {
    /// The names a completion could go on with.
    Choices(Vec<String>),
    /// The file is being loaded.
    Loading,
    /// Why the last try failed (sanitized).
    Error(String),
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    Editing,
    /// Enter: open this path (relative paths are relative to the base directory).
    Open(PathBuf),
    /// Esc: close the prompt.
    Cancel,
}

/// The prompt's text, its cursor and its note.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Prompt {
    text: Vec<char>,
    /// A char index into `text`.
    cursor: usize,
    pub note: Option<Note>,
}

impl Prompt {
    pub fn text(&self) -> String {
        self.text.iter().collect()
    }

    pub fn cursor(&self) -> usize {
        self.cursor
    }

    pub fn is_loading(&self) -> bool {
        self.note == Some(Note::Loading)
    }

    /// Handles a key; `base` is the directory relative paths start from (for completion and
    /// the path to open). Keys do nothing while a load runs, but Esc.
    pub fn key(&mut self, key: KeyEvent, base: &Path) -> Outcome {
        if key.kind == KeyEventKind::Release {
            return Outcome::Editing;
        }
        if self.is_loading() && key.code != KeyCode::Esc {
            return Outcome::Editing;
        }
        if key
            .modifiers
            .intersects(KeyModifiers::CONTROL | KeyModifiers::ALT)
        {
            return Outcome::Editing;
        }
        match key.code {
            KeyCode::Esc => return Outcome::Cancel,
            KeyCode::Enter => {
                let text = self.text();
                if !text.trim().is_empty() {
                    return Outcome::Open(resolve(&text, base));
                }
            }
            KeyCode::Tab => self.complete(base),
            KeyCode::Char(c) => {
                self.text.insert(self.cursor, c);
                self.cursor += 1;
                self.note = None;
            }
            KeyCode::Backspace if self.cursor > 0 => {
                self.cursor -= 1;
                self.text.remove(self.cursor);
                self.note = None;
            }
            KeyCode::Delete if self.cursor < self.text.len() => {
                self.text.remove(self.cursor);
                self.note = None;
            }
            KeyCode::Left => self.cursor = self.cursor.saturating_sub(1),
            KeyCode::Right => self.cursor = (self.cursor + 1).min(self.text.len()),
            KeyCode::Home => self.cursor = 0,
            KeyCode::End => self.cursor = self.text.len(),
            _ => {}
        }
        Outcome::Editing
    }

    /// Tab: completes the last part of the path to the one name it can be, or as far as the
    /// names it can be agree, listing them. Hidden names are offered only after a `.`.
    fn complete(&mut self, base: &Path) {
        let text = self.text();
        let (dir_text, prefix) = match text.rfind('/') {
            Some(i) => (&text[..=i], &text[i + 1..]),
            None => ("", text.as_str()),
        };
        let dir = resolve(if dir_text.is_empty() { "." } else { dir_text }, base);
        let mut names: Vec<String> = match std::fs::read_dir(&dir) {
            Ok(entries) => entries
                .filter_map(Result::ok)
                .filter_map(|e| {
                    let name = e.file_name().into_string().ok()?;
                    let wanted = name.starts_with(prefix)
                        && (prefix.starts_with('.') || !name.starts_with('.'));
                    let is_dir = e.path().is_dir();
                    wanted.then(|| if is_dir { format!("{name}/") } else { name })
                })
                .collect(),
            Err(e) => {
                self.note = Some(Note::Error(sanitize(
                    &format!("{}: {e}", dir.display()),
                    200,
                )));
                return;
            }
        };
        names.sort();
        let common =
            names
                .iter()
                .skip(1)
                .fold(names.first().cloned().unwrap_or_default(), |acc, n| {
                    acc.chars()
                        .zip(n.chars())
                        .take_while(|(a, b)| a == b)
                        .map(|(a, _)| a)
                        .collect()
                });
        let completed = format!("{dir_text}{common}");
        self.note = match names.len() {
            0 => Some(Note::Error(format!(
                "no name starts with “{}”",
                sanitize(prefix, 60)
            ))),
            1 => None,
            _ => Some(Note::Choices(
                names
                    .iter()
                    .take(CHOICES_SHOWN)
                    .map(|n| sanitize(n, 40))
                    .collect(),
            )),
        };
        if completed.chars().count() >= text.chars().count() {
            self.text = completed.chars().collect();
            self.cursor = self.text.len();
        }
    }
}

/// `text` as a path: `~/` is the home directory, a relative path is relative to `base`.
fn resolve(text: &str, base: &Path) -> PathBuf {
    let home = std::env::var_os("HOME").map(PathBuf::from);
    let path = match (text.strip_prefix('~'), home) {
        (Some(""), Some(home)) => home,
        (Some(rest), Some(home)) if rest.starts_with('/') => home.join(&rest[1..]),
        _ => PathBuf::from(text),
    };
    if path.is_absolute() {
        path
    } else {
        base.join(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn typed(p: &mut Prompt, s: &str, base: &Path) {
        for c in s.chars() {
            p.key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE), base);
        }
    }

    fn press(p: &mut Prompt, code: KeyCode, base: &Path) -> Outcome {
        p.key(KeyEvent::new(code, KeyModifiers::NONE), base)
    }

    #[test]
    fn tab_completes_names_and_directories() {
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path();
        std::fs::create_dir(base.join("data")).unwrap();
        for f in [
            "data/trend.toml",
            "data/new.csv",
            "data/new-2.csv",
            "data/.hidden",
        ] {
            std::fs::write(base.join(f), "").unwrap();
        }
        let mut p = Prompt::default();
        typed(&mut p, "da", base);
        press(&mut p, KeyCode::Tab, base);
        assert_eq!(p.text(), "data/");
        press(&mut p, KeyCode::Tab, base);
        assert_eq!(
            p.note,
            Some(Note::Choices(vec![
                "new-2.csv".into(),
                "new.csv".into(),
                "trend.toml".into()
            ]))
        );
        typed(&mut p, "n", base);
        press(&mut p, KeyCode::Tab, base);
        assert_eq!(p.text(), "data/new");
        typed(&mut p, ".", base);
        press(&mut p, KeyCode::Tab, base);
        assert_eq!(p.text(), "data/new.csv");
        assert_eq!(p.note, None);
        assert_eq!(
            press(&mut p, KeyCode::Enter, base),
            Outcome::Open(base.join("data/new.csv"))
        );
        typed(&mut p, "x", base);
        press(&mut p, KeyCode::Tab, base);
        assert!(matches!(p.note, Some(Note::Error(_))), "{:?}", p.note);
    }

    #[test]
    fn editing_keys_move_and_delete() {
        let base = Path::new("/");
        let mut p = Prompt::default();
        typed(&mut p, "abd", base);
        press(&mut p, KeyCode::Left, base);
        typed(&mut p, "c", base);
        assert_eq!((p.text().as_str(), p.cursor()), ("abcd", 3));
        press(&mut p, KeyCode::Home, base);
        press(&mut p, KeyCode::Delete, base);
        press(&mut p, KeyCode::End, base);
        press(&mut p, KeyCode::Backspace, base);
        assert_eq!(p.text(), "bc");
        assert_eq!(
            press(&mut p, KeyCode::Enter, base),
            Outcome::Open(PathBuf::from("/bc"))
        );
        p.note = Some(Note::Loading);
        typed(&mut p, "zz", base);
        assert_eq!(p.text(), "bc", "no edits while loading");
        assert_eq!(press(&mut p, KeyCode::Esc, base), Outcome::Cancel);
        let mut empty = Prompt::default();
        assert_eq!(press(&mut empty, KeyCode::Enter, base), Outcome::Editing);
    }
}
