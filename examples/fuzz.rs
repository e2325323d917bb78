//! The fuzz harness of `tests/fuzz.rs` at any size:
//! `cargo run --release --example fuzz -- 1000000` (default: the test's case count).
//! Prints the count of each outcome, the time, and each class of broken cases with its
//! first input; exits 1 if there is any.

#[path = "../tests/fuzz.rs"]
mod fuzz;

fn main() -> std::process::ExitCode {
    let cases = match std::env::args().nth(1).map(|a| a.parse::<u32>()) {
        None => fuzz::CI_CASES,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("usage: fuzz [CASES], CASES a whole number > 0");
            return std::process::ExitCode::from(2);
        }
    };
    let start = std::time::Instant::now();
    let report = fuzz::fuzz(cases, true);
    println!(
        "{cases} cases in {:.1} s: {:?}",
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
