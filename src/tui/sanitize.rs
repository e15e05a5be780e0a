//! Text from data files (solid names, sample labels) made safe to show in a terminal: the
//! crate's one sanitizer, [`crate::text`].

pub use crate::text::sanitize;
