//! Tidy CSV of the output documents: a header row, then one row per observation (a
//! sweep or branch point, a jump, a time sample, a map grid point, a chart cell or
//! curve point). Nested objects become `outer_inner` columns, number lists `name_1`,
//! `name_2`, ..., Floquet multipliers `mu1_re`, `mu1_im`, `mu1_abs`, ...; lists of
//! objects stay in the JSON. Numbers are written as the JSON writes them (shortest
//! round trip), so a CSV value parses to the same `f64`.

use super::{field, items, items_named, DocError};
use serde_json::{Map, Value};
use std::collections::HashMap;

/// The order of known keys in a row (others follow, alphabetically).
const KEY_ORDER: &[&str] = &[
    "record",
    "direction",
    "kind",
    "i",
    "j",
    "omega",
    "eps",
    "status",
    "period",
    "periods_run",
    "p_a",
    "p_m",
    "p_max",
    "p_min",
    "p_rms",
    "y1",
    "y2",
    "dynamic_factor",
    "contact",
    "multi_valued",
    "periodicity",
    "up",
    "down",
    "p_a_before",
    "p_a_after",
    "omega_after",
    "period_after",
    "contact_before",
    "contact_after",
    "crossings_per_period",
    "stable",
    "multipliers",
    "state",
    "residual",
];

/// A table of rows whose columns are the union of the rows' keys, in first-seen order.
#[derive(Default)]
pub(super) struct Rows {
    columns: Vec<String>,
    index: HashMap<String, usize>,
    rows: Vec<Vec<String>>,
}

impl Rows {
    /// Rows whose first columns are `columns` (in that order), whatever the first row has.
    pub fn with_columns(columns: &[&str]) -> Self {
        let mut r = Self::default();
        for c in columns {
            r.index.insert(c.to_string(), r.columns.len());
            r.columns.push(c.to_string());
        }
        r
    }

    /// Add a row of `(column, cell)` pairs.
    pub fn push(&mut self, cells: Vec<(String, String)>) {
        let mut row = vec![String::new(); self.columns.len()];
        for (name, cell) in cells {
            let k = match self.index.get(&name) {
                Some(&k) => k,
                None => {
                    self.columns.push(name.clone());
                    self.index.insert(name, self.columns.len() - 1);
                    row.push(String::new());
                    self.columns.len() - 1
                }
            };
            row[k] = cell;
        }
        self.rows.push(row);
    }

    /// The CSV text (a header row even when there are no rows).
    pub fn render(&self, empty_header: &[&str]) -> String {
        let mut s = String::new();
        let head: Vec<String> = if self.columns.is_empty() {
            empty_header.iter().map(|c| c.to_string()).collect()
        } else {
            self.columns.clone()
        };
        s.push_str(&head.iter().map(|c| quote(c)).collect::<Vec<_>>().join(","));
        s.push('\n');
        for r in &self.rows {
            let mut cells = r.clone();
            cells.resize(self.columns.len(), String::new());
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One scalar as a CSV field (`null` is empty).
pub(super) fn scalar(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.to_string(),
        Value::String(s) => quote(s),
        other => quote(&other.to_string()),
    }
}

/// The keys of an object in row order: [`KEY_ORDER`] first, then alphabetical.
fn ordered(o: &Map<String, Value>) -> Vec<(&String, &Value)> {
    let rank = |k: &str| KEY_ORDER.iter().position(|x| *x == k).unwrap_or(usize::MAX);
    let mut kv: Vec<(&String, &Value)> = o.iter().collect();
    kv.sort_by(|a, b| rank(a.0).cmp(&rank(b.0)).then_with(|| a.0.cmp(b.0)));
    kv
}

/// A `[re, im]` pair.
fn complex(v: &Value) -> Option<(f64, f64)> {
    match v.as_array().map(Vec::as_slice) {
        Some([re, im]) => Some((re.as_f64()?, im.as_f64()?)),
        _ => None,
    }
}

/// Flatten `v` under `name` into `out` (see the module documentation).
pub(super) fn flatten(name: &str, v: &Value, out: &mut Vec<(String, String)>) {
    let join = |k: &str| {
        if name.is_empty() {
            k.to_string()
        } else {
            format!("{name}_{k}")
        }
    };
    match v {
        Value::Object(o) => {
            for (k, x) in ordered(o) {
                flatten(&join(k), x, out);
            }
        }
        Value::Array(list) if name == "multipliers" || name.ends_with("_multipliers") => {
            let stem = name.trim_end_matches("multipliers");
            for (k, m) in list.iter().enumerate() {
                let col = |part: &str| format!("{stem}mu{}_{part}", k + 1);
                match complex(m) {
                    Some((re, im)) => {
                        out.push((col("re"), scalar(&m[0])));
                        out.push((col("im"), scalar(&m[1])));
                        out.push((col("abs"), re.hypot(im).to_string()));
                    }
                    None => out.push((col("re"), scalar(m))),
                }
            }
        }
        Value::Array(list) if list.iter().all(|x| x.is_number() || x.is_null()) => {
            for (k, x) in list.iter().enumerate() {
                out.push((format!("{name}_{}", k + 1), scalar(x)));
            }
        }
        // lists of objects or strings stay in the JSON
        Value::Array(_) => {}
        scalar_value => out.push((name.to_string(), scalar(scalar_value))),
    }
}

/// The fields of an object as flat cells, without the keys in `skip`.
fn cells_of(v: &Value, skip: &[&str]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    if let Value::Object(o) = v {
        for (k, x) in ordered(o) {
            if !skip.contains(&k.as_str()) {
                flatten(k, x, &mut out);
            }
        }
    }
    out
}

fn cell(name: &str, v: &Value) -> (String, String) {
    (name.to_string(), scalar(v))
}

/// `simulate`: one row per sample of the time history (`t`, then each series).
pub(super) fn simulate(doc: &Value) -> Result<String, DocError> {
    let history = field(doc, "history")?;
    let t = items(history, "t")?;
    let series = field(history, "series")?
        .as_object()
        .ok_or(DocError("history.series"))?;
    let mut rows = Rows::default();
    for (k, tk) in t.iter().enumerate() {
        let mut cells = vec![cell("t", tk)];
        for (name, values) in series {
            cells.push(cell(name, values.get(k).unwrap_or(&Value::Null)));
        }
        rows.push(cells);
    }
    Ok(rows.render(&["t"]))
}

/// `sweep`: one row per point, `direction` first (the up sweep, then the down sweep).
pub(super) fn sweep(doc: &Value) -> Result<String, DocError> {
    let mut rows = Rows::default();
    for dir in ["up", "down"] {
        for p in items(doc, dir)? {
            let mut cells = vec![("direction".to_string(), dir.to_string())];
            cells.extend(cells_of(p, &[]));
            rows.push(cells);
        }
    }
    Ok(rows.render(&["direction", "omega"]))
}

/// `branch`: one row per continuation point, the continued parameter first.
pub(super) fn branch(doc: &Value) -> Result<String, DocError> {
    let param = field(doc, "param")?.as_str().ok_or(DocError("param"))?;
    let mut rows = Rows::default();
    for p in items(doc, "points")? {
        let value = p.get(param).ok_or(DocError("points[].<param>"))?;
        let mut cells = vec![cell(param, value)];
        cells.extend(cells_of(p, &[param]));
        rows.push(cells);
    }
    Ok(rows.render(&[param]))
}

/// `cascade`: one row per point of every branch, the branch's index and period first.
pub(super) fn cascade(doc: &Value) -> Result<String, DocError> {
    let param = field(doc, "param")?.as_str().ok_or(DocError("param"))?;
    let mut rows = Rows::default();
    for b in items(doc, "branches")? {
        for p in items(b, "points")? {
            let value = p.get(param).ok_or(DocError("points[].<param>"))?;
            let mut cells = vec![
                cell("branch", field(b, "index")?),
                cell("period", field(b, "period")?),
                cell(param, value),
            ];
            cells.extend(cells_of(p, &[param]));
            rows.push(cells);
        }
    }
    Ok(rows.render(&["branch", "period", param]))
}

/// `jumps`: one row per jump, with the eps it belongs to.
pub(super) fn jumps(doc: &Value) -> Result<String, DocError> {
    let mut rows = Rows::default();
    let mut add = |eps: &Value, list: &[Value]| {
        for j in list {
            let mut cells = vec![cell("eps", eps)];
            // a jump of `--cascade N`: its branch and period first
            if j.get("branch").is_some() {
                cells.push(cell("branch", &j["branch"]));
                cells.push(cell("period", &j["period"]));
            }
            cells.extend(cells_of(j, &["branch", "period"]));
            rows.push(cells);
        }
    };
    match doc.get("by_eps") {
        Some(by_eps) => {
            for e in by_eps.as_array().ok_or(DocError("by_eps"))? {
                add(field(e, "eps")?, items(e, "jumps")?);
            }
        }
        None => add(&doc["params"]["mesh"]["eps"], items(doc, "jumps")?),
    }
    Ok(rows.render(&["eps", "kind", "omega"]))
}

/// `floquet-map`: one row per grid point `(x_i, y_j)`, x fastest.
pub(super) fn floquet_map(doc: &Value) -> Result<String, DocError> {
    let xp = field(doc, "x_param")?.as_str().ok_or(DocError("x_param"))?;
    let yp = field(doc, "y_param")?.as_str().ok_or(DocError("y_param"))?;
    let (xs, ys) = (items_named(doc, xp)?, items_named(doc, yp)?);
    let radius = items(doc, "spectral_radius")?;
    let mut rows = Rows::default();
    for (j, yv) in ys.iter().enumerate() {
        let line = radius
            .get(j)
            .and_then(Value::as_array)
            .ok_or(DocError("spectral_radius"))?;
        for (i, xv) in xs.iter().enumerate() {
            rows.push(vec![
                ("i".into(), i.to_string()),
                ("j".into(), j.to_string()),
                cell(xp, xv),
                cell(yp, yv),
                cell(
                    "spectral_radius",
                    line.get(i).ok_or(DocError("spectral_radius"))?,
                ),
            ]);
        }
    }
    Ok(rows.render(&["i", "j", xp, yp, "spectral_radius"]))
}

/// `chart`: `record` = `cell` (one row per grid cell: `i`, `j`, the two parameters,
/// the regime, both sweeps' measures and `attractors`, the number found), `attractor`
/// (one row per attractor of a cell, after the cell's row: `attractor` = its index in
/// the cell's `attractors`, its measures, `reached_from` joined by `;`), `curve` (one row per curve point: `curve` =
/// its index in `curves.curves`, `kind`, `period`, `point`, the two parameters) and `codim2` (the
/// codimension-two points: `kind`, `curve`, the two parameters).
pub(super) fn chart(doc: &Value) -> Result<String, DocError> {
    let name = |axis: &'static str| -> Result<String, DocError> {
        field(field(doc, axis)?, "name")?
            .as_str()
            .map(str::to_string)
            .ok_or(DocError("x.name / y.name"))
    };
    let (xn, yn) = (name("x")?, name("y")?);
    let mut rows = Rows::with_columns(&["record", "i", "j", "curve", "kind", "point", &xn, &yn]);
    for row in items(doc, "rows")? {
        let j = field(row, "j")?;
        let yv = field(row, "y")?;
        for (i, c) in items(row, "cells")?.iter().enumerate() {
            // the record's kind, then where the cell is
            let at = |record: &str| -> Result<Vec<(String, String)>, DocError> {
                Ok(vec![
                    ("record".to_string(), record.to_string()),
                    ("i".to_string(), i.to_string()),
                    cell("j", j),
                    cell(&xn, field(c, "x")?),
                    cell(&yn, yv),
                ])
            };
            let mut cells = at("cell")?;
            cells.extend(cells_of(c, &["x", "attractors"]));
            let found = items(c, "attractors")?;
            cells.push(("attractors".into(), found.len().to_string()));
            rows.push(cells);
            for (k, a) in found.iter().enumerate() {
                let mut cells = at("attractor")?;
                cells.push(("attractor".into(), k.to_string()));
                cells.extend(cells_of(a, &["reached_from"]));
                let from: Vec<String> = items(a, "reached_from")?.iter().map(scalar).collect();
                cells.push(("reached_from".into(), from.join(";")));
                rows.push(cells);
            }
        }
    }
    if let Some(set) = doc.get("curves").filter(|c| !c.is_null()) {
        for (id, curve) in items(set, "curves")?.iter().enumerate() {
            let kind = field(curve, "kind")?;
            let period = field(curve, "period")?;
            for (k, p) in items(curve, "points")?.iter().enumerate() {
                let pair = p.as_array().ok_or(DocError("curves.curves[].points"))?;
                rows.push(vec![
                    ("record".into(), "curve".into()),
                    ("curve".into(), id.to_string()),
                    cell("kind", kind),
                    cell("period", period),
                    ("point".into(), k.to_string()),
                    cell(&xn, pair.first().unwrap_or(&Value::Null)),
                    cell(&yn, pair.get(1).unwrap_or(&Value::Null)),
                ]);
            }
        }
        for p in items(set, "codim2")? {
            rows.push(vec![
                ("record".into(), "codim2".into()),
                cell("curve", field(p, "curve")?),
                cell("kind", field(p, "kind")?),
                cell(&xn, field(p, "x")?),
                cell(&yn, field(p, "y")?),
            ]);
        }
    }
    Ok(rows.render(&[]))
}

/// `basins`: one row per start `(x_i, y_j)`, x fastest: `i`, `j`, the two coordinates
/// by name, `attractor` (its index in `attractors`; empty on a shard), then where the
/// start settled (`status`, `period`, `contact`, `p_a`, `p_m`; the orbit stays in the
/// JSON).
pub(super) fn basins(doc: &Value) -> Result<String, DocError> {
    let axis = |key: &'static str| -> Result<geardyn_analysis::regime::GridAxis, DocError> {
        serde_json::from_value(field(doc, key)?.clone()).map_err(|_| DocError(key))
    };
    let (x, y) = (axis("x")?, axis("y")?);
    let xs = x.values();
    let grid = doc.get("grid").and_then(Value::as_array);
    let mut rows = Rows::with_columns(&["i", "j", &x.name, &y.name, "attractor"]);
    for row in items(doc, "rows")? {
        let j = field(row, "j")?.as_u64().ok_or(DocError("rows[].j"))? as usize;
        for (i, p) in items(row, "points")?.iter().enumerate() {
            let attractor = grid
                .and_then(|g| g.get(j))
                .and_then(|line| line.get(i))
                .map(scalar)
                .unwrap_or_default();
            let mut cells = vec![
                ("i".into(), i.to_string()),
                ("j".into(), j.to_string()),
                (
                    x.name.clone(),
                    xs.get(i).map(|v| scalar(&(*v).into())).unwrap_or_default(),
                ),
                cell(&y.name, field(row, "y")?),
                ("attractor".into(), attractor),
            ];
            cells.extend(cells_of(p, &["orbit"]));
            rows.push(cells);
        }
    }
    Ok(rows.render(&["i", "j", &x.name, &y.name, "attractor"]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn rows_take_the_union_of_their_columns() {
        let mut r = Rows::default();
        r.push(vec![("a".into(), "1".into())]);
        r.push(vec![("b".into(), "x,y".into()), ("a".into(), "2".into())]);
        assert_eq!(r.render(&[]), "a,b\n1,\n2,x,y\n");
        assert_eq!(scalar(&json!("x,\"y\"")), "\"x,\"\"y\"\"\"");
        assert_eq!(Rows::default().render(&["t"]), "t\n");
    }

    #[test]
    fn multipliers_become_re_im_abs_columns() {
        let mut out = Vec::new();
        flatten(
            "",
            &json!({"multipliers": [[3.0, -4.0], [0.5, 0.0]], "y1": {"a": 1}, "state": [1, 2]}),
            &mut out,
        );
        let names: Vec<&str> = out.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "y1_a", "mu1_re", "mu1_im", "mu1_abs", "mu2_re", "mu2_im", "mu2_abs", "state_1",
                "state_2"
            ]
        );
        assert_eq!(out[3].1, "5", "|3 - 4i| = 5");
        assert_eq!(out[2].1, "-4.0");
    }
}
