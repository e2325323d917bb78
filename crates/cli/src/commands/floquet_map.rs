//! `geardyn floquet-map`: stability map of the linear time-varying system.

use super::{setup, Solver};
use crate::args::FloquetMapArgs;
use crate::error::{CliError, CliResult};
use crate::output::{write_json, Schema};
use crate::shard::{units, DocSchema, Shard};
use geardyn_analysis::floquet_map::{check_axes, floquet_map_from_lines, floquet_map_lines};
use geardyn_model::Params;
use geardyn_stability::{Axis, AxisError, FloquetMap, MapLine, MapOptions, MAX_AXIS_POINTS};
use serde::{Deserialize, Serialize};

/// Schema name of the Floquet map output.
pub(crate) const MAP_DOC_SCHEMA: &str = "geardyn.floquet_map";

/// A shard of a split map: the envelope of the whole map, the axes, and the x lines
/// (`x_i`, every `y_j`) this shard computed. `geardyn merge` assembles the lines and
/// traces the boundaries (they need the whole grid).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct MapShardDoc {
    pub schema: DocSchema,
    pub case: String,
    pub model: geardyn_model::ModelKind,
    pub params: Params,
    pub solver: Solver,
    pub options: MapOptions,
    pub x_axis: Axis,
    pub y_axis: Axis,
    pub shard: Shard,
    pub status: String,
    pub lines: Vec<MapLine>,
}

#[derive(Serialize)]
struct MapDoc<'a> {
    schema: Schema,
    case: &'a str,
    model: geardyn_model::ModelKind,
    params: &'a Params,
    solver: &'a Solver,
    options: &'a MapOptions,
    /// The map's fields without its own `schema`: the envelope's `schema` names the
    /// document (a flattened second `schema` key would duplicate it).
    #[serde(flatten)]
    map: serde_json::Map<String, serde_json::Value>,
}

fn map_fields(map: &FloquetMap) -> CliResult<serde_json::Map<String, serde_json::Value>> {
    match serde_json::to_value(map)? {
        serde_json::Value::Object(mut fields) => {
            fields.remove("schema");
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
    out: Option<&std::path::Path>,
) -> CliResult<()> {
    let map = floquet_map_from_lines(
        &shard.params,
        &shard.x_axis,
        &shard.y_axis,
        &shard.options,
        shard.lines,
    )?;
    let doc = MapDoc {
        schema: Schema {
            name: MAP_DOC_SCHEMA,
            version: 1,
        },
        case: &shard.case,
        model: shard.model,
        params: &shard.params,
        solver: &shard.solver,
        options: &shard.options,
        map: map_fields(&map)?,
    };
    write_json(&doc, out)?;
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
    out: Option<&std::path::Path>,
) -> CliResult<()> {
    let mut whole = shards.remove(0);
    for s in shards {
        whole.lines.extend(s.lines);
    }
    finish(whole, svg, png, out)
}

pub(crate) fn run(a: &FloquetMapArgs) -> CliResult<()> {
    let (case, solver) = setup(&a.common)?;
    if let Some(svg) = &a.svg {
        crate::output::check_svg(svg, a.common.out.as_deref(), &[&a.common.case])?;
    }
    crate::render::check_png(
        a.svg.as_deref(),
        a.png,
        a.common.out.as_deref(),
        &[&a.common.case],
    )?;
    let shard = Shard::from_arg(a.shard.as_deref())?;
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
    let lines = floquet_map_lines(&case.params, &x, &y, &opts, &units(shard, x.n))?;
    let doc = MapShardDoc {
        schema: DocSchema::new(MAP_DOC_SCHEMA, 1),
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
    };
    match shard {
        Some(_) => write_json(&doc, a.common.out.as_deref()),
        None => finish(doc, a.svg.as_deref(), a.png, a.common.out.as_deref()),
    }
}
