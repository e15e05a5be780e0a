//! Spinel compositions: from oxide weight percent (or ratios) to the three ratios and to prism
//! coordinates (DESIGN.md §2), and the sample CSV reader every command uses.
//!
//! Pipeline: [`records`] splits CSV into records with their physical lines, [`columns`]
//! decides once per file what each header means, [`rows`] turns a record into a composition
//! (cells read by [`cells`], the Droop (1987) recalculation of [`formula`], [`prism`]
//! coordinates), [`reader::SampleReader`] streams a file, [`table`] collects a whole file
//! ([`read_samples`]), and [`output`] writes compositions as `recalc` CSV lines.
//!
//! # Sample files (README text)
//!
//! A sample file is CSV: comma, semicolon or tab separated (the most frequent of the three in
//! the header line), UTF-8 with or without a byte-order mark, LF or CRLF line ends, fields
//! quoted with `"` where needed (quoted fields may contain delimiters, doubled quotes and line
//! breaks). The first line is the header. Blank lines are not rows: they are passed over without
//! a message, as pandas and R read them (a row of empty fields, `,,`, is a bad row).
//!
//! ## Accepted columns
//!
//! Column names are matched ignoring case, spaces, the separators `_ - . ( ) [ ]`, sub- and
//! superscript digits (`Al₂O₃` = `Al2O3`), and unit or phase suffixes: `_pct`, `_wt`, `wt%`,
//! `wt.%`, `(wt%)`, `percent`, `mass%`, `%`, `_Sp`, `_spinel`. So `MgO`, `mgo`, `MgO_pct`, `MgO (wt%)` and `MgO_Sp`
//! are all MgO.
//!
//! Oxides, in weight percent:
//!
//! | column | counts as |
//! |---|---|
//! | `SiO2` `TiO2` `Al2O3` `Cr2O3` `MnO` `MgO` `NiO` `ZnO` `CoO` `CaO` | their cation in the formula |
//! | `V2O3`, `V2O5` | V (as V³⁺ in the formula); both may be given and add up |
//! | `FeOT` `FeOt` `FeO*` `FeOtot` `FeOtotal` `TFeO` `ΣFeO` | total iron as FeO |
//! | `Fe2O3T` `Fe2O3*` `Fe2O3tot` `Fe2O3total` `TFe2O3` `ΣFe2O3` | total iron as Fe₂O₃ |
//! | `FeO` | total iron as FeO, unless `Fe2O3` is also given |
//! | `FeO` and `Fe2O3` together | measured Fe²⁺ and Fe³⁺, used as they are |
//! | `Fe2O3` alone | total iron as Fe₂O₃ |
//!
//! Exactly one iron source is used: a measured FeO + Fe₂O₃ pair if both are there, otherwise the
//! first present of FeOT (and its aliases), Fe2O3T, FeO, Fe2O3. Fe³⁺ and Fe²⁺ are recalculated
//! from total iron with Droop (1987) on 4 oxygens and 3 cations; Fe³⁺ = 2(4 − O) is clamped to
//! [0, Fe_total] and the unclamped value is kept (`fe3_unclamped`).
//! [`ReadOptions::recalculate_fe3`] recalculates even a measured pair.
//!
//! A blank cell is 0 (below detection), and so are the markers `bdl`, `b.d.l.`, `bd`, `b.d.`,
//! `bld`, `n.d.`, `nd`, `NA`, `n.a.`, `LOD`, `-`, `--`, `–`, `—` and any `<…` such as `<0.02`.
//! A decimal comma is read when a cell has one comma and no point (`0,25`).
//!
//! Instead of oxides a file may give the ratios directly: `Cr#` (`Crno`, `cr_num`,
//! `Cr_number`) = Cr/(Cr+Al), `Fe3#` (`Fe3+#`, `Fe3no`, `Fe3+no`, `fe3_num`, `Fe3_number`) =
//! Fe³⁺/(Fe³⁺+Cr+Al), and `Fe2#` (`Fe2+#`, `Fe2no`, `Fe2+no`, `fe2_num`, `Fe2_number`) =
//! Fe²⁺/(Fe²⁺+Mg) or, when there is no Fe2# column, `Mg#` (`Mgno`, `mg_num`, `Mg_number`) =
//! 1 − Fe2#. A ratio column whose largest value exceeds 1.5 is read as percent, otherwise as
//! fractions. A blank Cr# is accepted only where Fe3# is 1 (Cr + Al = 0). So the output of
//! `prismview recalc` can itself be read as a sample file.
//!
//! The oxides are used when the header has MgO or an iron oxide, and Al₂O₃, Cr₂O₃ or an iron
//! oxide; otherwise the ratios are used when Cr#, Fe3# and Mg# or Fe2# are all there; otherwise
//! the file is an error that lists the columns it found and the names accepted. Two columns
//! with the same meaning (say `MgO` and `MgO_pct`) are an error too.
//!
//! Every other column is a *text column*, passed through unchanged to the output (sample name,
//! reference, location, site…). That includes numeric columns the recalculation does not use:
//! `Total`, oxides outside the spinel formula (`Na2O`, `K2O`), the authors' own `*_apfu`,
//! `Mgno` or `Fe3no` when the oxides are used, and iron columns not chosen as the iron source.
//! They are kept so that the output keeps everything the input said. Text is stripped of
//! control characters (C0, DEL and C1, so escape sequences cannot reach a terminal) and of
//! Unicode bidirectional controls; tabs and line breaks inside a field become spaces; invalid
//! UTF-8 becomes U+FFFD.
//!
//! ## Bad rows
//!
//! A row is skipped, and named as `FILE:LINE:FIELD: reason`, when an oxide or ratio cell is not
//! a number, is negative or not finite (`NaN`, `inf`), a ratio is outside [0, 1], the row has
//! fewer fields than the header (or extra non-empty ones), its fields are all empty, its last
//! field opens a quote the file never closes (the header doing so is an error), or its Cr+Al+Fe³⁺ or
//! Mg+Fe²⁺ is 0 so the ratios are undefined. LINE is the physical line where the row starts
//! (the header is line 1; a quoted field spanning lines counts all its lines); FIELD is the
//! 1-based field number. With [`ReadOptions::strict`] the first bad row is an error.
//!
//! ## `prismview recalc FILE.csv [--out FILE.csv] [--strict]`
//!
//! Writes comma-separated output to `--out` (replacing an existing file, written whole or not
//! at all) or to standard output, one row per good input row, with these columns:
//!
//! | column | meaning |
//! |---|---|
//! | `line` | the row's 1-based line number in the input (header = line 1) |
//! | the input's text columns | as in the input, sanitized; a name that equals an output column's, ignoring case (`Cr_apfu`, `x`), or that names an oxide or ratio (`Fe3no`, `Mgno`, an iron column not used), gets `input_` in front, so the output read back as a sample file uses only the ratios written here |
//! | `si_apfu ti_apfu al_apfu cr_apfu v_apfu fe3_apfu fe2_apfu mn_apfu mg_apfu ni_apfu zn_apfu co_apfu ca_apfu` | cations per formula unit (3 cations, 4 oxygens); empty for a ratio file |
//! | `fe3_unclamped` | Fe³⁺ apfu from the charge balance before clamping; empty where Fe³⁺ was measured or for a ratio file |
//! | `cr_num fe3_num fe2_num mg_num` | Cr/(Cr+Al), Fe³⁺/(Fe³⁺+Cr+Al), Fe²⁺/(Fe²⁺+Mg), Mg/(Mg+Fe²⁺), fractions; `cr_num` empty where Cr+Al = 0 |
//! | `x y z` | prism coordinates: Al (0,0), Cr (1,0), Fe³⁺ (½, √3⁄2) in the base, z = Fe2# |
//!
//! Numbers are written as the shortest decimal that reads back to the same double (the digits
//! ryu or zmij give), which may use an exponent (`1e-7`). Fields are quoted only when they hold
//! a comma or a quote. Skipped rows are listed on standard error, then a summary line
//! (`FILE: N rows recalculated, M skipped`); `--strict` stops at the first bad row with exit
//! code 1. `--out` naming the input file, or a directory, is bad usage (exit 2); a missing or
//! unreadable input is exit 1 with a message naming it.

pub mod cells;
pub mod columns;
pub mod error;
pub mod formula;
pub mod output;
pub mod oxides;
pub mod prism;
pub mod reader;
pub mod records;
pub mod rows;
pub mod table;

pub use error::{CompositionError, RowIssue};
pub use formula::{Analysis, Formula, FormulaError, Placement};
pub use oxides::{Cation, Oxide};
pub use prism::{Ratios, PRISM};
pub use reader::{ReadOptions, SampleReader};
pub use records::Record;
pub use rows::{ParsedRow, RowParser};
pub use table::{read_samples, read_samples_from_reader, read_samples_str, SampleRow, SampleTable};
