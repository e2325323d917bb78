//! Short human summaries of the output documents in aligned columns: the measures of
//! `simulate`, a sweep's points, a branch's special points, the jumps, a Floquet map's
//! boundaries, a chart's regimes and curves. The JSON has everything; a table says
//! where to look.

use super::{field, items, items_named, DocError};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Columns of text: numbers right-aligned, words left-aligned.
struct Table {
    head: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn new(head: &[&str]) -> Self {
        Self {
            head: head.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    fn push(&mut self, row: Vec<String>) {
        self.rows.push(row);
    }

    fn render(&self) -> String {
        let n = self.head.len();
        let mut width: Vec<usize> = self.head.iter().map(|h| h.chars().count()).collect();
        for r in &self.rows {
            for (k, c) in r.iter().enumerate().take(n) {
                width[k] = width[k].max(c.chars().count());
            }
        }
        let numeric = |s: &str| s.parse::<f64>().is_ok();
        // a column of numbers has its heading on the right too
        let numbers: Vec<bool> = (0..n)
            .map(|k| {
                let mut cells = self.rows.iter().filter_map(|r| r.get(k));
                cells.clone().next().is_some() && cells.all(|c| numeric(c))
            })
            .collect();
        let line = |cells: &[String], head: bool, s: &mut String| {
            let mut parts = Vec::new();
            for (k, w) in width.iter().enumerate() {
                let c = cells.get(k).map(String::as_str).unwrap_or("");
                let right = if head { numbers[k] } else { numeric(c) };
                parts.push(if right {
                    format!("{c:>w$}")
                } else {
                    format!("{c:<w$}")
                });
            }
            let _ = writeln!(s, "{}", parts.join("  ").trim_end());
        };
        let mut s = String::new();
        line(&self.head, true, &mut s);
        let rule: Vec<String> = width.iter().map(|w| "-".repeat(*w)).collect();
        let _ = writeln!(s, "{}", rule.join("  "));
        for r in &self.rows {
            line(r, false, &mut s);
        }
        s
    }
}

/// A number with `d` decimals (scientific when very small or large), a whole number
/// as it is, text as it is, `null` as `-`.
fn num(v: &Value, d: usize) -> String {
    match v {
        Value::Null => "-".into(),
        Value::Number(n) if n.is_u64() || n.is_i64() => n.to_string(),
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if x != 0.0 && !(1e-4..1e6).contains(&x.abs()) {
                format!("{x:.3e}")
            } else {
                format!("{x:.d$}")
            }
        }
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn text(v: &Value) -> String {
    num(v, 6)
}

/// A value as the JSON writes it (numbers in their shortest form: parameters, axes).
fn plain(v: &Value) -> String {
    match v {
        Value::Number(n) => n.to_string(),
        other => text(other),
    }
}

/// `a -> b`, or `a` when both are the same.
fn change(a: &Value, b: &Value) -> String {
    if a == b {
        text(a)
    } else {
        format!("{} -> {}", text(a), text(b))
    }
}

/// The first line: the document, its case and the parameters that matter.
fn header(doc: &Value, what: &str) -> String {
    let params = &doc["params"];
    let about = match params["meshes"].as_array() {
        // a gearbox: its DOFs and its meshes with their frequencies
        Some(meshes) => {
            let dofs = params["dofs"].as_array().map_or(0, Vec::len);
            let names: Vec<String> = meshes
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    let name = m["name"]
                        .as_str()
                        .map_or_else(|| format!("mesh{}", k + 1), str::to_string);
                    match m["ratio"].as_f64() {
                        Some(r) if r != 1.0 => format!("{name} at {} W", plain(&m["ratio"])),
                        _ => format!("{name} at W"),
                    }
                })
                .collect();
            let plural = if dofs == 1 { "" } else { "s" };
            format!("{dofs} DOF{plural}, meshes {}", names.join(", "))
        }
        None => {
            let mesh = &params["mesh"];
            format!(
                "eps = {}, zeta = {}, fm = {}",
                plain(&mesh["eps"]),
                plain(&mesh["zeta"]),
                plain(&mesh["fm"])
            )
        }
    };
    format!(
        "{}: {what}; case {}, {} model, {about}\n",
        doc["schema"]["name"].as_str().unwrap_or("?"),
        text(&doc["case"]),
        text(&doc["model"]),
    )
}

/// A failure line, when the document says `status: failed`.
fn failure(doc: &Value) -> String {
    match doc.get("failure") {
        Some(f) if doc["status"] == "failed" => format!("FAILED: {}\n", text(&f["reason"])),
        _ => String::new(),
    }
}

/// How a continuation ended: `status completed`, or the status with its reason and
/// the last parameter value.
fn stop(doc: &Value) -> String {
    let mut s = format!("status {}", text(&doc["status"]));
    if let Some(r) = doc.get("reason") {
        let _ = write!(s, ": {}", text(r));
    }
    if let Some(p) = doc.get("last_param") {
        let _ = write!(s, " (last point at {})", text(p));
    }
    s
}

/// The period of a response: `1`, `3`, or `-` when it did not repeat.
fn period(r: &Value) -> String {
    match r.get("period") {
        Some(p) => text(p),
        None => text(&r["status"]),
    }
}

pub(super) fn simulate(doc: &Value) -> Result<String, DocError> {
    let st = field(doc, "steady")?;
    let mut t = Table::new(&["quantity", "value"]);
    let mut row = |k: &str, v: String| t.push(vec![k.to_string(), v]);
    row("W (omega)", num(field(st, "omega")?, 10));
    row("status", text(field(st, "status")?));
    row("period (mesh periods)", period(st));
    row("periods run", text(field(st, "periods_run")?));
    for k in ["p_a", "p_m", "p_max", "p_min", "p_rms"] {
        row(k, num(&st[k], 8));
    }
    for coord in ["y1", "y2"] {
        if let Some(m) = st.get(coord) {
            for k in ["a", "m", "max", "min", "rms"] {
                row(&format!("{coord}_{k}"), num(&m[k], 8));
            }
        }
    }
    row("dynamic factor", num(&st["dynamic_factor"], 8));
    row("contact", text(field(st, "contact")?));
    row("crossings per period", text(&st["crossings_per_period"]));
    row("residual", text(&st["residual"]));
    row("cells per period", text(&doc["cells_per_period"]));
    let nat: Vec<String> = items(doc, "natural_frequencies")?
        .iter()
        .map(text)
        .collect();
    row("natural frequencies", nat.join(", "));
    row(
        "crossings in the history",
        items(doc, "crossings")?.len().to_string(),
    );
    Ok(header(doc, "steady state") + &t.render())
}

pub(super) fn sweep(doc: &Value) -> Result<String, DocError> {
    let mut t = Table::new(&["direction", "W", "status", "period", "contact", "p_a"]);
    for dir in ["up", "down"] {
        for p in items(doc, dir)? {
            t.push(vec![
                dir.to_string(),
                num(&p["omega"], 6),
                text(&p["status"]),
                period(p),
                text(&p["contact"]),
                num(&p["p_a"], 6),
            ]);
        }
    }
    let g = field(doc, "grid")?;
    let what = format!(
        "sweep in W from {} to {} step {}",
        plain(&g["from"]),
        plain(&g["to"]),
        plain(&g["step"])
    );
    Ok(header(doc, &what) + &failure(doc) + &t.render())
}

pub(super) fn branch(doc: &Value) -> Result<String, DocError> {
    let param = field(doc, "param")?.as_str().ok_or(DocError("param"))?;
    let points = items(doc, "points")?;
    let stable = points.iter().filter(|p| p["stable"] == true).count();
    let mut s = header(
        doc,
        &format!(
            "branch of period-{} orbits in {param} from {} to {}",
            text(&doc["period"]),
            plain(&doc["from"]),
            plain(&doc["to"])
        ),
    );
    let _ = writeln!(
        s,
        "{} points ({stable} stable), {}",
        points.len(),
        stop(doc)
    );
    let specials = items(doc, "special_points")?;
    if specials.is_empty() {
        s.push_str("no special points\n");
        return Ok(s);
    }
    let mut t = Table::new(&["special point", param, "p_a", "stable", "contact"]);
    for sp in specials {
        let d = &sp["data"];
        t.push(vec![
            text(&sp["kind"]),
            num(&sp[param], 10),
            num(&d["p_a"], 6),
            change(&d["stable_before"], &d["stable_after"]),
            change(&d["contact_before"], &d["contact_after"]),
        ]);
    }
    Ok(s + &t.render())
}

/// `cascade`: one row per branch (its period, where it was switched, its extent and
/// status), then one per period doubling and what became of it.
pub(super) fn cascade(doc: &Value) -> Result<String, DocError> {
    let param = field(doc, "param")?.as_str().ok_or(DocError("param"))?;
    let branches = items(doc, "branches")?;
    let mut s = header(
        doc,
        &format!(
            "period-doubling cascade in {param} from {} to {}, depth {}: {} branches",
            plain(&doc["from"]),
            plain(&doc["to"]),
            text(&doc["depth"]),
            branches.len()
        ),
    );
    let mut t = Table::new(&[
        "branch",
        "period",
        "parent",
        "switched at",
        "points",
        "stable",
        &format!("{param} min"),
        &format!("{param} max"),
        "status",
    ]);
    for b in branches {
        let points = items(b, "points")?;
        let stable = points.iter().filter(|p| p["stable"] == true).count();
        let values: Vec<f64> = points.iter().filter_map(|p| p[param].as_f64()).collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        t.push(vec![
            text(&b["index"]),
            text(&b["period"]),
            if b["parent"].is_null() {
                "-".into()
            } else {
                text(&b["parent"])
            },
            if b["switched_from"].is_null() {
                "-".into()
            } else {
                num(&b["switched_from"][param], 10)
            },
            points.len().to_string(),
            stable.to_string(),
            format!("{lo:.6}"),
            format!("{hi:.6}"),
            text(&b["status"]),
        ]);
    }
    s += &t.render();
    let mut d = Table::new(&["doubling on", param, "period", "became"]);
    for x in items(doc, "doublings")? {
        let became = if !x["child"].is_null() {
            format!("branch {}", text(&x["child"]))
        } else if !x["reached_by"].is_null() {
            format!("end of branch {}", text(&x["reached_by"]))
        } else {
            text(&x["skipped"])
        };
        d.push(vec![
            text(&x["branch"]),
            num(&x["value"], 10),
            text(&x["period"]),
            became,
        ]);
    }
    s += "\n";
    s += &d.render();
    let jumps = items(doc, "jumps")?;
    if !jumps.is_empty() {
        let mut j = Table::new(&[
            "jump off",
            "period",
            "jump",
            "W",
            "p_a before",
            "p_a after",
            "period after",
        ]);
        for x in jumps {
            j.push(vec![
                text(&x["branch"]),
                text(&x["period"]),
                text(&x["kind"]),
                num(&x["omega"], 10),
                num(&x["p_a_before"], 6),
                num(&x["p_a_after"], 6),
                if x["period_after"].is_null() {
                    "none".into()
                } else {
                    text(&x["period_after"])
                },
            ]);
        }
        s += "\n";
        s += &j.render();
    }
    Ok(s)
}

pub(super) fn jumps(doc: &Value) -> Result<String, DocError> {
    let by_eps = match doc.get("by_eps") {
        Some(by_eps) => Some(by_eps.as_array().ok_or(DocError("by_eps"))?),
        None => None,
    };
    // the jumps of `--cascade N` have their branch and period: two more columns
    let cascade = match by_eps {
        Some(list) => list
            .iter()
            .any(|e| e["jumps"].as_array().is_some_and(|js| has_branch(js))),
        None => has_branch(items(doc, "jumps")?),
    };
    let mut head = vec!["eps"];
    if cascade {
        head.extend(["branch", "period"]);
    }
    head.extend([
        "jump",
        "W",
        "p_a before",
        "p_a after",
        "lands at W",
        "period after",
        "contact",
    ]);
    let mut t = Table::new(&head);
    let mut notes = String::new();
    let mut add = |eps: &Value, list: &[Value], status: Option<&Value>| {
        if list.is_empty() {
            let mut row = vec![plain(eps)];
            if cascade {
                row.extend([String::new(), String::new()]);
            }
            row.push("none".into());
            t.push(row);
        }
        for j in list {
            let mut row = vec![plain(eps)];
            if cascade {
                row.extend([text(&j["branch"]), text(&j["period"])]);
            }
            row.extend([
                text(&j["kind"]),
                num(&j["omega"], 10),
                num(&j["p_a_before"], 6),
                num(&j["p_a_after"], 6),
                num(&j["omega_after"], 10),
                text(&j["period_after"]),
                change(&j["contact_before"], &j["contact_after"]),
            ]);
            t.push(row);
        }
        if let Some(e) = status.filter(|e| e["status"] != "completed") {
            let _ = writeln!(notes, "eps = {}: {}", plain(eps), stop(e));
        }
    };
    match by_eps {
        Some(list) => {
            for e in list {
                add(&e["eps"], items(e, "jumps")?, Some(e));
            }
        }
        None => add(&doc["params"]["mesh"]["eps"], items(doc, "jumps")?, None),
    }
    let what = format!(
        "jumps in W from {} to {}",
        plain(&doc["from"]),
        plain(&doc["to"])
    );
    Ok(header(doc, &what) + &t.render() + &notes)
}

/// Whether jumps are those of a cascade (they name their branch).
fn has_branch(jumps: &[Value]) -> bool {
    jumps.iter().any(|j| j.get("branch").is_some())
}

pub(super) fn floquet_map(doc: &Value) -> Result<String, DocError> {
    let xp = field(doc, "x_param")?.as_str().ok_or(DocError("x_param"))?;
    let yp = field(doc, "y_param")?.as_str().ok_or(DocError("y_param"))?;
    let (xs, ys) = (items_named(doc, xp)?, items_named(doc, yp)?);
    let radii: Vec<f64> = items(doc, "spectral_radius")?
        .iter()
        .filter_map(Value::as_array)
        .flatten()
        .filter_map(Value::as_f64)
        .collect();
    let (lo, hi) = radii
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    let ends = |v: &[Value]| match (v.first(), v.last()) {
        (Some(a), Some(b)) => format!("{}..{}", plain(a), plain(b)),
        _ => "-".into(),
    };
    let mut s = header(
        doc,
        &format!(
            "Floquet map over {xp} {} ({} points) x {yp} {} ({} points)",
            ends(xs),
            xs.len(),
            ends(ys),
            ys.len()
        ),
    );
    let _ = writeln!(
        s,
        "spectral radius {}..{} over the grid (above 1: unstable)",
        num(&Value::from(lo), 6),
        num(&Value::from(hi), 6)
    );
    let bounds = items(doc, "boundaries")?;
    if bounds.is_empty() {
        s.push_str("no tongue boundaries traced\n");
        return Ok(s);
    }
    let mut t = Table::new(&["tongue", "kind", "test", "order", "points", "closed"]);
    for b in bounds {
        t.push(vec![
            text(&b["tongue"]),
            text(&b["kind"]),
            text(&b["test"]),
            text(&b["order"]),
            b["points"].as_array().map_or(0, Vec::len).to_string(),
            text(&b["closed"]),
        ]);
    }
    Ok(s + &t.render())
}

pub(super) fn chart(doc: &Value) -> Result<String, DocError> {
    let (x, y) = (field(doc, "x")?, field(doc, "y")?);
    let axis = |a: &Value| {
        format!(
            "{} {}..{} ({} points)",
            text(&a["name"]),
            plain(&a["from"]),
            plain(&a["to"]),
            text(&a["n"])
        )
    };
    let mut s = header(doc, &format!("regime chart over {} x {}", axis(x), axis(y)));
    s.push_str(&failure(doc));
    let mut regimes: BTreeMap<(String, String, String), usize> = BTreeMap::new();
    for row in items(doc, "rows")? {
        for c in items(row, "cells")? {
            let p = &c["periodicity"];
            let periodicity = match p.get("k") {
                Some(k) => format!("period {}", text(k)),
                None => text(&p["kind"]),
            };
            let multi = match &c["multi_valued"] {
                Value::Bool(true) => "multi-valued",
                Value::Bool(false) => "single-valued",
                _ => "undecided",
            };
            *regimes
                .entry((text(&c["contact"]), periodicity, multi.into()))
                .or_default() += 1;
        }
    }
    let mut t = Table::new(&["contact", "periodicity", "values", "cells"]);
    for ((c, p, m), n) in &regimes {
        t.push(vec![c.clone(), p.clone(), m.clone(), n.to_string()]);
    }
    s.push_str(&t.render());
    let Some(set) = doc.get("curves").filter(|c| !c.is_null()) else {
        s.push_str("no curves (not traced)\n");
        return Ok(s);
    };
    let (xn, yn) = (text(&x["name"]), text(&y["name"]));
    let mut t = Table::new(&["curve", "kind", "period", "points", "from", "to", "ends"]);
    let at = |p: Option<&Value>| match p {
        Some(p) => format!("({}, {})", num(&p[0], 6), num(&p[1], 6)),
        None => "-".into(),
    };
    for (id, c) in items(set, "curves")?.iter().enumerate() {
        let pts = items(c, "points")?;
        let ends: Vec<String> = items(c, "ends")?.iter().map(|e| text(&e["end"])).collect();
        t.push(vec![
            id.to_string(),
            text(&c["kind"]),
            text(&c["period"]),
            pts.len().to_string(),
            at(pts.first()),
            at(pts.last()),
            ends.join(", "),
        ]);
    }
    let _ = writeln!(s, "\ncurves in ({xn}, {yn}):");
    s.push_str(&t.render());
    let codim2 = items(set, "codim2")?;
    if !codim2.is_empty() {
        let mut t = Table::new(&["codimension-two point", "curve", &xn, &yn]);
        for p in codim2 {
            t.push(vec![
                text(&p["kind"]),
                text(&p["curve"]),
                num(&p["x"], 8),
                num(&p["y"], 8),
            ]);
        }
        s.push('\n');
        s.push_str(&t.render());
    }
    for line in items(set, "status")? {
        let _ = writeln!(s, "note: {}", text(line));
    }
    Ok(s)
}

/// `basins`: the attractors with their basin fractions.
pub(super) fn basins(doc: &Value) -> Result<String, DocError> {
    let (x, y) = (field(doc, "x")?, field(doc, "y")?);
    let what = format!(
        "basins at W = {}, {} x {} starts in ({}, {})",
        plain(field(doc, "omega")?),
        text(&x["n"]),
        text(&y["n"]),
        text(&x["name"]),
        text(&y["name"])
    );
    let mut s = header(doc, &what);
    if doc["status"] == "failed" {
        let _ = writeln!(s, "FAILED: {}", text(&doc["failure"]));
    }
    let Some(attractors) = doc.get("attractors").and_then(Value::as_array) else {
        s.push_str("a shard: the attractors are grouped by `geardyn merge`\n");
        return Ok(s);
    };
    let mut t = Table::new(&[
        "attractor",
        "status",
        "period",
        "contact",
        "p_a",
        "p_m",
        "confirmed",
        "fraction",
    ]);
    for (k, a) in attractors.iter().enumerate() {
        t.push(vec![
            (k + 1).to_string(),
            text(&a["status"]),
            period(a),
            text(&a["contact"]),
            num(&a["p_a"], 6),
            num(&a["p_m"], 6),
            text(&a["confirmed"]),
            format!("{:.1}%", 100.0 * a["fraction"].as_f64().unwrap_or(f64::NAN)),
        ]);
    }
    Ok(s + &t.render())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn columns_align_numbers_right_and_words_left() {
        let mut t = Table::new(&["kind", "W"]);
        t.push(vec!["fold".into(), "0.75".into()]);
        t.push(vec!["grazing".into(), "10.5".into()]);
        assert_eq!(
            t.render(),
            "kind        W\n-------  ----\nfold     0.75\ngrazing  10.5\n"
        );
    }

    #[test]
    fn numbers_keep_their_decimals_or_go_scientific() {
        assert_eq!(num(&json!(0.7561953713076924), 10), "0.7561953713");
        assert_eq!(num(&json!(3), 6), "3");
        assert_eq!(num(&json!(1.5e-12), 6), "1.500e-12");
        assert_eq!(num(&json!(null), 6), "-");
        assert_eq!(change(&json!("a"), &json!("a")), "a");
        assert_eq!(change(&json!(true), &json!(false)), "true -> false");
    }
}
