//! `geardyn floquet-map`: stability map of the linear time-varying system.

use super::{done, progress, setup, spinner, Solver};
use crate::args::FloquetMapArgs;
use crate::error::{CliError, CliResult};
use crate::output::{DefaultFormat, Emit, Schema};
use crate::shard::{units, DocSchema, Shard};
use geardyn_analysis::floquet_map::{check_axes, floquet_map_from_lines, floquet_map_lines};
use geardyn_model::Model;
use geardyn_stability::{Axis, AxisError, FloquetMap, MapLine, MapOptions, MAX_AXIS_POINTS};
use serde::{Deserialize, Serialize};

/// Schema name of the Floquet map output.
pub(crate) const MAP_DOC_SCHEMA: &str = "geardyn.floquet_map";

/// Version of the Floquet map output and its shards (2: the map's `settings`, a copy of
/// `options`, left out).
pub(crate) const MAP_DOC_VERSION: u32 = 2;

/// A shard of a split map: the envelope of the whole map, the axes, and the x lines
/// (`x_i`, every `y_j`) this shard computed. `geardyn merge` assembles the lines and
/// traces the boundaries (they need the whole grid).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct MapShardDoc {
    pub schema: DocSchema,
    pub case: String,
    pub model: geardyn_model::ModelKind,
    pub params: Model,
    pub solver: Solver,
    pub options: MapOptions,
    pub x_axis: Axis,
    pub y_axis: Axis,
    pub shard: Shard,
    pub status: String,
    pub lines: Vec<MapLine>,
    /// How a physical-unit case was made dimensionless.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub physical: Option<crate::cases::Physical>,
}

#[derive(Serialize)]
struct MapDoc<'a> {
    schema: Schema,
    case: &'a str,
    model: geardyn_model::ModelKind,
    params: &'a Model,
    solver: &'a Solver,
    options: &'a MapOptions,
    /// The map's fields without its own `schema` and `settings`: the envelope's
    /// `schema` names the document and `options` holds the settings (flattened, they
    /// would say both twice).
    #[serde(flatten)]
    map: serde_json::Map<String, serde_json::Value>,
    /// How a physical-unit case was made dimensionless.
    #[serde(skip_serializing_if = "Option::is_none")]
    physical: Option<&'a crate::cases::Physical>,
}

fn map_fields(map: &FloquetMap) -> CliResult<serde_json::Map<String, serde_json::Value>> {
    match serde_json::to_value(map)? {
        serde_json::Value::Object(mut fields) => {
            fields.remove("schema");
            fields.remove("settings");
            Ok(fields)
        }
        _ => Err(CliError::Serialize(serde::ser::Error::custom(
            "a Floquet map serializes to a JSON object",
        ))),
    }
}

/// `--x NAME:FROM:TO:N`, or `--omega FROM:TO:N` with the default name.
fn axis(
    named: Option<&str>,
    short: Option<&str>,
    (xy, name): (&str, &str),
    default: &str,
) -> CliResult<Axis> {
    let bad = |e: AxisError| CliError::BadInput(e.to_string());
    let flag = format!("--{name}");
    match (named, short) {
        (Some(_), Some(_)) => Err(CliError::BadInput(format!(
            "give the {name} axis once (--{name} or --{xy})"
        ))),
        (Some(spec), None) => Axis::parse(&format!("--{xy}"), spec, MAX_AXIS_POINTS).map_err(bad),
        (None, Some(spec)) => Axis::parse_range(&flag, name, spec, MAX_AXIS_POINTS).map_err(bad),
        (None, None) => Axis::parse_range(&flag, name, default, MAX_AXIS_POINTS).map_err(bad),
    }
}

/// The whole map's document, and its SVG if asked for.
fn finish(
    shard: MapShardDoc,
    svg: Option<&std::path::Path>,
    png: bool,
    emit: &Emit,
) -> CliResult<()> {
    let bar = shard
        .options
        .boundaries
        .then(|| spinner("floquet-map: tracing the tongue boundaries"))
        .flatten();
    let map = floquet_map_from_lines(
        &shard.params,
        &shard.x_axis,
        &shard.y_axis,
        &shard.options,
        shard.lines,
    );
    done(bar);
    let map = map?;
    let doc = MapDoc {
        schema: Schema {
            name: MAP_DOC_SCHEMA,
            version: MAP_DOC_VERSION,
        },
        case: &shard.case,
        model: shard.model,
        params: &shard.params,
        solver: &shard.solver,
        options: &shard.options,
        map: map_fields(&map)?,
        physical: shard.physical.as_ref(),
    };
    emit.write(&doc)?;
    match svg {
        Some(path) => crate::render::floquet_map::write_heat_map(&map, path, png),
        None => Ok(()),
    }
}

/// Merge the shards (checked to belong together, sorted by K) into the whole map.
pub(crate) fn merge(
    mut shards: Vec<MapShardDoc>,
    svg: Option<&std::path::Path>,
    png: bool,
    emit: &Emit,
) -> CliResult<()> {
    let mut whole = shards.remove(0);
    for s in shards {
        whole.lines.extend(s.lines);
    }
    finish(whole, svg, png, emit)
}

pub(crate) fn run(a: &FloquetMapArgs) -> CliResult<()> {
    let emit = Emit::of(&a.common, DefaultFormat::Json)?;
    let (case, solver, physical) = setup(&a.common, None)?;
    crate::render::check_picture(
        a.svg.as_deref(),
        a.png,
        a.common.out.as_deref(),
        &[&a.common.case],
    )?;
    let shard = Shard::from_arg(a.shard.as_deref())?;
    emit.json_only_for_shards(shard.is_some())?;
    if a.svg.is_some() && shard.is_some_and(|s| s.n > 1) {
        return Err(CliError::BadInput(
            "--svg with --shard: a shard holds part of the grid; draw the SVG with `geardyn merge --svg`"
                .into(),
        ));
    }
    let x = axis(
        a.x.as_deref(),
        a.omega.as_deref(),
        ("x", "omega"),
        "0.1:3:200",
    )?;
    let y = axis(a.y.as_deref(), a.eps.as_deref(), ("y", "eps"), "0:1:200")?;
    for ax in [&x, &y] {
        case.params
            .get(&ax.name)
            .map_err(|e| CliError::BadInput(e.to_string()))?;
    }
    let flag = |named: &Option<String>, xy: &str, short: &str| {
        if named.is_some() {
            format!("--{xy}")
        } else {
            format!("--{short}")
        }
    };
    check_axes(
        &case.params,
        [
            (&flag(&a.x, "x", "omega"), &x),
            (&flag(&a.y, "y", "eps"), &y),
        ],
    )?;
    let opts = MapOptions {
        boundaries: !a.no_boundaries,
        ..MapOptions::default()
    };
    let todo = units(shard, x.n);
    let bar = progress("floquet-map", todo.len() as u64, "grid lines (x values)");
    let lines = match &bar {
        None => floquet_map_lines(&case.params, &x, &y, &opts, &todo)?,
        Some(b) => {
            // in chunks, to advance the bar: every line is computed on its own, so the
            // lines are the same
            let chunk = (2 * rayon::current_num_threads()).max(todo.len() / 50);
            let mut lines = Vec::with_capacity(todo.len());
            for part in todo.chunks(chunk) {
                lines.extend(floquet_map_lines(&case.params, &x, &y, &opts, part)?);
                b.inc(part.len() as u64);
            }
            lines
        }
    };
    done(bar);
    let doc = MapShardDoc {
        schema: DocSchema::new(MAP_DOC_SCHEMA, MAP_DOC_VERSION),
        case: case.name.clone(),
        model: case.model,
        params: case.params.clone(),
        solver,
        options: opts,
        x_axis: x,
        y_axis: y,
        shard: shard.unwrap_or(Shard { k: 1, n: 1 }),
        status: "ok".into(),
        lines,
        physical,
    };
    match shard {
        Some(_) => emit.write(&doc),
        None => finish(doc, a.svg.as_deref(), a.png, &emit),
    }
}
