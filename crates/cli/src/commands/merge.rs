//! `geardyn merge`: join the shard outputs of one sharded `chart`, `floquet-map`,
//! `sweep` or `basins` run into the document a single run writes (for a Floquet map, the boundaries
//! are traced here, and for a basin map the attractors are grouped here: they need the
//! whole grid). The shards must belong together: the same schema,
//! and every field but `shard` and the computed parts equal (case, params, solver,
//! options, axes), the same N, every K of 1..=N exactly once, each `ok`. A shard is
//! never trusted: its header is checked against the limits the command line enforces
//! (grid sizes, shard numbers, parameter rules, solver options) before any of its sizes
//! is used, and the cells it holds must be exactly its share.

use super::basins::{BasinsDoc, BASINS_SCHEMA};
use super::chart::{ChartDoc, CHART_SCHEMA, CHART_VERSION};
use super::floquet_map::{self, MapShardDoc, MAP_DOC_SCHEMA, MAP_DOC_VERSION};
use super::sweep::{SweepDoc, SWEEP_SCHEMA};
use super::Solver;
use crate::args::MergeArgs;
use crate::error::{CliError, CliResult};
use crate::output::{check_output, DefaultFormat, Emit};
use crate::shard::Shard;
use geardyn_analysis::regime::MAX_GRID_POINTS;
use geardyn_model::Model;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Largest shard file read, in bytes (a shard of the largest chart or map grid fits).
const SHARD_MAX_BYTES: u64 = 256 << 20;

/// One shard file, parsed.
struct ShardFile {
    path: PathBuf,
    doc: Value,
    shard: Shard,
}

fn read(path: &Path) -> CliResult<Value> {
    let text = geardyn_model::read_limited(path, SHARD_MAX_BYTES)
        .map_err(|e| CliError::BadInput(format!("merge: cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text)
        .map_err(|e| CliError::BadInput(format!("merge: {}: not JSON: {e}", path.display())))
}

fn schema_of(v: &Value) -> String {
    match &v["schema"] {
        // a case file's schema is one string
        Value::String(s) => s.clone(),
        s => format!("{}/{}", s["name"].as_str().unwrap_or("?"), s["version"]),
    }
}

/// Check that the files are the shards 1..=N of one run, each valid on its own first (see
/// [`recheck`]; `axes` are its axis fields); `parts` are the fields a shard computes
/// (excluded from the comparison).
fn check(files: Vec<(PathBuf, Value)>, parts: &[&str], axes: &[&str]) -> CliResult<Vec<ShardFile>> {
    let mut out: Vec<ShardFile> = Vec::new();
    for (path, doc) in files {
        let shard: Shard = serde_json::from_value(doc["shard"].clone()).map_err(|_| {
            CliError::BadInput(format!(
                "merge: {}: not a shard (no \"shard\": {{\"k\", \"n\"}}: written without --shard)",
                path.display()
            ))
        })?;
        shard.check().map_err(|why| {
            CliError::BadInput(format!("merge: {}: field `shard`: {why}", path.display()))
        })?;
        if doc["status"] != "ok" {
            return Err(CliError::BadInput(format!(
                "merge: {}: shard {}/{} has status {} (failure: {}); rerun it",
                path.display(),
                shard.k,
                shard.n,
                doc["status"],
                doc["failure"]
            )));
        }
        let f = ShardFile { path, doc, shard };
        recheck(&f, axes)?;
        out.push(f);
    }
    let envelope = |v: &Value| {
        let mut e = v.clone();
        if let Some(o) = e.as_object_mut() {
            o.remove("shard");
            for p in parts {
                o.remove(*p);
            }
        }
        e
    };
    let first = &out[0];
    let e0 = envelope(&first.doc);
    for f in &out[1..] {
        if f.shard.n != first.shard.n {
            return Err(CliError::BadInput(format!(
                "merge: {} is shard {}/{} but {} is shard {}/{}: not one run",
                f.path.display(),
                f.shard.k,
                f.shard.n,
                first.path.display(),
                first.shard.k,
                first.shard.n
            )));
        }
        let e = envelope(&f.doc);
        if e != e0 {
            let key = e0
                .as_object()
                .and_then(|o| {
                    o.keys()
                        .find(|k| e.get(k.as_str()) != o.get(k.as_str()))
                        .cloned()
                })
                .or_else(|| {
                    e.as_object()
                        .and_then(|o| o.keys().find(|k| e0.get(k.as_str()).is_none()).cloned())
                })
                .unwrap_or_default();
            return Err(CliError::BadInput(format!(
                "merge: {} and {} differ in `{key}`: not shards of one run",
                first.path.display(),
                f.path.display()
            )));
        }
    }
    let n = first.shard.n;
    for k in 1..=n {
        let with: Vec<&ShardFile> = out.iter().filter(|f| f.shard.k == k).collect();
        match with.len() {
            0 => {
                return Err(CliError::BadInput(format!(
                    "merge: shard {k}/{n} is missing"
                )))
            }
            1 => {}
            _ => {
                return Err(CliError::BadInput(format!(
                    "merge: shard {k}/{n} is given twice ({}, {})",
                    with[0].path.display(),
                    with[1].path.display()
                )))
            }
        }
    }
    out.sort_by_key(|f| f.shard.k);
    Ok(out)
}

/// An error naming the file and the field of a shard.
fn bad_field(f: &ShardFile, field: &str, why: impl std::fmt::Display) -> CliError {
    CliError::BadInput(format!(
        "merge: {}: field `{field}`: {why}",
        f.path.display()
    ))
}

/// Re-check what the command line checked when the run started: the parameters, the
/// solver options, and the axes or grid of the schema. `axes` are the axis fields.
fn recheck(f: &ShardFile, axes: &[&str]) -> CliResult<()> {
    let params: Model =
        serde_json::from_value(f.doc["params"].clone()).map_err(|e| bad_field(f, "params", e))?;
    params.validate().map_err(|e| bad_field(f, "params", e))?;
    let solver: Solver =
        serde_json::from_value(f.doc["solver"].clone()).map_err(|e| bad_field(f, "solver", e))?;
    solver
        .flow
        .validate()
        .map_err(|e| bad_field(f, "solver.flow", e))?;
    solver
        .steady
        .validate()
        .map_err(|e| bad_field(f, "solver.steady", e))?;
    if schema_of(&f.doc) == format!("{SWEEP_SCHEMA}/1") {
        sweep_points(f)?;
    }
    for axis in axes {
        let a = &f.doc[*axis];
        let name = a["name"].as_str().unwrap_or("");
        params
            .get(name)
            .map_err(|e| bad_field(f, &format!("{axis}.name"), e))?;
        let (from, to) = (a["from"].as_f64(), a["to"].as_f64());
        let ok =
            matches!((from, to), (Some(x), Some(y)) if x.is_finite() && y.is_finite() && x < y);
        if !ok {
            return Err(bad_field(f, axis, "needs finite numbers `from` < `to`"));
        }
        let n = a["n"].as_u64().unwrap_or(0);
        if !(2..=MAX_GRID_POINTS.max(geardyn_stability::MAX_AXIS_POINTS) as u64).contains(&n) {
            return Err(bad_field(
                f,
                &format!("{axis}.n"),
                format!("{n} points is outside the limits of the command line"),
            ));
        }
    }
    Ok(())
}

/// The number of points of a sweep shard's grid, checked as `sweep` checks it.
fn sweep_points(f: &ShardFile) -> CliResult<usize> {
    let g = &f.doc["grid"];
    let [from, to, step] = ["from", "to", "step"].map(|k| g[k].as_f64().unwrap_or(f64::NAN));
    // the count in floating point first: a tiny step must not wrap it
    if step > 0.0 && (to - from) / step > 1e6 {
        return Err(bad_field(
            f,
            "grid",
            format!(
                "step {} gives more than 10^6 points",
                geardyn_model::show(step)
            ),
        ));
    }
    Ok(geardyn_analysis::sweep::grid(from, to, step)
        .map_err(|e| bad_field(f, "grid", e))?
        .len())
}

fn typed<T: serde::de::DeserializeOwned>(f: &ShardFile) -> CliResult<T> {
    serde_json::from_value(f.doc.clone()).map_err(|e| {
        CliError::BadInput(format!(
            "merge: {}: not a {} document: {e}",
            f.path.display(),
            schema_of(&f.doc)
        ))
    })
}

fn merge_chart(shards: &[ShardFile]) -> CliResult<ChartDoc> {
    let mut docs: Vec<ChartDoc> = shards.iter().map(typed).collect::<Result<_, _>>()?;
    for (f, d) in shards.iter().zip(&docs) {
        for (axis, n) in [("x", d.x.n), ("y", d.y.n)] {
            if n > MAX_GRID_POINTS {
                return Err(bad_field(
                    f,
                    &format!("{axis}.n"),
                    format!("{n} points: at most {MAX_GRID_POINTS} per axis"),
                ));
            }
        }
        if let Some(r) = d.rows.iter().find(|r| r.cells.len() != d.x.n) {
            return Err(bad_field(
                f,
                &format!("rows[j = {}].cells", r.j),
                format!("{} cells, expected x.n = {}", r.cells.len(), d.x.n),
            ));
        }
        let want = f.shard.units(d.y.n);
        let got: Vec<usize> = d.rows.iter().map(|r| r.j).collect();
        if got != want {
            return Err(CliError::BadInput(format!(
                "merge: {}: shard {}/{} holds rows {got:?}, expected {want:?}",
                f.path.display(),
                f.shard.k,
                f.shard.n
            )));
        }
        if f.shard.k > 1 && d.curves.is_some() {
            return Err(CliError::BadInput(format!(
                "merge: {}: only shard 1 traces the curves",
                f.path.display()
            )));
        }
    }
    let mut merged = docs.remove(0);
    for d in docs {
        merged.rows.extend(d.rows);
    }
    merged.rows.sort_by_key(|r| r.j);
    merged.shard = None;
    Ok(merged)
}

fn merge_basins(shards: &[ShardFile]) -> CliResult<BasinsDoc> {
    let mut docs: Vec<BasinsDoc> = shards.iter().map(typed).collect::<Result<_, _>>()?;
    for (f, d) in shards.iter().zip(&docs) {
        let dof = geardyn_model::GearSystem::new(&d.params)
            .map_err(|e| bad_field(f, "params", e))?
            .dof();
        for (axis, ax) in [("x", &d.x), ("y", &d.y)] {
            ax.validate(axis, MAX_GRID_POINTS)
                .map_err(|e| bad_field(f, axis, e))?;
            if geardyn_analysis::basins::coordinate_index(dof, &ax.name).is_none() {
                return Err(bad_field(
                    f,
                    &format!("{axis}.name"),
                    format!("`{}` is no coordinate of the {dof}-DOF state", ax.name),
                ));
            }
        }
        if d.params.omega() != d.omega {
            return Err(bad_field(f, "omega", "differs from the omega of params"));
        }
        let n = 2 * dof;
        for r in &d.rows {
            if r.points.len() != d.x.n {
                return Err(bad_field(
                    f,
                    &format!("rows[j = {}].points", r.j),
                    format!("{} points, expected x.n = {}", r.points.len(), d.x.n),
                ));
            }
            let periods = |p: &geardyn_analysis::basins::BasinPoint| match p.periodicity {
                geardyn_flow::Periodicity::Periodic { period } => period,
                geardyn_flow::Periodicity::NotPeriodic => 1,
            };
            if let Some(i) = r
                .points
                .iter()
                .position(|p| p.orbit.len() != periods(p) || p.orbit.iter().any(|s| s.len() != n))
            {
                return Err(bad_field(
                    f,
                    &format!("rows[j = {}].points[{i}].orbit", r.j),
                    format!("expected one state of {n} numbers per period"),
                ));
            }
        }
        let want = f.shard.units(d.y.n);
        let got: Vec<usize> = d.rows.iter().map(|r| r.j).collect();
        if got != want {
            return Err(CliError::BadInput(format!(
                "merge: {}: shard {}/{} holds rows {got:?}, expected {want:?}",
                f.path.display(),
                f.shard.k,
                f.shard.n
            )));
        }
        if d.attractors.is_some() || d.grid.is_some() {
            return Err(CliError::BadInput(format!(
                "merge: {}: a shard holds no attractors (merge groups them)",
                f.path.display()
            )));
        }
    }
    let mut merged = docs.remove(0);
    for d in docs {
        merged.rows.extend(d.rows);
    }
    merged.rows.sort_by_key(|r| r.j);
    merged.shard = None;
    merged.group()?;
    Ok(merged)
}

fn map_shards(shards: &[ShardFile]) -> CliResult<Vec<MapShardDoc>> {
    let docs: Vec<MapShardDoc> = shards.iter().map(typed).collect::<Result<_, _>>()?;
    for (f, d) in shards.iter().zip(&docs) {
        for (field, axis) in [("x_axis", &d.x_axis), ("y_axis", &d.y_axis)] {
            axis.validate(field, geardyn_stability::MAX_AXIS_POINTS)
                .map_err(|e| bad_field(f, field, e))?;
        }
        d.options
            .validate()
            .map_err(|e| bad_field(f, "options", e))?;
        let ny = d.y_axis.n;
        if let Some(l) = d
            .lines
            .iter()
            .find(|l| l.radius.len() != ny || l.g.len() != ny)
        {
            return Err(bad_field(
                f,
                &format!("lines[i = {}]", l.i),
                format!(
                    "{} radii and {} test values, expected y_axis.n = {ny} of each",
                    l.radius.len(),
                    l.g.len()
                ),
            ));
        }
        let want = f.shard.units(d.x_axis.n);
        let got: Vec<usize> = d.lines.iter().map(|l| l.i).collect();
        if got != want {
            return Err(CliError::BadInput(format!(
                "merge: {}: shard {}/{} holds x lines {got:?}, expected {want:?}",
                f.path.display(),
                f.shard.k,
                f.shard.n
            )));
        }
    }
    Ok(docs)
}

fn merge_sweep(shards: &[ShardFile]) -> CliResult<SweepDoc> {
    let mut docs: Vec<SweepDoc> = shards.iter().map(typed).collect::<Result<_, _>>()?;
    let (mut up, mut down) = (None, None);
    for (f, d) in shards.iter().zip(&docs) {
        let points = sweep_points(f)?;
        for (name, list) in [("up", &d.up), ("down", &d.down)] {
            if !list.is_empty() && list.len() != points {
                return Err(bad_field(
                    f,
                    name,
                    format!("{} points, expected the grid's {points}", list.len()),
                ));
            }
        }
        for (name, list, slot) in [("up", &d.up, &mut up), ("down", &d.down, &mut down)] {
            if list.is_empty() {
                continue;
            }
            if let Some(k) = slot.replace(f.shard.k) {
                return Err(CliError::BadInput(format!(
                    "merge: the {name} sweep is in shard {k} and in shard {} ({}): not one run",
                    f.shard.k,
                    f.path.display()
                )));
            }
        }
    }
    let mut merged = docs.remove(0);
    for d in docs {
        merged.up.extend(d.up);
        merged.down.extend(d.down);
    }
    merged.shard = None;
    Ok(merged)
}

pub(crate) fn run(a: &MergeArgs) -> CliResult<()> {
    let emit = Emit::new(a.out.as_deref(), a.format, a.compact, DefaultFormat::Json)?;
    let inputs: Vec<&Path> = a.files.iter().map(PathBuf::as_path).collect();
    if let Some(out) = &a.out {
        check_output("--out", out, &inputs)?;
    }
    crate::render::check_picture(a.svg.as_deref(), a.png, a.out.as_deref(), &inputs)?;
    let files: Vec<(PathBuf, Value)> = a
        .files
        .iter()
        .map(|p| Ok((p.clone(), read(p)?)))
        .collect::<CliResult<_>>()?;
    let schema = schema_of(&files[0].1);
    if let Some((p, v)) = files.iter().find(|(_, v)| schema_of(v) != schema) {
        return Err(CliError::BadInput(format!(
            "merge: {} is {} but {} is {schema}: not shards of one run",
            p.display(),
            schema_of(v),
            files[0].0.display()
        )));
    }
    if a.svg.is_some() && schema == format!("{SWEEP_SCHEMA}/1") {
        return Err(CliError::BadInput(format!(
            "merge --svg: a sweep has no SVG (charts and Floquet maps do), not {schema}"
        )));
    }
    match schema.as_str() {
        s if s == format!("{CHART_SCHEMA}/{CHART_VERSION}") => {
            let doc = merge_chart(&check(files, &["rows", "curves"], &["x", "y"])?)?;
            emit.write(&doc)?;
            match &a.svg {
                Some(path) => crate::render::chart::write_svg(&doc, path, a.png),
                None => Ok(()),
            }
        }
        s if s == format!("{MAP_DOC_SCHEMA}/{MAP_DOC_VERSION}") => {
            let docs = map_shards(&check(files, &["lines"], &["x_axis", "y_axis"])?)?;
            floquet_map::merge(docs, a.svg.as_deref(), a.png, &emit)
        }
        s if s == format!("{BASINS_SCHEMA}/1") => {
            let doc = merge_basins(&check(files, &["rows", "attractors", "grid"], &[])?)?;
            emit.write(&doc)?;
            match &a.svg {
                Some(path) => crate::render::basins::write_svg(&doc, path, a.png),
                None => Ok(()),
            }
        }
        s if s == format!("{SWEEP_SCHEMA}/1") => {
            let doc = merge_sweep(&check(files, &["up", "down"], &[])?)?;
            emit.write(&doc)
        }
        other => Err(CliError::BadInput(format!(
            "merge: {}: not a chart, floquet-map, sweep or basins output (schema {other}); merge joins shards of {CHART_SCHEMA}/{CHART_VERSION}, {MAP_DOC_SCHEMA}/{MAP_DOC_VERSION}, {SWEEP_SCHEMA}/1, {BASINS_SCHEMA}/1",
            a.files[0].display()
        ))),
    }
}
