//! The fuzz harness of `tests/fuzz.rs` at any size:
//! `cargo run --release --example fuzz -- 1000000` (default: the test's case count).
//! Prints the count of each outcome and the time; exits 1 on the first broken case.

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
    match fuzz::fuzz(cases) {
        Ok(counts) => {
            println!(
                "{cases} cases in {:.1} s: {counts:?}",
                start.elapsed().as_secs_f64()
            );
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!(
                "broken case after {:.1} s: {e}",
                start.elapsed().as_secs_f64()
            );
            std::process::ExitCode::FAILURE
        }
    }
}
