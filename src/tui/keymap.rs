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
    /// Frames the visible data from where the view looks.
    Fit,
    /// Back to the start: view, visibility and densities.
    Reset,
    /// Steps through the classic views (base, the three faces) and back to the orbit.
    NextView,
    ToggleTable,
    ToggleDiagrams,
    ToggleSkipped,
    SortPrevious,
    SortNext,
    ToggleOutsideOnly,
    OpenFile,
    SavePng,
    SaveCsv,
    SaveCamera,
    ToggleHelp,
    /// Esc: closes the prompt, the help or a panel, else quits.
    Back,
    Quit,
    Redraw,
    // What the keys of [`PANEL_BINDINGS`] do in a panel that has the focus.
    RowUp,
    RowDown,
    PageUp,
    PageDown,
    FirstRow,
    LastRow,
    /// Gives the keys back to the view (the panel stays open).
    LeavePanel,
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

use KeyCode::{BackTab, Char, Down, End, Esc, Home, Left, PageDown, PageUp, Right, Tab, Up};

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
        "physical (add)",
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
        "intersection",
        Action::SetMode(Mode::Intersection),
    ),
    bind(
        &[Char('5')],
        "5",
        "thickness colours",
        Action::SetMode(Mode::Thickness),
    ),
    bind(&[Char('m')], "m", "next mode", Action::NextMode),
    bind(&[Tab], "Tab", "next solid", Action::SelectNext),
    bind(
        &[BackTab],
        "S-Tab",
        "previous solid",
        Action::SelectPrevious,
    ),
    bind(
        &[Char(' ')],
        "space",
        "show/hide selected",
        Action::ToggleVisible,
    ),
    bind(&[Char(']')], "]", "denser (selected)", Action::DensityUp),
    bind(&[Char('[')], "[", "thinner (selected)", Action::DensityDown),
    bind(
        &[Char('o')],
        "o",
        "ortho/perspective",
        Action::ToggleOrthographic,
    ),
    bind(&[Char('e')], "e", "highlights", Action::ToggleSpecular),
    bind(&[Char('i')], "i", "sample icons", Action::ToggleIcons),
    bind(&[Char('p')], "p", "prism and labels", Action::TogglePrism),
    bind(&[Char('g')], "g", "next graphics", Action::NextGraphics),
    bind(&[Char('f')], "f", "fit the data", Action::Fit),
    bind(&[Char('r')], "r", "reset view, solids", Action::Reset),
    bind(&[Char('v')], "v", "classic views", Action::NextView),
    bind(&[Char('t')], "t", "sample table", Action::ToggleTable),
    bind(&[Char('<')], "<", "sort: column ←", Action::SortPrevious),
    bind(&[Char('>')], ">", "sort: column →", Action::SortNext),
    bind(&[Char('x')], "x", "outside only", Action::ToggleOutsideOnly),
    bind(&[Char('d')], "d", "Cr#, Fe3# × Mg#", Action::ToggleDiagrams),
    bind(&[Char('!')], "!", "skipped rows", Action::ToggleSkipped),
    bind(&[Char('O')], "O", "open a file", Action::OpenFile),
    bind(&[Char('s')], "s", "save a PNG", Action::SavePng),
    bind(&[Char('c')], "c", "save the CSV", Action::SaveCsv),
    bind(&[Char('C')], "C", "save the camera", Action::SaveCamera),
    bind(&[Char('?')], "?", "this help", Action::ToggleHelp),
    bind(&[Esc], "Esc", "close, or quit", Action::Back),
    bind(&[Char('q')], "q", "quit", Action::Quit),
];

/// The keys a panel takes while it has the focus (`t` or `!` gave it); every other key acts
/// as in the view.
pub const PANEL_BINDINGS: &[Binding] = &[
    bind(&[Up], "↑", "panel: row up", Action::RowUp),
    bind(&[Down], "↓", "panel: row down", Action::RowDown),
    bind(&[PageUp], "PgUp", "panel: page up", Action::PageUp),
    bind(&[PageDown], "PgDn", "panel: page down", Action::PageDown),
    bind(&[Home], "Home", "panel: first row", Action::FirstRow),
    bind(&[End], "End", "panel: last row", Action::LastRow),
    bind(&[Tab], "Tab", "panel: to the view", Action::LeavePanel),
];

/// Mouse gestures, for the help.
pub const MOUSE_HELP: &[(&str, &str)] = &[
    ("drag", "orbit"),
    ("wheel", "zoom"),
    ("click", "select a sample"),
];

/// The action for a key press in a panel that has the focus: [`PANEL_BINDINGS`], else as in
/// the view ([`action_for`]).
pub fn panel_action_for(key: KeyEvent) -> Option<Action> {
    let plain = !key
        .modifiers
        .intersects(KeyModifiers::CONTROL | KeyModifiers::ALT);
    if key.kind != KeyEventKind::Release && plain {
        if let Some(b) = PANEL_BINDINGS.iter().find(|b| b.keys.contains(&key.code)) {
            return Some(b.action);
        }
    }
    action_for(key)
}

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
        assert_eq!(action_for(press(Char('z'), none)), None);
        assert_eq!(
            action_for(press(Char('C'), KeyModifiers::SHIFT)),
            Some(Action::SaveCamera)
        );
        assert_eq!(action_for(press(Char('c'), none)), Some(Action::SaveCsv));
        let mut release = press(Char('q'), none);
        release.kind = KeyEventKind::Release;
        assert_eq!(action_for(release), None);
    }

    #[test]
    fn no_key_is_bound_twice() {
        for table in [BINDINGS, PANEL_BINDINGS] {
            let mut seen = std::collections::HashSet::new();
            for b in table {
                for k in b.keys {
                    assert!(seen.insert(*k), "{k:?} bound twice");
                }
            }
        }
    }

    #[test]
    fn a_panel_takes_the_arrows_and_tab_and_leaves_the_rest() {
        let none = KeyModifiers::NONE;
        assert_eq!(panel_action_for(press(Down, none)), Some(Action::RowDown));
        assert_eq!(panel_action_for(press(Tab, none)), Some(Action::LeavePanel));
        assert_eq!(panel_action_for(press(PageUp, none)), Some(Action::PageUp));
        assert_eq!(
            panel_action_for(press(Left, none)),
            Some(Action::RotateLeft)
        );
        assert_eq!(
            panel_action_for(press(Char('j'), none)),
            Some(Action::RotateDown)
        );
        assert_eq!(panel_action_for(press(Esc, none)), Some(Action::Back));
        assert_eq!(action_for(press(Down, none)), Some(Action::RotateDown));
        assert_eq!(action_for(press(PageUp, none)), None);
    }
}
