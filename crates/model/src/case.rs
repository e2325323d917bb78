//! Case files: a model, its dimensionless parameters, and the figure it reproduces.

use crate::gearbox::Gearbox;
use crate::model::Model;
use crate::params::Params;
use crate::ModelError;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// Schema name of case files.
pub const CASE_SCHEMA: &str = "geardyn.case/1";

/// Which model of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// 1-DOF gear pair, eq. (4)–(6), (12), (13).
    GearPair,
    /// 3-DOF geared rotor-bearing system, eq. (3a).
    RotorBearing,
    /// A user-defined geared system (`params` is a [`Gearbox`]).
    Gearbox,
}

/// The figure of the paper a case reproduces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Figure {
    /// Figure number in the paper.
    pub number: u32,
    /// The eps values drawn in the figure (the case's `params.mesh.eps` is the default).
    pub eps_values: Vec<f64>,
    /// The W range of the figure's horizontal axis.
    pub omega_range: [f64; 2],
    /// What the figure plots, e.g. ["p_a", "p_m"].
    pub plots: Vec<String>,
}

/// A case file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// `geardyn.case/1`.
    #[serde(default)]
    pub schema: Option<String>,
    /// Short name, e.g. `fig04`.
    pub name: String,
    /// One line on what the case is.
    #[serde(default)]
    pub title: String,
    /// The model.
    pub model: ModelKind,
    /// Dimensionless parameters.
    pub params: Model,
    /// The figure it reproduces, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub figure: Option<Figure>,
    /// The W range the case is meant for, `[from, to]`, when it has no figure: the
    /// default `--from`/`--to` of branch, jumps and sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega_range: Option<[f64; 2]>,
    /// Free text: sources and assumptions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
}

/// The case file as read, with the parameters of the model it names (so a parse error
/// keeps its line, column and field).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseFile<P> {
    #[serde(default)]
    schema: Option<String>,
    name: String,
    #[serde(default)]
    title: String,
    model: ModelKind,
    params: P,
    #[serde(default)]
    figure: Option<Figure>,
    #[serde(default)]
    omega_range: Option<[f64; 2]>,
    #[serde(default)]
    notes: Option<String>,
}

/// Just the model kind, read first to choose the parameters' type.
#[derive(Deserialize)]
struct KindOnly {
    model: ModelKind,
}

impl<P> CaseFile<P> {
    fn into_case(self, params: impl FnOnce(P) -> Model) -> Case {
        Case {
            schema: self.schema,
            name: self.name,
            title: self.title,
            model: self.model,
            params: params(self.params),
            figure: self.figure,
            omega_range: self.omega_range,
            notes: self.notes,
        }
    }
}

impl Case {
    /// Read, parse and validate a case file.
    ///
    /// # Errors
    /// [`ModelError::Io`], [`ModelError::Parse`] (names the missing/unknown field, with
    /// line and column), [`ModelError::InvalidField`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let (shown, text) = read_text(path.as_ref())?;
        Self::from_json(&text).map_err(|e| match e {
            ModelError::Parse { reason, .. } => ModelError::Parse {
                path: shown,
                reason,
            },
            other => other,
        })
    }

    /// Parse and validate a case from JSON text.
    ///
    /// # Errors
    /// As [`Case::load`].
    pub fn from_json(text: &str) -> Result<Self, ModelError> {
        let parse = |reason: String| ModelError::Parse {
            path: "<text>".into(),
            reason,
        };
        match text.trim_start().chars().next() {
            None => {
                return Err(parse(
                    "the file is empty; a case file is a JSON object".into(),
                ))
            }
            Some('{') => {}
            Some(_) => {
                return Err(parse(
                    "not a JSON object: a case file starts with `{`".into(),
                ))
            }
        }
        let fail = |e: serde_json::Error| parse(describe(text, &e));
        // a missing or unknown `model` is reported by the full parse below
        let kind = serde_json::from_str::<KindOnly>(text).map(|k| k.model);
        let case = match kind {
            Ok(ModelKind::GearPair | ModelKind::RotorBearing) | Err(_) => {
                serde_json::from_str::<CaseFile<Params>>(text)
                    .map_err(fail)?
                    .into_case(Model::Paper)
            }
            Ok(ModelKind::Gearbox) => serde_json::from_str::<CaseFile<Gearbox>>(text)
                .map_err(fail)?
                .into_case(Model::from),
        };
        case.validate()?;
        Ok(case)
    }

    /// Check the schema name, the model against its parameters, and every parameter.
    ///
    /// # Errors
    /// [`ModelError::InvalidField`].
    pub fn validate(&self) -> Result<(), ModelError> {
        if let Some(s) = &self.schema {
            if s != CASE_SCHEMA {
                return Err(ModelError::InvalidField {
                    field: "schema".into(),
                    value: s.escape_debug().to_string(),
                    rule: format!("must be {CASE_SCHEMA}"),
                });
            }
        }
        let ranges = [
            (
                "figure.omega_range",
                self.figure.as_ref().map(|f| f.omega_range),
            ),
            ("omega_range", self.omega_range),
        ];
        for (field, range) in ranges {
            let Some([a, b]) = range else { continue };
            if !(a.is_finite() && b.is_finite() && 0.0 < a && a < b) {
                return Err(ModelError::InvalidField {
                    field: field.into(),
                    value: format!("[{}, {}]", crate::error::show(a), crate::error::show(b)),
                    rule: "must be [from, to] with 0 < from < to".into(),
                });
            }
        }
        if self.figure.is_some() && self.omega_range.is_some() {
            return Err(ModelError::InvalidField {
                field: "omega_range".into(),
                value: "present".into(),
                rule: "a case with a figure takes its range from figure.omega_range".into(),
            });
        }
        let paper = match (&self.params, self.model) {
            (Model::Paper(p), ModelKind::GearPair | ModelKind::RotorBearing) => p,
            (Model::Gearbox(g), ModelKind::Gearbox) => {
                if self.figure.is_some() {
                    return Err(ModelError::InvalidField {
                        field: "figure".into(),
                        value: "present".into(),
                        rule: "figures belong to the paper's cases; a gearbox case has none".into(),
                    });
                }
                return g.validate();
            }
            (m, kind) => {
                return Err(ModelError::InvalidField {
                    field: "model".into(),
                    value: format!("{kind:?}"),
                    rule: format!("does not match the parameters (a {} case)", m.model_name()),
                })
            }
        };
        match (self.model, paper.bearings.is_some()) {
            (ModelKind::GearPair, true) => {
                return Err(ModelError::InvalidField {
                    field: "params.bearings".into(),
                    value: "present".into(),
                    rule: "only the rotor_bearing model has bearings".into(),
                })
            }
            (ModelKind::RotorBearing, false) => {
                return Err(ModelError::InvalidField {
                    field: "params.bearings".into(),
                    value: "missing".into(),
                    rule: "the rotor_bearing model needs its bearing parameters".into(),
                })
            }
            _ => {}
        }
        self.params.validate()?;
        // with valid parameters, only the eps rules can fail at another eps
        for (i, e) in self
            .figure
            .iter()
            .flat_map(|f| f.eps_values.iter().enumerate())
        {
            let mut p = paper.clone();
            p.mesh.eps = *e;
            if let Err(ModelError::InvalidField { rule, .. }) = p.validate() {
                return Err(ModelError::InvalidField {
                    field: format!("figure.eps_values[{i}]"),
                    value: crate::error::show(*e),
                    rule: format!("each figure eps must be a valid eps: {rule}"),
                });
            }
        }
        Ok(())
    }

    /// The W range of the case: its figure's, else its `omega_range`.
    pub fn default_omega_range(&self) -> Option<[f64; 2]> {
        self.figure
            .as_ref()
            .map(|f| f.omega_range)
            .or(self.omega_range)
    }

    /// Apply `--set NAME=VALUE` overrides, then validate again.
    ///
    /// # Errors
    /// Unknown names, or a value that breaks a rule.
    pub fn apply_sets(&mut self, sets: &[(String, f64)]) -> Result<(), ModelError> {
        let sets: Vec<(&str, f64)> = sets.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        self.params.set_checked(&sets)?;
        self.validate()
    }
}

/// Largest case file read, in bytes (the shipped ones are a few kB).
pub const CASE_FILE_MAX_BYTES: u64 = 4 << 20;

/// The text of a file, with the path as shown in messages.
pub(crate) fn read_text(path: &Path) -> Result<(String, String), ModelError> {
    let shown = path.display().to_string();
    let text = read_limited(path, CASE_FILE_MAX_BYTES).map_err(|e| ModelError::Io {
        path: shown.clone(),
        source: Arc::new(e),
    })?;
    Ok((shown, text))
}

/// Read a regular file of at most `limit` bytes as UTF-8 text.
///
/// Directories, devices (`/dev/zero`), FIFOs and sockets are refused before they are
/// opened (opening a FIFO would block, reading a device might never end); a file longer
/// than `limit` is refused after reading `limit + 1` bytes.
///
/// # Errors
/// The I/O error, or one of kind `InvalidInput` (not a regular file, too big) or
/// `InvalidData` (not UTF-8) saying why.
pub fn read_limited(path: &Path, limit: u64) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    let kind = meta.file_type();
    if !kind.is_file() {
        let what = if kind.is_dir() {
            "is a directory"
        } else {
            "is not a regular file (a device, FIFO or socket)"
        };
        return Err(Error::new(ErrorKind::InvalidInput, what));
    }
    let too_big = || {
        Error::new(
            ErrorKind::InvalidInput,
            format!("larger than the limit of {} MiB", limit >> 20),
        )
    };
    if meta.len() > limit {
        return Err(too_big());
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    // it may have grown since
    if bytes.len() as u64 > limit {
        return Err(too_big());
    }
    String::from_utf8(bytes)
        .map_err(|_| Error::new(ErrorKind::InvalidData, "stream did not contain valid UTF-8"))
}

/// A serde_json error with the dotted path of the field it happened in (e.g.
/// `params.mesh.eps`), found by scanning the text up to the error position.
fn describe(text: &str, e: &serde_json::Error) -> String {
    let mut msg = e.to_string();
    let path = json_path_at(text, e.line(), e.column());
    if !path.is_empty() {
        msg = format!("field `{path}`: {msg}");
    }
    let rest = text
        .lines()
        .nth(e.line().saturating_sub(1))
        .and_then(|l| l.get(e.column().saturating_sub(1)..))
        .unwrap_or("")
        .trim_start();
    if ["NaN", "Infinity", "-Infinity", "inf", "-inf", "nan"]
        .iter()
        .any(|w| rest.starts_with(w))
    {
        msg.push_str(" (JSON has no NaN or Infinity: every number must be finite)");
    }
    // one line: keys and values from the file may hold control characters
    msg.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// The path of the innermost object key or array element open at 1-based `line`,
/// `column` of `text` (`""` at the top level).
fn json_path_at(text: &str, line: usize, column: usize) -> String {
    enum Frame {
        Object { key: Option<String>, want_key: bool },
        Array(usize),
    }
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    let end = (start + column).min(text.len());
    let bytes = &text.as_bytes()[..end];
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'{' => stack.push(Frame::Object {
                key: None,
                want_key: true,
            }),
            b'[' => stack.push(Frame::Array(0)),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Frame::Array(n)) => *n += 1,
                Some(Frame::Object { key, want_key }) => {
                    *key = None;
                    *want_key = true;
                }
                None => {}
            },
            b':' => {
                if let Some(Frame::Object { want_key, .. }) = stack.last_mut() {
                    *want_key = false;
                }
            }
            b'"' => {
                let from = i + 1;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                // an unterminated string is where the error is, not a key
                if let (
                    Some(Frame::Object {
                        key,
                        want_key: true,
                    }),
                    true,
                ) = (stack.last_mut(), i < bytes.len())
                {
                    let to = i.min(bytes.len());
                    *key = Some(String::from_utf8_lossy(&bytes[from..to]).into_owned());
                }
            }
            _ => {}
        }
        i += 1;
    }
    let mut path = String::new();
    for f in &stack {
        match f {
            Frame::Object { key: Some(k), .. } => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Frame::Object { key: None, .. } => {}
            Frame::Array(n) => path.push_str(&format!("[{n}]")),
        }
    }
    path
}
