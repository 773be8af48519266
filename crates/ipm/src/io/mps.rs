//! Free MPS reader (the Netlib LP format, read with names split on white space).
//!
//! # What is read
//!
//! * Sections `NAME`, `ROWS`, `COLUMNS`, `RHS`, `RANGES`, `BOUNDS`, `ENDATA` (and
//!   `OBJSENSE` with `MIN`/`MINIMIZE`; maximisation is rejected). Section headers start in
//!   column 1, data lines are indented; lines starting with `*` are comments; CRLF line ends
//!   are accepted. A file must end with `ENDATA` (anything after it is ignored).
//! * `ROWS`: `N`, `E`, `L`, `G` rows. The objective is the **first** `N` row, wherever it
//!   appears; further `N` rows are free rows and are ignored (with their coefficients).
//! * `COLUMNS`: `col row value [row value]`. Integer markers
//!   (`M 'MARKER' 'INTORG'` … `'INTEND'`) are accepted; the columns between them are flagged
//!   [`MpsColumn::integer`], but integrality is **ignored** by [`MpsProblem::to_conic`] (the
//!   LP relaxation is what is solved). A column's lines need not be contiguous (later lines
//!   add to the same column); giving the same (column, row) coefficient twice is an error.
//! * `RHS` and `RANGES`: `[set] row value [row value]` (the set name may be omitted; only
//!   the first set is used, later sets are skipped). An `RHS` entry on the objective row `v`
//!   means the objective constant `−v` (see [`MpsProblem::objective_offset`]). The section
//!   may be empty. Ranges have the standard meaning, with `R` the range value:
//!
//!   | row | `R > 0`               | `R < 0`               |
//!   |-----|-----------------------|-----------------------|
//!   | `E` | `[rhs, rhs + |R|]`    | `[rhs − |R|, rhs]`    |
//!   | `L` | `[rhs − |R|, rhs]`    | `[rhs − |R|, rhs]`    |
//!   | `G` | `[rhs, rhs + |R|]`    | `[rhs, rhs + |R|]`    |
//!
//! * `BOUNDS`: `type [set] col [value]` with types `UP`, `LO`, `FX`, `FR`, `MI`, `PL`, `BV`
//!   and the integer bounds `LI`, `UI` (integrality again only flagged). Default bounds are
//!   `[0, +∞)`. Bound values with magnitude `≥ 1e30` (or written `inf`) mean infinite.
//!   `MI` sets only the lower bound to `−∞`. Classic convention: an `UP` (or `UI`) bound
//!   with a **negative** value on a variable whose lower bound is `0` also sets the lower
//!   bound to `−∞`.
//!
//! Errors name the 1-based line and what was wrong (unknown section, unknown row or column,
//! duplicate row, bad number, wrong number of fields, …).
use std::collections::HashMap;
use std::path::Path;

pub use super::ReadError;
use super::parse_real;
use crate::problem::{Block, ConeKind, ConicProblem, Entry};

/// Magnitude from which a bound value means infinity.
const INF_BOUND: f64 = 1e30;

/// The sense of a constraint row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    /// `a'x = rhs`.
    E,
    /// `a'x ≤ rhs`.
    L,
    /// `a'x ≥ rhs`.
    G,
}

/// One constraint row (the objective and free `N` rows are not stored here).
#[derive(Clone, Debug, PartialEq)]
pub struct MpsRow {
    /// Row name.
    pub name: String,
    /// Row sense.
    pub kind: RowKind,
    /// Right-hand side (0 unless given in `RHS`).
    pub rhs: f64,
    /// The `RANGES` value, if any.
    pub range: Option<f64>,
}

impl MpsRow {
    /// The interval `[lo, hi]` the row activity `a'x` must lie in (infinite ends as `±∞`).
    pub fn bounds(&self) -> (f64, f64) {
        let rhs = self.rhs;
        match (self.kind, self.range) {
            (RowKind::E, None) => (rhs, rhs),
            (RowKind::E, Some(r)) if r >= 0.0 => (rhs, rhs + r),
            (RowKind::E, Some(r)) => (rhs + r, rhs),
            (RowKind::L, None) => (f64::NEG_INFINITY, rhs),
            (RowKind::L, Some(r)) => (rhs - r.abs(), rhs),
            (RowKind::G, None) => (rhs, f64::INFINITY),
            (RowKind::G, Some(r)) => (rhs, rhs + r.abs()),
        }
    }
}

/// One column (variable).
#[derive(Clone, Debug, PartialEq)]
pub struct MpsColumn {
    /// Column name.
    pub name: String,
    /// Objective coefficient.
    pub cost: f64,
    /// Constraint coefficients: (index into [`MpsProblem::rows`], value).
    pub entries: Vec<(usize, f64)>,
    /// Lower bound (`−∞` allowed).
    pub lower: f64,
    /// Upper bound (`+∞` allowed).
    pub upper: f64,
    /// Marked integer (by markers or `BV`/`LI`/`UI`); ignored by [`MpsProblem::to_conic`].
    pub integer: bool,
}

/// An LP read from an MPS file: `min cost'x + offset` over the rows and bounds.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct MpsProblem {
    /// The `NAME` (first word), empty if absent.
    pub name: String,
    /// Name of the objective row (the first `N` row).
    pub objective_name: String,
    /// Constraint rows in file order (objective and free rows excluded).
    pub rows: Vec<MpsRow>,
    /// Columns in file order.
    pub columns: Vec<MpsColumn>,
    /// Objective constant (`−` the objective row's RHS).
    pub offset: f64,
}

/// Reads a free MPS file.
pub fn read_mps(path: &Path) -> Result<MpsProblem, ReadError> {
    parse_mps(&super::read_text(path)?)
}

/// The sections in the order they must appear (`None` is before the first header).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Section {
    None,
    Name,
    ObjSense,
    Rows,
    Columns,
    Rhs,
    Ranges,
    Bounds,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum RowRef {
    Objective,
    Free,
    Constraint(usize),
}

#[derive(Default)]
struct Parser {
    p: MpsProblem,
    row_index: HashMap<String, RowRef>,
    col_index: HashMap<String, usize>,
    has_objective: bool,
    integer_marker: bool,
    // (row or column index, which) pairs already given, to reject duplicates.
    seen_coef: HashMap<(usize, RowRef), usize>,
    seen_rhs: HashMap<RowRef, usize>,
    seen_range: HashMap<usize, usize>,
    rhs_set: Option<String>,
    range_set: Option<String>,
    bound_set: Option<String>,
}

fn num(tok: &str, what: &str, line: usize) -> Result<f64, ReadError> {
    parse_real(tok).map_err(|e| ReadError::new(line, format!("{what}: {e}")))
}

/// A bound value: `±inf`/`±infinity` or any magnitude `≥ 1e30` is infinite.
fn bound_value(tok: &str, line: usize) -> Result<f64, ReadError> {
    let v = match tok.parse::<f64>() {
        Ok(v) if v.is_nan() => fail!(line, "bound value: non-finite number '{tok}'"),
        Ok(v) => v,
        Err(_) => num(tok, "bound value", line)?,
    };
    Ok(if v >= INF_BOUND {
        f64::INFINITY
    } else if v <= -INF_BOUND {
        f64::NEG_INFINITY
    } else {
        v
    })
}

impl Parser {
    fn row(&self, name: &str, line: usize) -> Result<RowRef, ReadError> {
        self.row_index
            .get(name)
            .copied()
            .ok_or_else(|| ReadError::new(line, format!("unknown row '{name}'")))
    }

    fn col(&self, name: &str, line: usize) -> Result<usize, ReadError> {
        self.col_index
            .get(name)
            .copied()
            .ok_or_else(|| ReadError::new(line, format!("unknown column '{name}'")))
    }

    fn rows_line(&mut self, toks: &[&str], line: usize) -> Result<(), ReadError> {
        let [kind, name] = toks else {
            fail!(
                line,
                "ROWS: expected 'type name', found {} fields",
                toks.len()
            );
        };
        if self.row_index.contains_key(*name) {
            fail!(line, "duplicate row '{name}'");
        }
        let r = match kind.to_ascii_uppercase().as_str() {
            "N" if !self.has_objective => {
                self.has_objective = true;
                self.p.objective_name = name.to_string();
                RowRef::Objective
            }
            "N" => RowRef::Free,
            k @ ("E" | "L" | "G") => {
                let kind = match k {
                    "E" => RowKind::E,
                    "L" => RowKind::L,
                    _ => RowKind::G,
                };
                self.p.rows.push(MpsRow {
                    name: name.to_string(),
                    kind,
                    rhs: 0.0,
                    range: None,
                });
                RowRef::Constraint(self.p.rows.len() - 1)
            }
            _ => fail!(line, "unknown row type '{kind}' (expected N, E, L or G)"),
        };
        self.row_index.insert(name.to_string(), r);
        Ok(())
    }

    fn columns_line(&mut self, toks: &[&str], line: usize) -> Result<(), ReadError> {
        if toks.len() == 3 && toks[1].eq_ignore_ascii_case("'MARKER'") {
            match toks[2].to_ascii_uppercase().as_str() {
                "'INTORG'" => self.integer_marker = true,
                "'INTEND'" => self.integer_marker = false,
                other => fail!(
                    line,
                    "unknown marker {other} (expected 'INTORG' or 'INTEND')"
                ),
            }
            return Ok(());
        }
        if toks.len() != 3 && toks.len() != 5 {
            fail!(
                line,
                "COLUMNS: expected 'column row value [row value]', found {} fields",
                toks.len()
            );
        }
        let name = toks[0];
        let j = match self.col_index.get(name) {
            Some(&j) => j,
            None => {
                self.p.columns.push(MpsColumn {
                    name: name.to_string(),
                    cost: 0.0,
                    entries: Vec::new(),
                    lower: 0.0,
                    upper: f64::INFINITY,
                    integer: false,
                });
                let j = self.p.columns.len() - 1;
                self.col_index.insert(name.to_string(), j);
                j
            }
        };
        if let Some(c) = self.p.columns.get_mut(j) {
            c.integer |= self.integer_marker;
        }
        for pair in toks[1..].chunks(2) {
            let [row, val] = pair else { continue };
            let r = self.row(row, line)?;
            let v = num(
                val,
                &format!("coefficient of column '{name}' in row '{row}'"),
                line,
            )?;
            // Repeats on free rows are harmless (the row is dropped).
            if let (Some(prev), false) = (self.seen_coef.insert((j, r), line), r == RowRef::Free) {
                fail!(
                    line,
                    "duplicate entry for column '{name}' in row '{row}' (first on line {prev})"
                );
            }
            let Some(col) = self.p.columns.get_mut(j) else {
                continue;
            };
            match r {
                RowRef::Objective => col.cost = v,
                RowRef::Free => {}
                RowRef::Constraint(i) => col.entries.push((i, v)),
            }
        }
        Ok(())
    }

    /// Splits `[set] row value [row value]` into the set name (if present) and the pairs.
    fn set_and_pairs<'t>(
        toks: &'t [&'t str],
        section: &str,
        line: usize,
    ) -> Result<(Option<&'t str>, &'t [&'t str]), ReadError> {
        match toks.len() {
            3 | 5 => Ok((Some(toks[0]), &toks[1..])),
            2 | 4 => Ok((None, toks)),
            n => fail!(
                line,
                "{section}: expected '[set] row value [row value]', found {n} fields"
            ),
        }
    }

    /// True when the line's set is the one in use (the first one seen).
    fn use_set(current: &mut Option<String>, set: Option<&str>) -> bool {
        let set = set.unwrap_or("");
        match current {
            None => {
                *current = Some(set.to_string());
                true
            }
            Some(s) => s == set,
        }
    }

    fn rhs_line(&mut self, toks: &[&str], line: usize) -> Result<(), ReadError> {
        let (set, pairs) = Self::set_and_pairs(toks, "RHS", line)?;
        if !Self::use_set(&mut self.rhs_set, set) {
            return Ok(());
        }
        for pair in pairs.chunks(2) {
            let [row, val] = pair else { continue };
            let r = self.row(row, line)?;
            let v = num(val, &format!("RHS of row '{row}'"), line)?;
            if let (Some(prev), false) = (self.seen_rhs.insert(r, line), r == RowRef::Free) {
                fail!(line, "duplicate RHS for row '{row}' (first on line {prev})");
            }
            match r {
                RowRef::Objective => self.p.offset = -v,
                RowRef::Free => {}
                RowRef::Constraint(i) => {
                    if let Some(row) = self.p.rows.get_mut(i) {
                        row.rhs = v;
                    }
                }
            }
        }
        Ok(())
    }

    fn ranges_line(&mut self, toks: &[&str], line: usize) -> Result<(), ReadError> {
        let (set, pairs) = Self::set_and_pairs(toks, "RANGES", line)?;
        if !Self::use_set(&mut self.range_set, set) {
            return Ok(());
        }
        for pair in pairs.chunks(2) {
            let [row, val] = pair else { continue };
            let r = self.row(row, line)?;
            let v = num(val, &format!("range of row '{row}'"), line)?;
            let RowRef::Constraint(i) = r else {
                fail!(line, "RANGES entry on objective or free row '{row}'");
            };
            if let Some(prev) = self.seen_range.insert(i, line) {
                fail!(
                    line,
                    "duplicate range for row '{row}' (first on line {prev})"
                );
            }
            if let Some(row) = self.p.rows.get_mut(i) {
                row.range = Some(v);
            }
        }
        Ok(())
    }

    fn bounds_line(&mut self, toks: &[&str], line: usize) -> Result<(), ReadError> {
        let Some(kind) = toks.first() else {
            return Ok(());
        };
        let kind = kind.to_ascii_uppercase();
        let with_value = match kind.as_str() {
            "UP" | "LO" | "FX" | "LI" | "UI" => true,
            "FR" | "MI" | "PL" => false,
            "BV" => {
                // BV [set] col [value]: with three fields, decide by whether the last one is
                // a column name.
                toks.len() == 4 || (toks.len() == 3 && !self.col_index.contains_key(toks[2]))
            }
            "SC" => fail!(line, "semi-continuous bound type 'SC' is not supported"),
            _ => fail!(
                line,
                "unknown bound type '{}' (expected UP, LO, FX, FR, MI, PL, BV, LI or UI)",
                toks[0]
            ),
        };
        let (set, col, val) = match (with_value, toks.len()) {
            (true, 4) => (Some(toks[1]), toks[2], Some(toks[3])),
            (true, 3) => (None, toks[1], Some(toks[2])),
            (false, 3) => (Some(toks[1]), toks[2], None),
            (false, 2) => (None, toks[1], None),
            (true, n) => fail!(
                line,
                "BOUNDS: expected '{kind} [set] column value', found {n} fields"
            ),
            (false, n) => fail!(
                line,
                "BOUNDS: expected '{kind} [set] column', found {n} fields"
            ),
        };
        if !Self::use_set(&mut self.bound_set, set) {
            return Ok(());
        }
        let j = self.col(col, line)?;
        let v = match val {
            Some(t) => Some(bound_value(t, line)?),
            None => None,
        };
        let Some(c) = self.p.columns.get_mut(j) else {
            return Ok(());
        };
        let v0 = v.unwrap_or(0.0);
        match kind.as_str() {
            "UP" | "UI" => {
                c.upper = v0;
                if v0 < 0.0 && c.lower == 0.0 {
                    c.lower = f64::NEG_INFINITY;
                }
                c.integer |= kind == "UI";
            }
            "LO" | "LI" => {
                c.lower = v0;
                c.integer |= kind == "LI";
            }
            "FX" => {
                if !v0.is_finite() {
                    fail!(line, "FX bound on column '{col}' must be finite");
                }
                c.lower = v0;
                c.upper = v0;
            }
            "FR" => {
                c.lower = f64::NEG_INFINITY;
                c.upper = f64::INFINITY;
            }
            "MI" => c.lower = f64::NEG_INFINITY,
            "PL" => c.upper = f64::INFINITY,
            "BV" => {
                if v.is_some_and(|x| x != 1.0 && x != 0.0) {
                    // Some writers put 1 (or 0) after BV; anything else is suspicious.
                    fail!(
                        line,
                        "BV bound on column '{col}' with value other than 0 or 1"
                    );
                }
                c.lower = 0.0;
                c.upper = 1.0;
                c.integer = true;
            }
            _ => {}
        }
        Ok(())
    }
}

/// Parses free MPS text; see the module documentation for what is accepted.
pub fn parse_mps(text: &str) -> Result<MpsProblem, ReadError> {
    let mut ps = Parser::default();
    let mut section = Section::None;
    let mut seen_sections: Vec<(Section, usize)> = Vec::new();
    let mut ended = false;
    let mut last_line = 1;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        last_line = line;
        if raw.starts_with('*') {
            continue;
        }
        let toks: Vec<&str> = raw.split_whitespace().collect();
        let Some(&first) = toks.first() else { continue };
        let header = !raw.starts_with(|c: char| c.is_whitespace());
        if header {
            let key = first.to_ascii_uppercase();
            let next = match key.as_str() {
                "NAME" => Section::Name,
                "OBJSENSE" => Section::ObjSense,
                "ROWS" => Section::Rows,
                "COLUMNS" => Section::Columns,
                "RHS" => Section::Rhs,
                "RANGES" => Section::Ranges,
                "BOUNDS" => Section::Bounds,
                "ENDATA" => {
                    ended = true;
                    break;
                }
                "SOS" | "QUADOBJ" | "QMATRIX" | "QSECTION" | "CSECTION" | "INDICATORS"
                | "OBJSENCE" => fail!(line, "unsupported section '{first}'"),
                _ => fail!(
                    line,
                    "unknown section '{first}' (section names start in column 1; data lines \
                     must be indented)"
                ),
            };
            // Here `key` is one of the section names matched above.
            if let Some(&(_, prev)) = seen_sections.iter().find(|(s, _)| *s == next) {
                fail!(line, "section {key} appears twice (first on line {prev})");
            }
            if next <= section {
                fail!(line, "section {key} out of order (after {section:?})");
            }
            // Sections only move forward, so ROWS has been seen exactly when `section` is
            // ROWS or later.
            if next > Section::Rows && section < Section::Rows {
                fail!(line, "section {key} before ROWS");
            }
            seen_sections.push((next, line));
            section = next;
            match next {
                Section::Name => ps.p.name = toks.get(1).map(|s| s.to_string()).unwrap_or_default(),
                Section::ObjSense => {
                    if let Some(sense) = toks.get(1) {
                        objsense(sense, line)?;
                    }
                }
                _ if toks.len() > 1 => fail!(line, "unexpected text after section name {key}"),
                _ => {}
            }
            continue;
        }
        match section {
            Section::None | Section::Name => {
                fail!(line, "data line outside any section (expected ROWS first)")
            }
            Section::ObjSense => {
                if toks.len() != 1 {
                    fail!(line, "OBJSENSE: expected MIN or MAX");
                }
                objsense(first, line)?;
            }
            Section::Rows => ps.rows_line(&toks, line)?,
            Section::Columns => {
                if !ps.has_objective {
                    fail!(line, "no objective (N) row in ROWS");
                }
                ps.columns_line(&toks, line)?
            }
            Section::Rhs => ps.rhs_line(&toks, line)?,
            Section::Ranges => ps.ranges_line(&toks, line)?,
            Section::Bounds => ps.bounds_line(&toks, line)?,
        }
    }
    if !ended {
        fail!(last_line, "missing ENDATA (truncated file?)");
    }
    if !ps.has_objective {
        fail!(last_line, "no objective (N) row in ROWS");
    }
    Ok(ps.p)
}

fn objsense(sense: &str, line: usize) -> Result<(), ReadError> {
    match sense.to_ascii_uppercase().as_str() {
        "MIN" | "MINIMIZE" | "MINIMISE" => Ok(()),
        "MAX" | "MAXIMIZE" | "MAXIMISE" => {
            fail!(line, "OBJSENSE MAX is not supported (give a minimisation)")
        }
        _ => fail!(line, "OBJSENSE: unknown sense '{sense}'"),
    }
}

impl MpsProblem {
    /// The objective constant: the file's objective value is `cost'x + objective_offset()`.
    pub fn objective_offset(&self) -> f64 {
        self.offset
    }

    /// Number of structural columns.
    pub fn num_columns(&self) -> usize {
        self.columns.len()
    }

    /// The LP as `min q'x s.t. A x + s = b, s ∈ K` (integrality ignored):
    ///
    /// * variables are the columns, `q` the objective coefficients;
    /// * a `Zero` block: rows whose interval has equal ends (`E` rows, ranges of 0), in row
    ///   order, then fixed variables (`lower = upper`) as `x_j = l_j`;
    /// * a `NonNeg` block: for each row in order, `a'x ≤ hi` if `hi` is finite, then
    ///   `−a'x ≤ −lo` if `lo` is finite; then for each column in order, `−x_j ≤ −l_j` for
    ///   a finite lower bound and `x_j ≤ u_j` for a finite upper bound.
    ///
    /// An empty block is left out; zero coefficients are dropped. The objective value is
    /// `q'x + objective_offset()`.
    pub fn to_conic(&self) -> ConicProblem {
        let nrows = self.rows.len();
        let mut zero_row: Vec<Option<usize>> = vec![None; nrows];
        let mut up_row: Vec<Option<usize>> = vec![None; nrows];
        let mut lo_row: Vec<Option<usize>> = vec![None; nrows];
        let mut zb: Vec<f64> = Vec::new();
        let mut nb: Vec<f64> = Vec::new();
        for (i, row) in self.rows.iter().enumerate() {
            let (lo, hi) = row.bounds();
            if lo == hi {
                zero_row[i] = Some(zb.len());
                zb.push(hi);
                continue;
            }
            if hi.is_finite() {
                up_row[i] = Some(nb.len());
                nb.push(hi);
            }
            if lo.is_finite() {
                lo_row[i] = Some(nb.len());
                nb.push(-lo);
            }
        }
        // An entry of a vector block (column 0).
        let entry = |row, var, val| Entry {
            row,
            col: 0,
            var,
            val,
        };
        let mut za: Vec<Entry> = Vec::new();
        let mut na: Vec<Entry> = Vec::new();
        for (j, col) in self.columns.iter().enumerate() {
            for &(i, v) in &col.entries {
                if v == 0.0 {
                    continue;
                }
                if let Some(&Some(r)) = zero_row.get(i) {
                    za.push(entry(r, j, v));
                }
                if let Some(&Some(r)) = up_row.get(i) {
                    na.push(entry(r, j, v));
                }
                if let Some(&Some(r)) = lo_row.get(i) {
                    na.push(entry(r, j, -v));
                }
            }
        }
        for (j, col) in self.columns.iter().enumerate() {
            if col.lower == col.upper && col.lower.is_finite() {
                za.push(entry(zb.len(), j, 1.0));
                zb.push(col.lower);
                continue;
            }
            if col.lower.is_finite() {
                na.push(entry(nb.len(), j, -1.0));
                nb.push(-col.lower);
            }
            if col.upper.is_finite() {
                na.push(entry(nb.len(), j, 1.0));
                nb.push(col.upper);
            }
        }
        let q: Vec<f64> = self.columns.iter().map(|c| c.cost).collect();
        let mut p = ConicProblem::new(q);
        if !zb.is_empty() {
            p.blocks.push(Block {
                kind: ConeKind::Zero,
                dim: zb.len(),
                b: zb,
                a: za,
            });
        }
        if !nb.is_empty() {
            p.blocks.push(Block {
                kind: ConeKind::NonNeg,
                dim: nb.len(),
                b: nb,
                a: na,
            });
        }
        p
    }
}
