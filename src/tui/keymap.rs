//! Keys and what they do. [`BINDINGS`] is the one table: the app looks keys up in it and the
//! help lists it, so the help cannot miss a key.

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use crate::render::Mode;

/// What the user asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    RotateLeft,
    RotateRight,
    RotateUp,
    RotateDown,
    ZoomIn,
    ZoomOut,
    SetMode(Mode),
    NextMode,
    SelectNext,
    SelectPrevious,
    ToggleVisible,
    DensityUp,
    DensityDown,
    ToggleOrthographic,
    ToggleSpecular,
    ToggleIcons,
    TogglePrism,
    NextGraphics,
    ResetView,
    SavePng,
    ToggleHelp,
    /// Esc: closes the help, else quits.
    Back,
    Quit,
    Redraw,
}

/// One line of the help: the keys, as shown, and the action they trigger.
#[derive(Debug)]
pub struct Binding {
    pub keys: &'static [KeyCode],
    pub shown: &'static str,
    pub help: &'static str,
    pub action: Action,
}

const fn bind(
    keys: &'static [KeyCode],
    shown: &'static str,
    help: &'static str,
    action: Action,
) -> Binding {
    Binding {
        keys,
        shown,
        help,
        action,
    }
}

use KeyCode::{BackTab, Char, Down, Esc, Left, Right, Tab, Up};

/// Every key binding, in the order the help shows them.
pub const BINDINGS: &[Binding] = &[
    bind(&[Left, Char('h')], "← h", "turn left", Action::RotateLeft),
    bind(
        &[Right, Char('l')],
        "→ l",
        "turn right",
        Action::RotateRight,
    ),
    bind(
        &[Up, Char('k')],
        "↑ k",
        "look from higher",
        Action::RotateUp,
    ),
    bind(
        &[Down, Char('j')],
        "↓ j",
        "look from lower",
        Action::RotateDown,
    ),
    bind(&[Char('+'), Char('=')], "+", "zoom in", Action::ZoomIn),
    bind(&[Char('-'), Char('_')], "-", "zoom out", Action::ZoomOut),
    bind(
        &[Char('1')],
        "1",
        "physical: media add",
        Action::SetMode(Mode::Physical),
    ),
    bind(
        &[Char('2')],
        "2",
        "pattern-first",
        Action::SetMode(Mode::PatternFirst),
    ),
    bind(
        &[Char('3')],
        "3",
        "samples-first",
        Action::SetMode(Mode::SamplesFirst),
    ),
    bind(
        &[Char('4')],
        "4",
        "intersection highlighted",
        Action::SetMode(Mode::Intersection),
    ),
    bind(
        &[Char('5')],
        "5",
        "thickness false colour",
        Action::SetMode(Mode::Thickness),
    ),
    bind(&[Char('m')], "m", "next mode", Action::NextMode),
    bind(&[Tab], "Tab", "select the next solid", Action::SelectNext),
    bind(
        &[BackTab],
        "S-Tab",
        "select the previous solid",
        Action::SelectPrevious,
    ),
    bind(
        &[Char(' ')],
        "space",
        "show/hide the selection",
        Action::ToggleVisible,
    ),
    bind(&[Char(']')], "]", "denser (selection)", Action::DensityUp),
    bind(
        &[Char('[')],
        "[",
        "thinner (selection)",
        Action::DensityDown,
    ),
    bind(
        &[Char('o')],
        "o",
        "orthographic/perspective",
        Action::ToggleOrthographic,
    ),
    bind(
        &[Char('e')],
        "e",
        "specular highlights",
        Action::ToggleSpecular,
    ),
    bind(&[Char('i')], "i", "sample icons", Action::ToggleIcons),
    bind(
        &[Char('p')],
        "p",
        "prism edges and labels",
        Action::TogglePrism,
    ),
    bind(&[Char('g')], "g", "next graphics", Action::NextGraphics),
    bind(&[Char('r')], "r", "reset the view", Action::ResetView),
    bind(
        &[Char('s')],
        "s",
        "save a PNG (--png-size)",
        Action::SavePng,
    ),
    bind(&[Char('?')], "?", "this help", Action::ToggleHelp),
    bind(&[Esc], "Esc", "close the help, or quit", Action::Back),
    bind(&[Char('q')], "q", "quit", Action::Quit),
];

/// Mouse gestures, for the help.
pub const MOUSE_HELP: &[(&str, &str)] = &[
    ("drag", "orbit"),
    ("wheel", "zoom"),
    ("click", "name the sample under it"),
];

/// The action for a key press, if any. Releases are ignored (terminals with the kitty keyboard
/// protocol report them); Ctrl-C quits and Ctrl-L redraws; other Ctrl or Alt chords do
/// nothing.
pub fn action_for(key: KeyEvent) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    match key.code {
        Char('c') if ctrl => return Some(Action::Quit),
        Char('l') if ctrl => return Some(Action::Redraw),
        _ if ctrl || key.modifiers.contains(KeyModifiers::ALT) => return None,
        _ => {}
    }
    BINDINGS
        .iter()
        .find(|b| b.keys.contains(&key.code))
        .map(|b| b.action)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn press(code: KeyCode, modifiers: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, modifiers)
    }

    #[test]
    fn keys_map_to_actions() {
        let none = KeyModifiers::NONE;
        assert_eq!(
            action_for(press(Char('l'), none)),
            Some(Action::RotateRight)
        );
        assert_eq!(
            action_for(press(Char('4'), none)),
            Some(Action::SetMode(Mode::Intersection))
        );
        assert_eq!(
            action_for(press(Char('?'), KeyModifiers::SHIFT)),
            Some(Action::ToggleHelp)
        );
        assert_eq!(
            action_for(press(Char('c'), KeyModifiers::CONTROL)),
            Some(Action::Quit)
        );
        assert_eq!(action_for(press(Char('q'), KeyModifiers::ALT)), None);
        assert_eq!(action_for(press(Char('x'), none)), None);
        let mut release = press(Char('q'), none);
        release.kind = KeyEventKind::Release;
        assert_eq!(action_for(release), None);
    }

    #[test]
    fn no_key_is_bound_twice() {
        let mut seen = std::collections::HashSet::new();
        for b in BINDINGS {
            for k in b.keys {
                assert!(seen.insert(*k), "{k:?} bound twice");
            }
        }
    }
}
