//! Where things go on the screen, and which of the panels (the sample table, the diagrams,
//! the skipped rows) are open and which has the keys.
//!
//! **Focus.** The keys go to the view unless a panel has the focus. `t` and `!` open their
//! panel with the focus, give it the focus when it is open without it, and close it when it
//! has it; `d` opens and closes the diagrams, which take no keys of their own (they follow the
//! table's selection). A panel with the focus takes ↑ ↓ PgUp PgDn Home End and Tab (which
//! gives the keys back to the view and leaves the panel open); every other key acts as in the
//! view. Esc closes the panel with the focus, else the one opened last, and quits only when
//! nothing is open.

use ratatui::layout::{Constraint, Layout, Rect};

/// A panel beside or below the view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Panel {
    /// The selected set's samples (`t`).
    Table,
    /// Cr# and Fe3# against Mg# (`d`).
    Diagrams,
    /// The rows the sample files skipped (`!`).
    Skipped,
}

impl Panel {
    /// In the order they are laid out.
    const ALL: [Panel; 3] = [Panel::Table, Panel::Diagrams, Panel::Skipped];

    /// Whether it takes keys when open.
    fn takes_focus(self) -> bool {
        self != Panel::Diagrams
    }

    /// Its share of the panels' room.
    fn weight(self) -> u16 {
        match self {
            Panel::Table => 5,
            Panel::Diagrams => 4,
            Panel::Skipped => 3,
        }
    }
}

/// Which panels are open, in the order they were opened, and which has the focus.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Panels {
    open: Vec<Panel>,
    focus: Option<Panel>,
}

impl Panels {
    pub fn is_open(&self, p: Panel) -> bool {
        self.open.contains(&p)
    }

    pub fn any_open(&self) -> bool {
        !self.open.is_empty()
    }

    /// The panel that has the keys, if one does.
    pub fn focus(&self) -> Option<Panel> {
        self.focus
    }

    /// `t`, `d`, `!`: opens `p` (with the focus, if it takes keys), gives an open `p` the focus
    /// it lacks, or closes it.
    pub fn toggle(&mut self, p: Panel) {
        if !self.is_open(p) {
            self.open.push(p);
            if p.takes_focus() {
                self.focus = Some(p);
            }
        } else if p.takes_focus() && self.focus != Some(p) {
            self.focus = Some(p);
        } else {
            self.close(p);
        }
    }

    /// Opens `p` if it is closed, giving it the focus.
    pub fn show(&mut self, p: Panel) {
        if !self.is_open(p) {
            self.toggle(p);
        }
    }

    pub fn close(&mut self, p: Panel) {
        self.open.retain(|&q| q != p);
        if self.focus == Some(p) {
            self.focus = None;
        }
    }

    /// Tab in a panel: the keys go back to the view.
    pub fn leave(&mut self) {
        self.focus = None;
    }

    /// Esc: closes the panel with the focus, else the one opened last; `false` when none was
    /// open.
    pub fn back(&mut self) -> bool {
        match self.focus.or_else(|| self.open.last().copied()) {
            Some(p) => {
                self.close(p);
                true
            }
            None => false,
        }
    }
}

/// Where things go on a screen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Screen {
    /// `None` on a screen below [`Screen::MIN`].
    pub view: Option<Rect>,
    pub status: Option<Rect>,
    /// The open panels' areas, in layout order.
    pub panels: Vec<(Panel, Rect)>,
    /// Panels are open but the screen has no room for them beside the view.
    pub panels_hidden: bool,
}

impl Screen {
    /// The smallest screen (columns, rows) that gets a view and a status line.
    pub const MIN: (u16, u16) = (20, 4);
    /// From this width on, panels go beside the view; below it, under the view.
    pub const SIDE_FROM: u16 = 100;
    /// The smallest panel area below the view (rows), and the view's least height above it.
    const BELOW_MIN: (u16, u16) = (6, 3);

    /// The layout for `area` with the open `panels`: the view fills what the panels leave
    /// above the one-line status bar. Beside the view they take two fifths of the width
    /// (40 to 72 columns); below it, half the height (at least [`Self::BELOW_MIN`]).
    pub fn of(area: Rect, panels: &Panels) -> Screen {
        let none = Screen {
            view: None,
            status: None,
            panels: Vec::new(),
            panels_hidden: false,
        };
        if area.width < Self::MIN.0 || area.height < Self::MIN.1 {
            return none;
        }
        let status = Rect {
            y: area.bottom() - 1,
            height: 1,
            ..area
        };
        let mut main = Rect {
            height: area.height - 1,
            ..area
        };
        let open: Vec<Panel> = Panel::ALL
            .into_iter()
            .filter(|&p| panels.is_open(p))
            .collect();
        let mut placed = Vec::new();
        let mut hidden = false;
        if !open.is_empty() {
            let weights = open.iter().map(|p| Constraint::Fill(p.weight()));
            let (min_rows, min_view) = Self::BELOW_MIN;
            if area.width >= Self::SIDE_FROM {
                let side = (area.width * 2 / 5).clamp(40, 72);
                let column = Rect {
                    x: main.right() - side,
                    width: side,
                    ..main
                };
                main.width -= side;
                let areas = Layout::vertical(weights).split(column);
                placed.extend(open.iter().copied().zip(areas.iter().copied()));
            } else if main.height >= min_rows + min_view {
                let rows = (main.height / 2).max(min_rows);
                let band = Rect {
                    y: main.bottom() - rows,
                    height: rows,
                    ..main
                };
                main.height -= rows;
                let areas = Layout::horizontal(weights).split(band);
                placed.extend(open.iter().copied().zip(areas.iter().copied()));
            } else {
                hidden = true;
            }
        }
        Screen {
            view: Some(main),
            status: Some(status),
            panels: placed,
            panels_hidden: hidden,
        }
    }

    /// The area of panel `p`, if it is laid out.
    pub fn panel(&self, p: Panel) -> Option<Rect> {
        self.panels.iter().find(|(q, _)| *q == p).map(|&(_, r)| r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn focus_follows_the_keys_of_the_issue() {
        let mut p = Panels::default();
        p.toggle(Panel::Table);
        assert_eq!(p.focus(), Some(Panel::Table));
        p.toggle(Panel::Diagrams);
        assert_eq!(p.focus(), Some(Panel::Table), "the diagrams take no keys");
        p.leave();
        assert_eq!(p.focus(), None);
        assert!(p.is_open(Panel::Table));
        p.toggle(Panel::Table);
        assert_eq!(p.focus(), Some(Panel::Table), "t again: the focus back");
        p.toggle(Panel::Table);
        assert!(!p.is_open(Panel::Table), "and once more: closed");
        p.toggle(Panel::Skipped);
        p.toggle(Panel::Table);
        // Esc: the focused one first, then the last opened.
        assert!(p.back());
        assert!(!p.is_open(Panel::Table) && p.is_open(Panel::Skipped));
        assert!(p.back());
        assert!(!p.is_open(Panel::Skipped) && p.is_open(Panel::Diagrams));
        assert!(p.back());
        assert!(!p.back(), "nothing open: Esc would quit");
    }

    #[test]
    fn panels_go_beside_a_wide_view_and_below_a_narrow_one() {
        let mut p = Panels::default();
        let plain = Screen::of(Rect::new(0, 0, 120, 40), &p);
        assert_eq!(plain.view, Some(Rect::new(0, 0, 120, 39)));
        p.toggle(Panel::Table);
        p.toggle(Panel::Diagrams);
        let wide = Screen::of(Rect::new(0, 0, 120, 40), &p);
        assert_eq!(wide.view, Some(Rect::new(0, 0, 72, 39)));
        let (t, d) = (
            wide.panel(Panel::Table).unwrap(),
            wide.panel(Panel::Diagrams).unwrap(),
        );
        assert_eq!((t.x, t.width, d.x), (72, 48, 72));
        assert_eq!(t.height + d.height, 39);
        let narrow = Screen::of(Rect::new(0, 0, 80, 24), &p);
        let view = narrow.view.unwrap();
        assert_eq!((view.width, view.height), (80, 12));
        let t = narrow.panel(Panel::Table).unwrap();
        assert_eq!((t.y, t.height), (12, 11));
        // No room below: the view keeps the screen and says so.
        let short = Screen::of(Rect::new(0, 0, 60, 8), &p);
        assert!(short.panels_hidden && short.panels.is_empty());
        assert_eq!(short.view, Some(Rect::new(0, 0, 60, 7)));
        let tiny = Screen::of(Rect::new(0, 0, 19, 30), &p);
        assert_eq!(tiny.view, None);
    }
}
