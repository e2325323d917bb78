//! `geardyn basins`: shard + merge equals the single run byte for byte (the attractors
//! are grouped from the whole grid), the window picked from the branch holds the
//! branch's stable orbits, and bad input exits 2 naming the flag.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn geardyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(args)
        .output()
        .expect("the geardyn binary runs")
}

fn fig04() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/paper/fig04.json")
        .display()
        .to_string()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geardyn-basins-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir.join(name)
}

fn ok(out: &Output) -> Vec<u8> {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout.clone()
}

/// Exit 2 with one line naming `needle`.
fn bad(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err:?} lacks {needle:?}");
}

#[test]
fn basins_shards_merge_to_the_unsharded_bytes() {
    let case = fig04();
    let base = [
        "basins",
        &case,
        "--set",
        "eps=0.2",
        "--omega",
        "0.7",
        "--x",
        "p:0:1.9",
        "--y",
        "dp:-0.2:0.35",
        "--grid",
        "9:7",
    ];
    let whole = ok(&geardyn(&base));
    let v: Value = serde_json::from_slice(&whole).expect("JSON");
    assert_eq!(v["schema"]["name"], "geardyn.basins");
    let attractors = v["attractors"].as_array().expect("attractors");
    assert_eq!(attractors.len(), 2, "{attractors:?}");
    let sum: f64 = attractors
        .iter()
        .map(|a| a["fraction"].as_f64().unwrap())
        .sum();
    assert!((sum - 1.0).abs() < 1e-12);
    let mut paths = Vec::new();
    for k in 1..=3 {
        let path = scratch(&format!("basins-{k}of3.json"))
            .display()
            .to_string();
        let spec = format!("{k}/3");
        let mut args: Vec<&str> = base.to_vec();
        args.extend(["--shard", &spec, "--out", &path]);
        ok(&geardyn(&args));
        let s: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert!(s["attractors"].is_null(), "a shard does not group");
        paths.push(path);
    }
    let svg = scratch("merged.svg").display().to_string();
    let mut args = vec!["merge", "--svg", svg.as_str()];
    args.extend(paths.iter().rev().map(String::as_str));
    let merged = ok(&geardyn(&args));
    assert!(merged == whole, "merged basins differ from the single run");
    let text = std::fs::read_to_string(&svg).expect("svg written");
    assert!(text.contains("<svg") && text.contains("period 1"), "legend");
    // a shard missing: refused
    bad(
        &geardyn(&["merge", &paths[0], &paths[2]]),
        "shard 2/3 is missing",
    );
}

#[test]
fn default_window_holds_the_stable_orbits_of_the_branch() {
    let case = fig04();
    let out = ok(&geardyn(&[
        "basins", &case, "--set", "eps=0.2", "--omega", "0.7", "--grid", "5:5",
    ]));
    let v: Value = serde_json::from_slice(&out).expect("JSON");
    assert_eq!(v["options"]["window"], "branch");
    let orbits = v["branch_orbits"].as_array().expect("branch orbits");
    let stable: Vec<&Value> = orbits.iter().filter(|o| o["stable"] == true).collect();
    assert_eq!(stable.len(), 2, "{orbits:?}");
    let (x, y) = (&v["x"], &v["y"]);
    assert_eq!(x["name"], "p");
    assert_eq!(y["name"], "dp");
    for o in &stable {
        let s = o["state"].as_array().unwrap();
        for (ax, c) in [(x, 0), (y, 1)] {
            let val = s[c].as_f64().unwrap();
            assert!(
                ax["from"].as_f64().unwrap() < val && val < ax["to"].as_f64().unwrap(),
                "{val} outside {ax}"
            );
        }
    }
    assert_eq!(x["n"], 5);
}

#[test]
fn bad_basins_input_exits_2_naming_the_flag() {
    let case = fig04();
    let run = |extra: &[&str]| {
        let mut args = vec!["basins", case.as_str(), "--omega", "0.7"];
        args.extend(extra);
        geardyn(&args)
    };
    bad(&run(&["--x", "q:0:1", "--y", "dp:0:1"]), "--x");
    bad(
        &run(&["--x", "q:0:1", "--y", "dp:0:1"]),
        "unknown coordinate `q`",
    );
    bad(&run(&["--x", "p:0:1", "--y", "dy1:0:1"]), "--y");
    bad(&run(&["--x", "p:1:1", "--y", "dp:0:1"]), "empty range");
    bad(&run(&["--x", "p:0:1", "--y", "dp:0.5:0.1"]), "--y");
    bad(
        &run(&["--x", "p:0:1", "--y", "dp:0:1", "--grid", "0:5"]),
        "--grid",
    );
    bad(
        &run(&["--x", "p:0:1", "--y", "dp:0:1", "--grid", "5"]),
        "--grid",
    );
    bad(&run(&["--x", "p:0:1", "--y", "p:0:1"]), "--x and --y");
    bad(&run(&["--x", "p:0:1"]), "--x and --y go together");
    bad(
        &run(&["--x", "p:0:1", "--y", "dp:0:1", "--shard", "4/3"]),
        "--shard",
    );
    let neg = geardyn(&["basins", &case, "--omega", "-1", "--grid", "3:3"]);
    bad(&neg, "--omega");
}

/// A march that fails is an error naming the grid point (exit 1), after the document
/// with `"status": "failed"` is written: from `p = dp = 1.7e308` the first cell's
/// propagation overflows (a state near 1e300 alone is marched down to an attractor).
#[test]
fn a_failing_grid_point_is_named() {
    let case = fig04();
    let path = scratch("failed.json").display().to_string();
    let out = geardyn(&[
        "basins",
        &case,
        "--omega",
        "0.7",
        "--x",
        "p:0:1.7e308",
        "--y",
        "dp:0:1.7e308",
        "--grid",
        "2:2",
        "--out",
        &path,
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("grid point (i = 1, j = 1) at p = 1.7e308, dp = 1.7e308")
            && err.contains("non-finite state"),
        "{err}"
    );
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["status"], "failed");
    assert!(v["attractors"].is_null());
}

/// The count in the axis (`NAME:FROM:TO:N`) sets the grid, as `chart`'s axes do, and the
/// document is the one `--grid NX:NY` gives.
#[test]
fn axis_counts_are_the_grid() {
    let case = crate::common::data("paper").join("fig04.json");
    let case = case.to_str().unwrap();
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_geardyn"))
            .args(["basins", case, "--set", "eps=0.2", "--omega", "0.7"])
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let counted = run(&["--x", "p:0.37:1.63:5", "--y", "dp:-0.06:0.22:4"]);
    let gridded = run(&[
        "--x",
        "p:0.37:1.63",
        "--y",
        "dp:-0.06:0.22",
        "--grid",
        "5:4",
    ]);
    assert!(
        counted == gridded,
        "the two syntaxes give different documents"
    );
    let v: serde_json::Value = serde_json::from_slice(&counted).unwrap();
    assert_eq!(v["grid"].as_array().map(Vec::len), Some(4));
    assert_eq!(v["grid"][0].as_array().map(Vec::len), Some(5));
}

/// The colours of the PNG's pixels, counted.
fn pixel_counts(png_bytes: &[u8]) -> std::collections::HashMap<[u8; 3], usize> {
    let decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("one frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let mut counts = std::collections::HashMap::new();
    for px in buf[..info.buffer_size()].chunks_exact(3) {
        *counts.entry([px[0], px[1], px[2]]).or_insert(0) += 1;
    }
    counts
}

#[test]
fn the_png_shades_each_basin_by_its_share_of_the_window() {
    let svg = scratch("map.svg");
    let s = svg.display().to_string();
    let case = fig04();
    let json = ok(&geardyn(&[
        "basins", &case, "--set", "eps=0.2", "--omega", "0.7", "--grid", "9:9", "--svg", &s,
        "--png",
    ]));
    let doc: Value = serde_json::from_slice(&json).expect("JSON");
    let bytes = std::fs::read(svg.with_extension("png")).expect("the PNG beside the SVG");
    assert!(std::fs::read_to_string(&svg)
        .expect("the SVG")
        .starts_with("<svg"));
    // the light shades of the first two attractor colours (the basins' fill)
    let light = |c: [f64; 3]| c.map(|v| (v + 0.45 * (255.0 - v)) as u8);
    let shades = [light([31.0, 119.0, 180.0]), light([255.0, 127.0, 14.0])];
    let counts = pixel_counts(&bytes);
    let px: Vec<f64> = shades
        .iter()
        .map(|c| *counts.get(c).unwrap_or(&0) as f64)
        .collect();
    // the area each attractor's cells cover: edge cells are cut in half
    let grid = doc["grid"].as_array().expect("grid");
    let (ny, nx) = (grid.len(), grid[0].as_array().expect("row").len());
    let w = |i: usize, n: usize| if i == 0 || i == n - 1 { 0.5 } else { 1.0 };
    let mut area = [0.0f64; 2];
    for (j, row) in grid.iter().enumerate() {
        for (i, k) in row.as_array().expect("row").iter().enumerate() {
            let k = k.as_u64().expect("index") as usize;
            if k < 2 {
                area[k] += w(i, nx) * w(j, ny);
            }
        }
    }
    assert_eq!(doc["attractors"].as_array().map(Vec::len), Some(2), "{doc}");
    assert!(px[0] > 1000.0 && px[1] > 1000.0, "{px:?}");
    let (drawn, expected) = (px[0] / (px[0] + px[1]), area[0] / (area[0] + area[1]));
    assert!(
        (drawn - expected).abs() < 0.02,
        "share of basin 1 in the PNG {drawn}, in the grid {expected}"
    );
    // --svg FILE.png: the same PNG alone
    let alone = scratch("alone.png");
    let a = alone.display().to_string();
    ok(&geardyn(&[
        "basins", &case, "--set", "eps=0.2", "--omega", "0.7", "--grid", "9:9", "--svg", &a,
    ]));
    assert_eq!(std::fs::read(&alone).expect("the PNG"), bytes);
}
