//! `geardyn floquet-map`: stability map of the linear time-varying system.

use super::{setup, Solver};
use crate::args::FloquetMapArgs;
use crate::output::{write_json, InputError, Schema};
use geardyn_model::Params;
use geardyn_stability::{floquet_map, Axis, FloquetMap, MapOptions};
use serde::Serialize;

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

fn map_fields(map: &FloquetMap) -> anyhow::Result<serde_json::Map<String, serde_json::Value>> {
    match serde_json::to_value(map)? {
        serde_json::Value::Object(mut fields) => {
            fields.remove("schema");
            Ok(fields)
        }
        _ => Err(anyhow::anyhow!("a Floquet map serializes to a JSON object")),
    }
}

/// `NAME:FROM:TO:N`, or `FROM:TO:N` with the default name.
fn axis(
    named: Option<&str>,
    short: Option<&str>,
    name: &str,
    default: &str,
) -> Result<Axis, InputError> {
    let bad = |e: geardyn_stability::StabilityError| InputError(e.to_string());
    match (named, short) {
        (Some(_), Some(_)) => Err(InputError(format!(
            "give the {name} axis once (--{name} or --x/--y)"
        ))),
        (Some(spec), None) => {
            let (n, rest) = spec
                .split_once(':')
                .ok_or_else(|| InputError(format!("axis {spec:?}: expected NAME:FROM:TO:N")))?;
            Axis::parse(n, rest).map_err(bad)
        }
        (None, Some(spec)) => Axis::parse(name, spec).map_err(bad),
        (None, None) => Axis::parse(name, default).map_err(bad),
    }
}

pub(crate) fn run(a: &FloquetMapArgs) -> anyhow::Result<()> {
    let (case, solver) = setup(&a.common)?;
    let x = axis(a.x.as_deref(), a.omega.as_deref(), "omega", "0.1:3:200")?;
    let y = axis(a.y.as_deref(), a.eps.as_deref(), "eps", "0:1:200")?;
    for ax in [&x, &y] {
        ax.validate().map_err(|e| InputError(e.to_string()))?;
        case.params
            .get(&ax.name)
            .map_err(|e| InputError(e.to_string()))?;
    }
    let opts = MapOptions {
        boundaries: !a.no_boundaries,
        ..MapOptions::default()
    };
    let map = floquet_map(&case.params, &x, &y, &opts).map_err(|e| match e {
        geardyn_stability::StabilityError::Model(m) => anyhow::Error::new(m),
        other => match other {
            geardyn_stability::StabilityError::BadValue { .. }
            | geardyn_stability::StabilityError::SameParameter { .. }
            | geardyn_stability::StabilityError::InvalidOption { .. }
            | geardyn_stability::StabilityError::InvalidRegion { .. } => {
                InputError(other.to_string()).into()
            }
            e => anyhow::Error::new(e),
        },
    })?;
    if let Some(path) = &a.svg {
        let svg = geardyn_stability::heat_map_svg(&map, 900, 600)?;
        std::fs::write(path, svg)
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", path.display()))?;
    }
    let doc = MapDoc {
        schema: Schema {
            name: "geardyn.floquet_map",
            version: 1,
        },
        case: &case.name,
        model: case.model,
        params: &case.params,
        solver: &solver,
        options: &opts,
        map: map_fields(&map)?,
    };
    write_json(&doc, a.common.out.as_deref())
}
