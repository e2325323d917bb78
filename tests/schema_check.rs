//! Shared by the document tests (`formats`, `formats_figures`): the
//! binary, the shipped cases, and a JSON Schema validator for the keywords of
//! docs/schema/ (draft 2020-12) that refuses any other keyword, so a schema can never
//! say more than is checked.

use serde_json::{Map, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn geardyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(args)
        .output()
        .expect("the geardyn binary runs")
}

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub fn case(name: &str) -> String {
    root().join("data/paper").join(name).display().to_string()
}

pub fn stdout_ok(args: &[&str]) -> String {
    let out = geardyn(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

pub fn json_of(args: &[&str]) -> Value {
    serde_json::from_str(&stdout_ok(args)).expect("JSON")
}

pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geardyn-formats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir.join(name)
}

// ---- a JSON Schema validator for the keywords of docs/schema/ ----

/// Every error of `v` against `s` (`root` resolves `$ref: #/$defs/NAME`).
pub fn validate(root: &Value, s: &Value, v: &Value, at: &str, errs: &mut Vec<String>) {
    let Some(s) = s.as_object() else {
        errs.push(format!("{at}: the schema is not an object"));
        return;
    };
    const KNOWN: &[&str] = &[
        "$schema",
        "$defs",
        "$ref",
        "title",
        "description",
        "type",
        "properties",
        "required",
        "additionalProperties",
        "minProperties",
        "items",
        "minItems",
        "maxItems",
        "enum",
        "const",
        "oneOf",
    ];
    if let Some(k) = s.keys().find(|k| !KNOWN.contains(&k.as_str())) {
        errs.push(format!(
            "{at}: keyword `{k}` is not implemented by this validator"
        ));
        return;
    }
    if let Some(r) = s.get("$ref") {
        let name = r.as_str().and_then(|r| r.strip_prefix("#/$defs/"));
        match name.and_then(|n| root["$defs"].get(n)) {
            Some(def) => validate(root, def, v, at, errs),
            None => errs.push(format!("{at}: unresolved $ref {r}")),
        }
    }
    if let Some(Value::Array(branches)) = s.get("oneOf") {
        let mut failed = Vec::new();
        for (k, b) in branches.iter().enumerate() {
            let mut e = Vec::new();
            validate(root, b, v, &format!("{at} (oneOf {k})"), &mut e);
            if !e.is_empty() {
                failed.push(e);
            }
        }
        let matched = branches.len() - failed.len();
        if matched != 1 {
            errs.push(format!("{at}: {matched} branches of oneOf match, not 1"));
            // the errors of the closest branch say why
            if let Some(e) = failed
                .iter()
                .min_by_key(|e| e.len())
                .filter(|_| matched == 0)
            {
                errs.extend(e.iter().cloned());
            }
        }
    }
    if let Some(t) = s.get("type") {
        let types: Vec<&str> = match t {
            Value::String(t) => vec![t.as_str()],
            Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        let is = |t: &str| match t {
            "null" => v.is_null(),
            "boolean" => v.is_boolean(),
            "string" => v.is_string(),
            "number" => v.is_number(),
            "integer" => v.is_i64() || v.is_u64(),
            "array" => v.is_array(),
            "object" => v.is_object(),
            _ => false,
        };
        if !types.iter().any(|t| is(t)) {
            errs.push(format!("{at}: {v} is not of type {t}"));
            return;
        }
    }
    if let Some(c) = s.get("const") {
        if c != v {
            errs.push(format!("{at}: {v} is not {c}"));
        }
    }
    if let Some(Value::Array(allowed)) = s.get("enum") {
        if !allowed.contains(v) {
            errs.push(format!("{at}: {v} is not one of {allowed:?}"));
        }
    }
    if let Value::Object(o) = v {
        object(root, s, o, at, errs);
    }
    if let Value::Array(list) = v {
        let n = list.len() as u64;
        if s.get("minItems")
            .and_then(Value::as_u64)
            .is_some_and(|m| n < m)
        {
            errs.push(format!("{at}: {n} items, fewer than minItems"));
        }
        if s.get("maxItems")
            .and_then(Value::as_u64)
            .is_some_and(|m| n > m)
        {
            errs.push(format!("{at}: {n} items, more than maxItems"));
        }
        if let Some(item) = s.get("items") {
            for (k, x) in list.iter().enumerate() {
                validate(root, item, x, &format!("{at}[{k}]"), errs);
            }
        }
    }
}

fn object(
    root: &Value,
    s: &Map<String, Value>,
    o: &Map<String, Value>,
    at: &str,
    errs: &mut Vec<String>,
) {
    for r in s
        .get("required")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
    {
        if let Some(r) = r.as_str().filter(|r| !o.contains_key(*r)) {
            errs.push(format!("{at}: missing required `{r}`"));
        }
    }
    if let Some(m) = s.get("minProperties").and_then(Value::as_u64) {
        if (o.len() as u64) < m {
            errs.push(format!("{at}: {} properties, fewer than {m}", o.len()));
        }
    }
    let props = s.get("properties").and_then(Value::as_object);
    for (k, x) in o {
        let path = format!("{at}.{k}");
        match (props.and_then(|p| p.get(k)), s.get("additionalProperties")) {
            (Some(p), _) => validate(root, p, x, &path, errs),
            (None, Some(Value::Bool(false))) => errs.push(format!("{path}: not allowed")),
            (None, Some(extra)) if extra.is_object() => validate(root, extra, x, &path, errs),
            (None, _) => {}
        }
    }
}

pub fn schema(name: &str) -> Value {
    let path = root()
        .join("docs/schema")
        .join(format!("{name}.schema.json"));
    let text = std::fs::read_to_string(&path).expect("the schema file reads");
    serde_json::from_str(&text).expect("the schema is JSON")
}

pub fn errors(schema: &Value, doc: &Value) -> Vec<String> {
    let mut errs = Vec::new();
    validate(schema, schema, doc, "$", &mut errs);
    errs
}

/// A named edit of a document that must make it invalid.
pub type Edit<'a> = (&'a str, &'a dyn Fn(&mut Value));

/// `doc` is valid, and each edit makes it invalid.
pub fn assert_schema(name: &str, doc: &Value, edits: &[Edit]) {
    let s = schema(name);
    let errs = errors(&s, doc);
    assert!(
        errs.is_empty(),
        "{name}: a real document is invalid: {errs:?}"
    );
    for (what, edit) in edits {
        let mut bad = doc.clone();
        edit(&mut bad);
        assert_ne!(&bad, doc, "{name}: the edit `{what}` changed nothing");
        assert!(
            !errors(&s, &bad).is_empty(),
            "{name}: the document with {what} still validates"
        );
    }
}

pub fn remove(v: &mut Value, key: &str) {
    v.as_object_mut().expect("object").remove(key);
}

pub fn rename(v: &mut Value, from: &str, to: &str) {
    let o = v.as_object_mut().expect("object");
    let x = o.remove(from).expect("the field exists");
    o.insert(to.into(), x);
}
