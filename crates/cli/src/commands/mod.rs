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
        let range = self.case.figure.as_ref().map(|f| f.omega_range);
        let from = from.or(range.map(|r| r[0])).ok_or_else(|| {
            CliError::BadInput("--from is required: the case has no figure.omega_range".into())
        })?;
        let to = to.or(range.map(|r| r[1])).ok_or_else(|| {
            CliError::BadInput("--to is required: the case has no figure.omega_range".into())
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

/// A progress bar on stderr, only when stderr is a terminal: `len` units named `unit`
/// (`W points`, `grid rows`, ...) of the phase `phase`.
pub(crate) fn progress(phase: &str, len: u64, unit: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(len);
        let template =
            format!("{phase}: {{bar:40}} {{pos}}/{{len}} {unit}, {{elapsed}} ({{eta}} left)");
        bar.set_style(
            indicatif::ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    })
}

/// A spinner on stderr (only when it is a terminal) for a phase whose work has no count
/// known beforehand (a continuation, the traced curves): the phase and the time spent.
pub(crate) fn spinner(phase: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new_spinner();
        let template = format!("{{spinner}} {phase}, {{elapsed}}");
        bar.set_style(
            indicatif::ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        bar
    })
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
