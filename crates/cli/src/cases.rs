//! The shipped cases (every file of `data/paper`, `data/experiments` and
//! `data/systems`), built into the binary so that `geardyn paper 4` and
//! `geardyn simulate fig04` work from any folder, and the resolution of a case
//! argument: a file if one exists at that path, else a built-in name. Physical-unit
//! cases are converted to dimensionless ones here, as `paper` does
//! (`geardyn_model::physical`).

use crate::error::{CliError, CliResult};
use geardyn_model::physical::{Conversion, PhysicalCase};
use geardyn_model::{read_limited, show, Case, ModelError, CASE_FILE_MAX_BYTES};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// `(name, JSON text)` of every shipped case: `paper/fig04`, `paper/kappa-quarter/fig10`,
/// `experiments/kubo`, ...
pub(crate) const BUILTIN: &[(&str, &str)] = &include!("../../../data/builtin.rs");

/// The schema name of physical-unit case files.
const PHYSICAL_SCHEMA: &str = "geardyn.physical/1";

/// The W a physical case is converted at (a command sets its own with `--set omega`).
const PHYSICAL_W: f64 = 1.0;

/// The built-in case of `name`: its full name (`paper/fig04`), the same without the
/// folder (`fig04`, `kubo`, `kappa-quarter/fig10`), with or without `.json` and a
/// leading `data/` (so `data/paper/fig04.json` works outside the checkout too).
pub(crate) fn builtin(name: &str) -> Option<(&'static str, &'static str)> {
    let n = name.trim();
    let n = n.strip_suffix(".json").unwrap_or(n);
    let n = n.strip_prefix("./").unwrap_or(n);
    let n = n.strip_prefix("data/").unwrap_or(n);
    BUILTIN
        .iter()
        .copied()
        .find(|(full, _)| *full == n || full.split_once('/').is_some_and(|(_, short)| short == n))
}

/// The built-in names, short form, comma-separated (for messages).
pub(crate) fn names() -> String {
    BUILTIN
        .iter()
        .map(|(full, _)| full.split_once('/').map_or(*full, |(_, s)| s))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A case argument's text and the name shown in messages: the file at `arg` if there is
/// one, else the built-in case of that name.
///
/// # Errors
/// Neither a readable file nor a built-in name: the read error and the built-in names.
pub(crate) fn read(arg: &Path) -> CliResult<(String, String)> {
    let shown = arg.display().to_string();
    let io = |e: std::io::Error| ModelError::Io {
        path: shown.clone(),
        source: Arc::new(e),
    };
    let missing = match std::fs::symlink_metadata(arg) {
        Ok(_) => {
            let text = read_limited(arg, CASE_FILE_MAX_BYTES).map_err(io)?;
            return Ok((shown, text));
        }
        Err(e) => e,
    };
    if let Some((name, text)) = arg.to_str().and_then(builtin) {
        return Ok((format!("built-in case {name}"), text.to_string()));
    }
    let err = CliError::from(io(missing));
    Err(CliError::BadInput(format!(
        "{}; nor is it the name of a built-in case: {} (`geardyn cases` lists them)",
        err.message(),
        names()
    )))
}

/// Whether `text` is a physical-unit case (its schema, or a `source` and no `params`).
fn is_physical(text: &str) -> bool {
    match serde_json::from_str::<serde_json::Value>(text) {
        Ok(serde_json::Value::Object(m)) => {
            m.get("schema").and_then(|s| s.as_str()) == Some(PHYSICAL_SCHEMA)
                || (m.contains_key("source") && !m.contains_key("params"))
        }
        _ => false,
    }
}

/// How a physical case became dimensionless: written into the output of every command
/// run on one, and said on stderr.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Physical {
    /// Where the numbers are from.
    pub source: String,
    /// What was done.
    pub note: String,
    /// The conversion (eq. 2c–e, 3b–3o): omega_n, b_c, m_c1 and every derived quantity.
    pub conversion: Conversion,
}

/// A physical case from its text.
fn physical_case(shown: &str, text: &str) -> CliResult<PhysicalCase> {
    let pc: PhysicalCase = serde_json::from_str(text).map_err(|e| ModelError::Parse {
        path: shown.to_string(),
        reason: e.to_string(),
    })?;
    pc.validate()?;
    Ok(pc)
}

/// The physical case at `arg` (a file or a built-in name), for `paper 15`-`19`.
///
/// # Errors
/// As [`read`]; a case that is not in physical units.
pub(crate) fn load_physical(arg: &Path) -> CliResult<PhysicalCase> {
    let (shown, text) = read(arg)?;
    if !is_physical(&text) {
        return Err(CliError::BadInput(format!(
            "{shown}: not a physical-unit case (schema {PHYSICAL_SCHEMA})"
        )));
    }
    physical_case(&shown, &text)
}

/// The case at `arg` (a file or a built-in name), dimensionless; a physical-unit case
/// converted at W = 1, with how.
///
/// # Errors
/// As [`read`], [`Case::from_json`], [`PhysicalCase::to_case`].
pub(crate) fn load(arg: &Path) -> CliResult<(Case, Option<Physical>)> {
    let (shown, text) = read(arg)?;
    if is_physical(&text) {
        let pc = physical_case(&shown, &text)?;
        let conversion = pc.convert()?;
        let case = pc.to_case(PHYSICAL_W)?;
        let note = format!(
            "physical case {} converted to dimensionless parameters: omega_n = {} rad/s, \
             b_c = {} m, m_c1 = {} kg; W = 1 is a mesh frequency of {} Hz ({} rpm of gear 1); \
             p is in units of b_c ({} um per unit); set W with --set omega=W",
            pc.name,
            show(conversion.omega_n),
            show(conversion.b_c),
            show(conversion.m_c1),
            show(conversion.mesh_frequency_hz(1.0)),
            show(conversion.speed_rpm(1.0)),
            show(conversion.micrometres(1.0)),
        );
        let physical = Physical {
            source: pc.source.clone(),
            note,
            conversion,
        };
        return Ok((case, Some(physical)));
    }
    let case = Case::from_json(&text).map_err(|e| match e {
        ModelError::Parse { reason, .. } => ModelError::Parse {
            path: shown,
            reason,
        },
        other => other,
    })?;
    Ok((case, None))
}

/// `geardyn cases`: every built-in case with its title, one a line.
pub(crate) fn list() -> CliResult<()> {
    let width = BUILTIN.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    let mut out = String::from(
        "Built-in cases (give the full name or the part after the first `/`; a file of\n\
         the same name in the current folder takes precedence):\n",
    );
    for (name, text) in BUILTIN {
        let title = serde_json::from_str::<serde_json::Value>(text)
            .ok()
            .and_then(|v| v.get("title").and_then(|t| t.as_str()).map(str::to_string))
            .unwrap_or_default();
        let kind = if is_physical(text) {
            " [physical units]"
        } else {
            ""
        };
        out.push_str(&format!("  {name:width$}  {title}{kind}\n"));
    }
    crate::output::write_stdout(out.as_bytes())
}
