//! One module per subcommand; shared setup: the arguments become one validated
//! [`RunConfig`] (case with overrides, solver settings, axes) before any work.

pub(crate) mod basins;
mod branch;
pub(crate) mod chart;
mod floquet_map;
mod merge;
mod paper;
mod simulate;
mod sweep;

use crate::args::{Cli, Command, CommonArgs, MagnusArg, SteadyArgs};
use crate::cases::Physical;
use crate::error::{CliError, CliResult};
use geardyn_analysis::sweep::grid;
use geardyn_flow::{FlowOptions, MagnusOrder, SteadyOptions};
use geardyn_model::{show, Case};

/// The solver settings of a run, validated and echoed into every output.
pub(crate) use geardyn_analysis::Solver;

/// Run a parsed command line.
///
/// # Errors
/// Input errors (exit 2) and solver failures (exit 1).
pub fn run(cli: Cli) -> CliResult<()> {
    threads(cli.threads)?;
    QUIET.store(cli.quiet, std::sync::atomic::Ordering::Relaxed);
    match cli.command {
        Command::Simulate(a) => simulate::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Branch(a) => branch::run_branch(&a),
        Command::Jumps(a) => branch::run_jumps(&a),
        Command::FloquetMap(a) => floquet_map::run(&a),
        Command::Paper(a) => paper::run(&a),
        Command::Chart(a) => chart::run(&a),
        Command::Basins(a) => basins::run(&a),
        Command::Merge(a) => merge::run(&a),
        Command::Cases => crate::cases::list(),
    }
}

/// Build rayon's global pool with `--threads N` (without it rayon takes
/// `RAYON_NUM_THREADS`, else every core): every parallel part of every crate runs on it.
fn threads(n: Option<usize>) -> CliResult<()> {
    let Some(n) = n else { return Ok(()) };
    if !(1..=1024).contains(&n) {
        return Err(CliError::BadInput(format!(
            "--threads {n}: must be between 1 and 1024"
        )));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| CliError::BadInput(format!("--threads {n}: {e}")))
}

/// Parse `NAME=VALUE` pairs.
fn parse_sets(sets: &[String]) -> CliResult<Vec<(String, f64)>> {
    sets.iter()
        .map(|s| {
            let (k, v) = s
                .split_once('=')
                .filter(|(k, _)| !k.trim().is_empty())
                .ok_or_else(|| CliError::BadInput(format!("--set {s:?}: expected NAME=VALUE")))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| CliError::BadInput(format!("--set {k}: {v:?} is not a number")))?;
            Ok((k.trim().to_string(), v))
        })
        .collect()
}

/// An axis `NAME:FROM:TO:N` (or `NAME:FROM:TO`, the count then from elsewhere) of
/// `flag`, the one axis syntax of `chart`, `basins` and `floquet-map --x/--y`: the name
/// as written (the caller checks it), `FROM < TO` finite, `N` a grid count.
/// `example` completes the message of a malformed spec.
pub(crate) fn parse_axis_spec(
    flag: &str,
    spec: &str,
    example: &str,
) -> CliResult<(String, f64, f64, Option<usize>)> {
    let bad = |why: String| CliError::BadInput(format!("{flag} {spec:?}: {why}"));
    let parts: Vec<&str> = spec.split(':').collect();
    if !(3..=4).contains(&parts.len()) {
        return Err(bad(format!(
            "expected NAME:FROM:TO:N or NAME:FROM:TO, e.g. {example}"
        )));
    }
    let num = |s: &str| -> CliResult<f64> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| bad(format!("{:?} is not a number", s.trim())))
    };
    let (from, to) = (num(parts[1])?, num(parts[2])?);
    if !(from.is_finite() && to.is_finite()) {
        return Err(bad("FROM and TO must be finite".into()));
    }
    if from >= to {
        return Err(bad(format!(
            "empty range: FROM = {from} must be < TO = {to}"
        )));
    }
    let n = parts
        .get(3)
        .map(|s| grid_count(s, "N").map_err(bad))
        .transpose()?;
    Ok((parts[0].trim().to_string(), from, to, n))
}

/// A grid point count (`which` names it in the message): 2 to `MAX_GRID_POINTS`.
pub(crate) fn grid_count(s: &str, which: &str) -> Result<usize, String> {
    let max = geardyn_analysis::regime::MAX_GRID_POINTS;
    let v: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("{which} must be a whole number"))?;
    if !(2..=max).contains(&v) {
        return Err(format!("{which} = {v} must be between 2 and {max}"));
    }
    Ok(v)
}

/// `NX:NY` of `--grid` (`example` completes the message of a malformed spec).
pub(crate) fn parse_grid_spec(spec: &str, example: &str) -> CliResult<(usize, usize)> {
    let bad = |why: &str| CliError::BadInput(format!("--grid {spec:?}: {why}"));
    let (a, b) = spec
        .split_once(':')
        .ok_or_else(|| bad(&format!("expected NX:NY, e.g. {example}")))?;
    let n = |s: &str, which: &str| grid_count(s, which).map_err(|why| bad(&why));
    Ok((n(a, "NX")?, n(b, "NY")?))
}

/// One validated run: the case with `--set` applied and the solver settings.
pub(crate) struct RunConfig {
    /// The case.
    pub case: Case,
    /// Engine and steady-state settings.
    pub solver: Solver,
    /// How a physical-unit case was made dimensionless (`None` for a dimensionless one).
    pub physical: Option<Physical>,
}

impl RunConfig {
    /// Load the case (a file or a built-in name; a physical case converted), apply
    /// `--set`, build the validated solver settings (`steady`: the marching options of
    /// the commands that march; the defaults elsewhere).
    pub fn load(c: &CommonArgs, steady: Option<&SteadyArgs>) -> CliResult<Self> {
        if let Some(out) = &c.out {
            crate::output::check_output("--out", out, &[&c.case])?;
        }
        let (mut case, physical) = crate::cases::load(&c.case)?;
        case.apply_sets(&parse_sets(&c.sets)?)?;
        if let Some(p) = &physical {
            eprintln!("note: {}", p.note);
        }
        Ok(Self {
            case,
            solver: solver_of(c, steady)?,
            physical,
        })
    }

    /// [`RunConfig::load`] for a run that marches to steady states (needs damping).
    pub fn steady(c: &CommonArgs, steady: &SteadyArgs) -> CliResult<Self> {
        let cfg = Self::load(c, Some(steady))?;
        require_damping(&cfg.case)?;
        Ok(cfg)
    }

    /// The W axis `from, from + step, ..., to`; a bound not given is the figure's.
    pub fn omega_axis(
        &self,
        from: Option<f64>,
        to: Option<f64>,
        step: f64,
    ) -> CliResult<OmegaAxis> {
        let range = self.case.default_omega_range();
        let from = from.or(range.map(|r| r[0])).ok_or_else(|| {
            CliError::BadInput(
                "--from is required: the case has no omega_range (or figure.omega_range)".into(),
            )
        })?;
        let to = to.or(range.map(|r| r[1])).ok_or_else(|| {
            CliError::BadInput(
                "--to is required: the case has no omega_range (or figure.omega_range)".into(),
            )
        })?;
        let values = grid(from, to, step)?;
        // every value lies between the two ends: the ends obey the omega rule, so all do
        for (flag, v) in [("--from", from), ("--to", to)] {
            self.case
                .params
                .with("omega", v)
                .map_err(|e| CliError::BadInput(format!("{flag} {}: {e}", show(v))))?;
        }
        Ok(OmegaAxis {
            from,
            to,
            step,
            values,
        })
    }
}

/// A validated W axis of a sweep.
pub(crate) struct OmegaAxis {
    /// First W.
    pub from: f64,
    /// Last W (the last value is within rounding of it).
    pub to: f64,
    /// Step in W.
    pub step: f64,
    /// The values.
    pub values: Vec<f64>,
}

/// Load the case, apply `--set`, build the validated solver settings
/// ([`RunConfig::load`]).
pub(crate) fn setup(
    c: &CommonArgs,
    steady: Option<&SteadyArgs>,
) -> CliResult<(Case, Solver, Option<Physical>)> {
    let cfg = RunConfig::load(c, steady)?;
    Ok((cfg.case, cfg.solver, cfg.physical))
}

/// The validated solver settings of `c` and `steady` (no case file needed); without
/// `steady` the default steady-state options (a command that does not march).
pub(crate) fn solver_of(c: &CommonArgs, steady: Option<&SteadyArgs>) -> CliResult<Solver> {
    let flow = FlowOptions {
        order: match c.order {
            MagnusArg::Four => MagnusOrder::Four,
            MagnusArg::Six => MagnusOrder::Six,
        },
        tol: c.tol,
        cells: c.cells,
        ..FlowOptions::default()
    };
    flow.validate()
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    let steady = match steady {
        Some(s) => SteadyOptions {
            tol: s.steady_tol,
            max_periods: s.max_periods,
            ..SteadyOptions::default()
        },
        None => SteadyOptions::default(),
    };
    steady
        .validate()
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    Ok(Solver { flow, steady })
}

/// Damping must be positive for a steady state to be reached.
pub(crate) fn require_damping(case: &Case) -> CliResult<()> {
    case.params
        .check_damped()
        .map_err(|e| CliError::BadInput(e.to_string()))
}

/// `--quiet`: no progress bars.
static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether progress is shown: stderr is a terminal and no `--quiet`.
fn shown() -> bool {
    use std::io::IsTerminal;
    !QUIET.load(std::sync::atomic::Ordering::Relaxed) && std::io::stderr().is_terminal()
}

/// The style of a bar of `len` units named `unit` of the phase `phase`.
fn bar_style(phase: &str, unit: &str) -> indicatif::ProgressStyle {
    let template =
        format!("{phase}: {{bar:40}} {{pos}}/{{len}} {unit}, {{elapsed}} ({{eta}} left) {{msg}}");
    indicatif::ProgressStyle::with_template(&template)
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
}

/// A progress bar on stderr, only when stderr is a terminal (and no `--quiet`): `len`
/// units named `unit` (`W points`, `grid rows`, ...) of the phase `phase`.
pub(crate) fn progress(phase: &str, len: u64, unit: &str) -> Option<indicatif::ProgressBar> {
    shown().then(|| {
        let bar = indicatif::ProgressBar::new(len);
        bar.set_style(bar_style(phase, unit));
        bar
    })
}

/// A spinner on stderr (only when it is a terminal, and no `--quiet`) for a phase
/// whose work has no count known beforehand: the phase, its message and the time spent.
pub(crate) fn spinner(phase: &str) -> Option<indicatif::ProgressBar> {
    shown().then(|| {
        let bar = indicatif::ProgressBar::new_spinner();
        let template = format!("{{spinner}} {phase} ({{elapsed}}) {{msg}}");
        bar.set_style(
            indicatif::ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        bar
    })
}

/// A spinner for `phase` driven by the observer it returns (set it in the
/// continuation's options, `ContOptions::observer`): it counts the accepted
/// continuation steps with the parameter `param` of the last, the points of the curve
/// being traced, and turns into a bar with the phase's count (`Progress::Count`: the
/// chart's seed branches, its curves). No bar: no observer.
pub(crate) fn watched(
    phase: &str,
    param: &str,
) -> (Option<indicatif::ProgressBar>, geardyn_cont::Observer) {
    use geardyn_cont::Progress;
    let Some(bar) = spinner(phase) else {
        return (None, geardyn_cont::Observer::default());
    };
    let (b, phase, param) = (bar.clone(), phase.to_string(), param.to_string());
    let counting = std::sync::Mutex::new(None::<&'static str>);
    let observer = geardyn_cont::Observer::new(move |p| match p {
        Progress::Step { points, param: v } => {
            b.set_message(format!("continuation step {points}, {param} = {v:.6}"));
        }
        Progress::CurvePoint { points } => {
            b.set_message(format!("{points} points on this curve"));
        }
        Progress::Count {
            phase: what,
            done,
            total,
        } => {
            let mut now = counting
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            if *now != Some(what) {
                *now = Some(what);
                b.disable_steady_tick();
                b.set_style(bar_style(&phase, what));
                b.set_message("");
            }
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    });
    (Some(bar), observer)
}

/// Advance a bar that may be absent.
pub(crate) fn tick(bar: &Option<indicatif::ProgressBar>) {
    if let Some(b) = bar {
        b.inc(1);
    }
}

/// Clear a bar that may be absent.
pub(crate) fn done(bar: Option<indicatif::ProgressBar>) {
    if let Some(b) = bar {
        b.finish_and_clear();
    }
}
