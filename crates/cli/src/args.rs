//! Command-line arguments (clap derive), parsed before any validation.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// geardyn: non-linear dynamics of geared systems with time-varying mesh stiffness and
/// clearances (Kahraman & Singh 1991), by an event-driven piecewise-linear engine.
#[derive(Debug, Parser)]
#[command(name = "geardyn", version, about, after_help = crate::help::MAIN)]
pub struct Cli {
    /// Worker threads of the parallel parts (grids, sweeps of a figure, finite
    /// differences of the curves) [default: RAYON_NUM_THREADS, else every core].
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bars on stderr (they are shown only when stderr is a terminal).
    #[arg(long, short = 'q', global = true)]
    pub quiet: bool,
    /// What to compute.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Steady state at one W: measures, a time history and every boundary crossing.
    #[command(after_help = crate::help::SIMULATE)]
    Simulate(SimulateArgs),
    /// Frequency sweep in W, up and/or down, each point from the previous final state.
    #[command(after_help = crate::help::SWEEP)]
    Sweep(SweepArgs),
    /// Branch of periodic orbits by shooting and pseudo-arclength continuation, with
    /// Floquet multipliers, stability and special points.
    #[command(after_help = crate::help::BRANCH)]
    Branch(BranchArgs),
    /// Exact jump-up / jump-down frequencies (the folds that end a stable branch).
    #[command(after_help = crate::help::JUMPS)]
    Jumps(JumpsArgs),
    /// Floquet stability map of the linear time-varying system over two parameters,
    /// with the tongue boundaries traced as curves.
    #[command(after_help = crate::help::FLOQUET_MAP)]
    FloquetMap(FloquetMapArgs),
    /// A figure of the paper (or `all`): sweeps up and down for every eps, the
    /// continuation branch and jumps for the 1-DOF backlash figures; JSON and SVG.
    #[command(after_help = crate::help::PAPER)]
    Paper(PaperArgs),
    /// Regime chart over two parameters: the response regime of every cell of a coarse
    /// grid (by sweeps up and down), the curves of special points and codimension-two
    /// points; JSON and SVG.
    #[command(after_help = crate::help::CHART)]
    Chart(ChartArgs),
    /// Basins of attraction at one W: the attractor reached from every initial state of
    /// a grid in two state coordinates, the distinct attractors and their fractions;
    /// JSON and SVG.
    #[command(after_help = crate::help::BASINS)]
    Basins(BasinsArgs),
    /// Merge the shard outputs of one `chart`, `floquet-map`, `sweep` or `basins` run (`--shard K/N`)
    /// into the JSON a single run writes.
    #[command(after_help = crate::help::MERGE)]
    Merge(MergeArgs),
    /// List the cases built into the binary (usable by name from any folder).
    #[command(after_help = crate::help::CASES)]
    Cases,
}

/// Options every subcommand takes.
#[derive(Debug, Args)]
pub struct CommonArgs {
    /// The case: a case file (JSON), or the name of a built-in case (`geardyn cases`),
    /// e.g. fig04, paper/fig04, experiments/kubo. Physical-unit cases (with `source`)
    /// are converted to dimensionless parameters at W = 1 (set omega for another W).
    pub case: PathBuf,
    /// Override a scalar parameter: NAME=VALUE (repeatable), e.g. --set eps=0.2.
    #[arg(long = "set", value_name = "NAME=VALUE", long_help = crate::help::set_help())]
    pub sets: Vec<String>,
    /// Write the JSON here instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Magnus order.
    #[arg(long, default_value = "6")]
    pub order: MagnusArg,
    /// Tolerance on the one-period propagator (chooses the cell count).
    #[arg(long, default_value = "1e-12")]
    pub tol: f64,
    /// Fixed number of cells per period (overrides --tol).
    #[arg(long)]
    pub cells: Option<usize>,
    /// Output format: json (the whole document), csv (tidy rows: one per point, cell or
    /// sample) or table (a short summary in columns). Default: table for simulate,
    /// branch and jumps on a terminal without --out, json otherwise.
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub format: Option<crate::output::Format>,
    /// JSON on one line instead of pretty-printed (smaller files).
    #[arg(long)]
    pub compact: bool,
}

/// Steady-state options of the commands that march to a steady state.
#[derive(Debug, Args)]
pub struct SteadyArgs {
    /// Relative tolerance for the Poincaré samples to repeat.
    #[arg(long, default_value = "1e-10")]
    pub steady_tol: f64,
    /// Period budget (mesh periods) for reaching a steady state.
    #[arg(long, default_value_t = 3000)]
    pub max_periods: usize,
}

/// Magnus order on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum MagnusArg {
    /// Order 4.
    #[value(name = "4")]
    Four,
    /// Order 6.
    #[value(name = "6")]
    Six,
}

/// `geardyn simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub steady: SteadyArgs,
    /// Mesh periods of time history to write.
    #[arg(long, default_value_t = 2)]
    pub periods: usize,
    /// Samples per mesh period in the time history.
    #[arg(long, default_value_t = 64)]
    pub samples: usize,
    /// Write the history from the initial state (the transient), not the steady state.
    #[arg(long)]
    pub transient: bool,
    /// Initial physical state [q; q'] as comma-separated numbers (default: static
    /// equilibrium at rest).
    #[arg(long, value_name = "X0", allow_hyphen_values = true)]
    pub x0: Option<String>,
}

/// Sweep direction on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum DirectionArg {
    /// Increasing W.
    Up,
    /// Decreasing W.
    Down,
    /// Up, then down.
    Both,
}

/// `geardyn sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub steady: SteadyArgs,
    /// First W, the dimensionless mesh frequency omega_h / omega_n (default: the
    /// figure's range).
    #[arg(long, allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Last W (default: the figure's range).
    #[arg(long, allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// Step in W.
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub step: f64,
    /// Which way(s) to sweep.
    #[arg(long, default_value = "both")]
    pub direction: DirectionArg,
    /// Compute only shard K of N (the sweep directions are dealt out in turn: each
    /// sweep is one continuation chain); join the shards with `geardyn merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
}

/// Continuation settings shared by `branch` and `jumps`.
#[derive(Debug, Args)]
pub struct ContArgs {
    /// Start of the parameter interval (default: the figure's range of W, the
    /// dimensionless mesh frequency omega_h / omega_n).
    #[arg(long, allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// End of the parameter interval (default: the figure's W range).
    #[arg(long, allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// Period of the orbits in mesh periods.
    #[arg(long, default_value_t = 1)]
    pub period: usize,
    /// Largest continuation step (arclength in scaled units).
    #[arg(long)]
    pub ds_max: Option<f64>,
    /// Continuation step budget.
    #[arg(long)]
    pub max_steps: Option<usize>,
}

/// `geardyn branch`.
#[derive(Debug, Args)]
pub struct BranchArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub steady: SteadyArgs,
    #[command(flatten)]
    pub cont: ContArgs,
    /// The continued parameter: omega, eps, fm, fah, zeta, b, ...
    #[arg(long, default_value = "omega")]
    pub param: String,
    /// End the branch as `unbounded` once a component of the orbit's section state
    /// exceeds this (a branch climbing to infinite amplitude; default 20 (1 + b)).
    #[arg(long)]
    pub max_norm: Option<f64>,
    /// Switch at the period doubling nearest to this value of the period-k/2 branch
    /// (from the attractor at --from) onto the period-k branch born there (--period k,
    /// even; default 2 with this flag).
    #[arg(long, value_name = "VALUE", allow_hyphen_values = true)]
    pub from_pd: Option<f64>,
    /// The period-doubling cascade to depth N (1 to 5; 3: periods 1, 2, 4): the
    /// period-k branch, at each of its period doublings the period-2k branch switched
    /// there and continued both ways within --from..--to while it stays period 2k, at
    /// theirs period 4k, ...; writes a geardyn.cascade document.
    #[arg(long, value_name = "N", num_args = 0..=1, default_missing_value = "3")]
    pub cascade: Option<usize>,
    /// With --cascade: also write a picture of p_a against the parameter (stable solid,
    /// unstable dashed, one colour per period, special points marked); SVG, or PNG for
    /// a path ending in .png.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<std::path::PathBuf>,
    /// Also write a PNG beside the picture (the --svg path with `.png`); an --svg path
    /// ending in `.png` writes the PNG alone.
    #[arg(long)]
    pub png: bool,
}

/// `geardyn jumps`.
#[derive(Debug, Args)]
pub struct JumpsArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub steady: SteadyArgs,
    #[command(flatten)]
    pub cont: ContArgs,
    /// Compute the jumps for every eps value of the case's figure.
    #[arg(long)]
    pub all_eps: bool,
    /// Print a Markdown table instead of JSON (with --all-eps: one row per eps).
    #[arg(long)]
    pub markdown: bool,
    /// More case files for the same table (with --markdown).
    #[arg(long = "and", value_name = "CASE")]
    pub more: Vec<std::path::PathBuf>,
    /// Also the jumps onto and off the period-doubled branches: the cascade of `branch
    /// --cascade N` (1 to 5; 1: the period-1 branch alone, as without the flag) over the
    /// same W range and options; each jump gains its branch's `branch` index and
    /// `period`. With --all-eps: a cascade per eps; not with --markdown.
    #[arg(long, value_name = "N")]
    pub cascade: Option<usize>,
}

/// `geardyn floquet-map`.
#[derive(Debug, Args)]
pub struct FloquetMapArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// The W axis FROM:TO:N (shorthand for --x omega:FROM:TO:N; W is the
    /// dimensionless mesh frequency omega_h / omega_n).
    #[arg(long, value_name = "FROM:TO:N")]
    pub omega: Option<String>,
    /// The eps axis FROM:TO:N (shorthand for --y eps:FROM:TO:N).
    #[arg(long, value_name = "FROM:TO:N")]
    pub eps: Option<String>,
    /// Horizontal axis NAME:FROM:TO:N, any parameter name (default omega:0.1:3:200).
    #[arg(long, value_name = "NAME:FROM:TO:N")]
    pub x: Option<String>,
    /// Vertical axis NAME:FROM:TO:N (default eps:0:1:200).
    #[arg(long, value_name = "NAME:FROM:TO:N")]
    pub y: Option<String>,
    /// Skip the tracing of the tongue boundaries.
    #[arg(long)]
    pub no_boundaries: bool,
    /// Also write an SVG heat map with the boundaries drawn.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<std::path::PathBuf>,
    /// Compute only shard K of N (the x lines are dealt out in turn); the boundaries
    /// need the whole grid, so `geardyn merge` traces them.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Also write a PNG beside the picture (the --svg path with `.png`); an --svg path
    /// ending in `.png` writes the PNG alone.
    #[arg(long)]
    pub png: bool,
}
/// `geardyn chart`.
#[derive(Debug, Args)]
pub struct ChartArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub steady: SteadyArgs,
    /// Horizontal axis NAME:FROM:TO:N (a parameter name of --set; N grid points,
    /// default 46), e.g. omega:0.2:2:46; NAME:FROM:TO also works.
    #[arg(long, value_name = "NAME:FROM:TO:N")]
    pub x: String,
    /// Vertical axis NAME:FROM:TO:N (N grid rows, default 26), e.g. eps:0:0.5:26.
    #[arg(long, value_name = "NAME:FROM:TO:N")]
    pub y: String,
    /// Grid points NX:NY of the regime grid, the counts of --x and --y given apart
    /// [default: 46:26] (each row is swept up and down in x).
    #[arg(long, value_name = "NX:NY")]
    pub grid: Option<String>,
    /// Also write an SVG: regions shaded, curves and codimension-two points drawn.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Compute only shard K of N (the grid rows are dealt out in turn; shard 1 also
    /// traces the curves); join the shards with `geardyn merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Skip the two-parameter continuation of the curves (grid only).
    #[arg(long)]
    pub no_curves: bool,
    /// Starting states marched at every cell beyond the up and down sweeps (0..=64):
    /// the static state (`rest`), then the mesh velocity kicked to +v, -v, +2v, -2v, ...
    /// (`kick +1`, `kick -1`, ...), v = W times the larger of the sweeps' amplitudes
    /// and the largest clearance half gap; 0 = the sweeps only.
    #[arg(long, value_name = "N", default_value_t = geardyn_analysis::regime::DEFAULT_STARTS)]
    pub starts: usize,
    /// Also march, at every cell, an N x N grid of starting states (0..=8; `basin i,j`):
    /// the mesh displacement and velocity over the window `basins` picks around the
    /// sweeps' attractors there (none where neither is periodic), the other coordinates
    /// static; 0 = none.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub basin_starts: usize,
    /// Longest period of the orbits whose curves are traced: 1, 2, 4, 8 or 16. Above 1,
    /// the period-doubling cascade of each seed branch is switched down to this period
    /// and the folds, doublings, Neimark-Sacker points and grazings on the doubled
    /// branches are traced as curves of period-k orbits.
    #[arg(long, value_name = "K", default_value_t = 4)]
    pub max_period: usize,
    /// Also write a PNG beside the picture (the --svg path with `.png`); an --svg path
    /// ending in `.png` writes the PNG alone.
    #[arg(long)]
    pub png: bool,
}
/// `geardyn merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard outputs (JSON), in any order: every K of 1..=N exactly once.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Write the merged JSON here instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Also write the SVG of the merged chart or Floquet map.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Format of the merged document: json, csv or table (default json).
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub format: Option<crate::output::Format>,
    /// JSON on one line instead of pretty-printed (smaller files).
    #[arg(long)]
    pub compact: bool,
    /// Also write a PNG beside the picture (the --svg path with `.png`); an --svg path
    /// ending in `.png` writes the PNG alone.
    #[arg(long)]
    pub png: bool,
}
/// `geardyn paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Figure number (3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19) or `all`.
    pub fig: String,
    /// Output folder for figNN.json and figNN.svg (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Step in W (dimensionless mesh frequency) of the sweeps.
    #[arg(long, default_value_t = 0.01)]
    pub step: f64,
    /// Read the figure case files figNN.json from this folder instead of the built-in
    /// ones (`geardyn cases`).
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// Read the physical case files of Figs 15-19 (kubo.json, munro-NN.json) from this
    /// folder instead of the built-in ones.
    #[arg(long, value_name = "DIR")]
    pub experiments: Option<PathBuf>,
    /// Tolerance on the one-period propagator (chooses the cell count).
    #[arg(long, default_value = "1e-12")]
    pub tol: f64,
    #[command(flatten)]
    pub steady: SteadyArgs,
    /// Continuation step budget of each branch (a branch that runs out of it is kept
    /// and recorded as incomplete).
    #[arg(long, default_value_t = 1000)]
    pub max_steps: usize,
    /// Instead of the figure: a bifurcation diagram over W = FROM:TO:STEP (Poincaré
    /// samples of p, classification, largest Lyapunov exponent) for every eps > 0,
    /// from the static state and from a kick; writes figNN-bifurcation.{json,svg}.
    #[arg(long, value_name = "FROM:TO:STEP")]
    pub bifurcation: Option<String>,
    /// Also write figNN.png beside each figNN.svg.
    #[arg(long)]
    pub png: bool,
}

/// `geardyn basins`.
#[derive(Debug, Args)]
pub struct BasinsArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub steady: SteadyArgs,
    /// The mesh frequency W.
    #[arg(long, allow_hyphen_values = true)]
    pub omega: f64,
    /// Horizontal axis NAME:FROM:TO:N (or NAME:FROM:TO, N from --grid), a coordinate of
    /// the state [q; q']: p, dp (3-DOF: y1, y2, p, dy1, dy2, dp); the others start at
    /// their static values. Without --x and --y: p and dp around the stable orbits of
    /// the branch at W.
    #[arg(long, value_name = "NAME:FROM:TO:N", allow_hyphen_values = true)]
    pub x: Option<String>,
    /// Vertical axis NAME:FROM:TO:N, e.g. dp:-1:1:41.
    #[arg(long, value_name = "NAME:FROM:TO:N", allow_hyphen_values = true)]
    pub y: Option<String>,
    /// Grid points NX:NY of initial states (an axis's own N wins).
    #[arg(long, value_name = "NX:NY", default_value = "41:41")]
    pub grid: String,
    /// Also write an SVG: one colour per attractor, the attractors' section points marked.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Compute only shard K of N (the grid rows are dealt out in turn); `geardyn merge`
    /// joins the shards and groups the attractors.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Also write a PNG beside the picture (the --svg path with `.png`); an --svg path
    /// ending in `.png` writes the PNG alone.
    #[arg(long)]
    pub png: bool,
}
