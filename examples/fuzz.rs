//! The fuzz harness of `tests/fuzz.rs` at any size:
//! `cargo run --release --example fuzz -- 1000000` (default: the test's case count);
//! `-- 1000000 budget` caps each accepted case's engine work (`BUDGET`);
//! `-- 1000000 budget 600` stops after 600 s and says how many cases ran.
//! Prints the count of each outcome, the time, and each class of broken cases with its
//! first input; exits 1 if there is any.

#[path = "../tests/fuzz.rs"]
mod fuzz;

/// The cap of `budget`: 512 cells per period, 4 periods to a steady state.
const BUDGET: fuzz::Budget = fuzz::Budget {
    max_cells: 512,
    max_periods: 4,
};

fn main() -> std::process::ExitCode {
    let usage = || {
        eprintln!("usage: fuzz [CASES [budget|full [SECONDS]]], CASES a whole number > 0");
        std::process::ExitCode::from(2)
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cases = match args.first().map(|a| a.parse::<u32>()) {
        None => fuzz::CI_CASES,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => return usage(),
    };
    let budget = match args.get(1).map(String::as_str) {
        None => None,
        Some("budget") => Some(BUDGET),
        Some("full") => None,
        Some(_) => return usage(),
    };
    let start = std::time::Instant::now();
    let until = match args.get(2).map(|a| a.parse::<u64>()) {
        None => None,
        Some(Ok(s)) => Some(start + std::time::Duration::from_secs(s)),
        Some(Err(_)) => return usage(),
    };
    let report = fuzz::fuzz(cases, true, budget, until);
    println!(
        "{} of {cases} cases in {:.1} s (budget {budget:?}): {:?}",
        report.ran,
        start.elapsed().as_secs_f64(),
        report.counts
    );
    for (n, first) in report.broken.values() {
        println!("broken: {n} cases, first: {first}");
    }
    if report.broken.is_empty() {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::FAILURE
    }
}
