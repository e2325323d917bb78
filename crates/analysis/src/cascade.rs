//! The period-doubling cascade: the period-`k` branch over `[from, to]`, at each of its
//! period doublings the period-`2k` branch switched there and continued both ways from
//! the switch within `[from, to]` as far as it stays of period `2k` (until it merges
//! back into a period-`k` branch, [`Stop::PeriodReduced`], or closes, [`Stop::Closed`]),
//! at each of their doublings period `4k`, ... down to a depth.

use crate::branch::{branch, to_branch, Branch, BranchOptions, SpecialPoint};
use crate::jumps::{jumps_of_branch, Jump};
use crate::problem::GearProblem;
use crate::AnalysisError;
use geardyn_cont::switching::switch_period_doubling;
use geardyn_cont::{
    continuation_until, ContError, ContStats, CoreBranch, PeriodicProblem, SpecialKind, Stop,
};
use geardyn_model::Model;
use nalgebra::DVector;
use serde::Serialize;

/// Deepest cascade (periods `k`, `2k`, ..., `16k`).
pub const MAX_CASCADE_DEPTH: usize = 5;

/// One branch of a [`Cascade`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CascadeBranch {
    /// Its index in `branches`.
    pub index: usize,
    /// Level in the cascade: 0 for the first branch, 1 for the branches switched from
    /// it, ...
    pub level: usize,
    /// The branch it was switched from (`None` for the first one).
    pub parent: Option<usize>,
    /// The index of the doubling in the parent's `special_points`.
    pub parent_special: Option<usize>,
    /// How many of `points` come from the leg continued backwards from the switch (they
    /// come first, in arclength order: their `s` is negative); the switch point is
    /// `points[backward_points]`.
    pub backward_points: usize,
    /// Why the backward leg ended (the branch's `status` is the forward leg's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backward_status: Option<Stop>,
    /// The branch (`switched_from`: the parent's doubling).
    #[serde(flatten)]
    pub branch: Branch,
}

/// A period doubling found on a branch of the cascade, and what became of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Doubling {
    /// The branch it lies on.
    pub branch: usize,
    /// Its index in that branch's `special_points`.
    pub special: usize,
    /// Its parameter value.
    pub value: f64,
    /// Period of the branch it lies on.
    pub period: usize,
    /// The branch switched there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub child: Option<usize>,
    /// The period-doubled branch switched at another doubling that ends here (merged
    /// back into the branch at this doubling): no second switch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reached_by: Option<usize>,
    /// Why no branch was switched there: the depth, or the switch's error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skipped: Option<String>,
}

/// The cascade of period-doubled branches ([`cascade`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cascade {
    /// The continued parameter.
    pub param: String,
    /// The interval.
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// Levels asked for (1: only the first branch).
    pub depth: usize,
    /// Every branch, parents before children.
    pub branches: Vec<CascadeBranch>,
    /// Every period doubling on them, in the order of `branches`.
    pub doublings: Vec<Doubling>,
    /// The jumps of every branch in W (folds that end a stable segment, onto and off
    /// the period-k branches, with where they land; none for another parameter).
    pub jumps: Vec<CascadeJump>,
}

/// A jump of a branch of a [`Cascade`] ([`jumps_of_branch`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CascadeJump {
    /// The branch whose fold it is.
    pub branch: usize,
    /// That branch's period.
    pub period: usize,
    /// The jump.
    #[serde(flatten)]
    pub jump: Jump,
}

fn invalid(name: &'static str, why: String) -> AnalysisError {
    ContError::InvalidOption { name, why }.into()
}

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Whether a branch's end point lies at the doubling `pd` (within `tol` in the
/// parameter and in the section state).
fn ends_at(br: &Branch, pd: &SpecialPoint, tol: f64) -> bool {
    let near = |p: &crate::BranchPoint| {
        let d: Vec<f64> = p
            .state
            .iter()
            .zip(&pd.data.state)
            .map(|(a, b)| a - b)
            .collect();
        (p.value - pd.data.value).abs() <= tol && amax(&d) <= tol
    };
    [br.points.first(), br.points.last()]
        .into_iter()
        .flatten()
        .any(near)
}

/// The cascade in the parameter `name` over `[from, to]`: the period-`opts.period`
/// branch from the attractor at `from` (the same as [`branch`]), then at every period
/// doubling on a branch of level `l < depth - 1` the period-doubled branch switched
/// there ([`switched_branch`]); a doubling where an already switched sibling ends is
/// not switched again (`reached_by`). A switch that fails is recorded in `doublings`
/// with its error, not fatal.
///
/// # Errors
/// A depth outside `1..=MAX_CASCADE_DEPTH`, bad options, or no first branch.
pub fn cascade(
    params: &Model,
    name: &str,
    from: f64,
    to: f64,
    depth: usize,
    opts: &BranchOptions,
) -> Result<Cascade, AnalysisError> {
    if !(1..=MAX_CASCADE_DEPTH).contains(&depth) {
        return Err(invalid(
            "depth",
            format!("{depth}: must be between 1 and {MAX_CASCADE_DEPTH}"),
        ));
    }
    let first = branch(params, name, from, to, opts)?;
    let (branches, doublings) = cascade_branches(params, name, (from, to), depth, first, opts);
    let mut out = Cascade {
        param: branches[0].branch.param.clone(),
        from,
        to,
        depth,
        branches,
        doublings,
        jumps: Vec::new(),
    };
    for b in &out.branches {
        for jump in jumps_of_branch(params, &b.branch, opts)? {
            out.jumps.push(CascadeJump {
                branch: b.index,
                period: b.branch.period,
                jump,
            });
        }
    }
    Ok(out)
}

/// The cascade below the computed branch `first` (level 0), to `depth` levels, within
/// `[from, to]` ([`cascade`] without the first branch and the jumps): every branch,
/// parents before children, and every doubling on them.
pub fn cascade_branches(
    params: &Model,
    name: &str,
    (from, to): (f64, f64),
    depth: usize,
    first: Branch,
    opts: &BranchOptions,
) -> (Vec<CascadeBranch>, Vec<Doubling>) {
    let mut branches = vec![CascadeBranch {
        index: 0,
        level: 0,
        parent: None,
        parent_special: None,
        backward_points: 0,
        backward_status: None,
        branch: first,
    }];
    let mut doublings = Vec::new();
    let tol = opts.switch_delta;
    let mut i = 0;
    while i < branches.len() {
        let (level, period) = (branches[i].level, branches[i].branch.period);
        let pds: Vec<(usize, SpecialPoint)> = branches[i]
            .branch
            .special_points
            .iter()
            .enumerate()
            .filter(|(_, s)| s.kind == SpecialKind::PeriodDoubling)
            .map(|(j, s)| (j, s.clone()))
            .collect();
        for (j, pd) in pds {
            let mut d = Doubling {
                branch: i,
                special: j,
                value: pd.data.value,
                period,
                child: None,
                reached_by: None,
                skipped: None,
            };
            if level + 1 >= depth {
                d.skipped = Some(format!("beyond the depth {depth}"));
                doublings.push(d);
                continue;
            }
            d.reached_by = branches
                .iter()
                .find(|c| c.parent == Some(i) && ends_at(&c.branch, &pd, tol))
                .map(|c| c.index);
            if d.reached_by.is_none() {
                match switched_branch(params, name, &pd, period, from, to, opts) {
                    Ok((br, nb, bstop)) => {
                        let index = branches.len();
                        d.child = Some(index);
                        branches.push(CascadeBranch {
                            index,
                            level: level + 1,
                            parent: Some(i),
                            parent_special: Some(j),
                            backward_points: nb,
                            backward_status: Some(bstop),
                            branch: br,
                        });
                    }
                    Err(e) => d.skipped = Some(format!("the switch failed: {e}")),
                }
            }
            doublings.push(d);
        }
        i += 1;
    }
    (branches, doublings)
}

/// One leg of a switched branch: from the switch along `sign * guide`, ended when the
/// orbit becomes period-`m` (within `switch_delta / 10` relative, a tenth of the
/// switch's offset: it merged into a period-`m` branch) or comes back to its first orbit
/// or that orbit shifted by `m` periods (a closed loop).
fn leg(
    params: &Model,
    name: &str,
    pd: &SpecialPoint,
    m: usize,
    bounds: (f64, f64),
    sign: f64,
    opts: &BranchOptions,
) -> Result<CoreBranch<crate::GearSummary>, AnalysisError> {
    let mut prob = GearProblem::new(params, name, opts.flow.clone())?;
    let x = DVector::from_vec(pd.data.state.clone());
    let sw = switch_period_doubling(
        &mut prob,
        &x,
        pd.data.value,
        m,
        opts.switch_delta,
        &opts.cont.newton,
    )?;
    let newton_tol = opts.cont.newton.tol;
    let reduce_tol = (0.1 * opts.switch_delta).max(1e3 * newton_tol);
    let (x0, p0) = (sw.solution.x.clone(), sw.solution.param);
    let x0_shift = prob.propagate(&x0, m, false)?.x;
    let close = opts.cont.ds_max;
    let guide = &sw.guide * sign;
    // the side of the doubling point the switch landed on, along the critical vector
    let v = sw.guide.rows(0, x.len()).into_owned();
    let side0 = v.dot(&(&sw.solution.x - &x));
    let mut last_dist = f64::INFINITY;
    // the defects of the last two accepted points (the start's: the switch's)
    let mut recent = [0.0, sw.period_m_defect];
    // the leg ended one point past a minimum of the defect: drop that point
    let mut past_min = false;
    let mut check = |p: &mut GearProblem,
                     pt: &geardyn_cont::Point<crate::GearSummary>|
     -> Result<Option<Stop>, ContError> {
        p.set_param(pt.param)?;
        let end = p.propagate(&pt.x, m, false)?.x;
        let defect = (end - &pt.x).amax();
        let [before, last] = recent;
        recent = [last, defect];
        if defect <= reduce_tol * (1.0 + pt.x.amax()) {
            return Ok(Some(Stop::PeriodReduced {
                period: m,
                defect,
                last_param: pt.param,
            }));
        }
        // passed by a period-m orbit between two steps: the defect went through a
        // minimum below the switch's (the orbit came nearer to period m than where it
        // was switched), at the previous point
        if last < before && last < defect && last <= sw.period_m_defect {
            past_min = true;
            return Ok(Some(Stop::PeriodReduced {
                period: m,
                defect: last,
                last_param: f64::NAN,
            }));
        }
        // crossed the hyperplane through the doubling point normal to the critical
        // vector near it: passed through the doubling point onto the same orbit shifted
        // by m periods (keep the nearer of the two points on either side)
        let side = v.dot(&(&pt.x - &x));
        let dist = (&pt.x - &x).amax().max((pt.param - pd.data.value).abs());
        if side * side0 <= 0.0 && dist <= close {
            past_min = last_dist < dist;
            return Ok(Some(Stop::PeriodReduced {
                period: m,
                defect: if past_min { last } else { defect },
                last_param: pt.param,
            }));
        }
        last_dist = dist;
        let back = |y: &DVector<f64>| (&pt.x - y).amax().max((pt.param - p0).abs()) < close;
        if pt.s.abs() > 4.0 * close && (back(&x0) || back(&x0_shift)) {
            return Ok(Some(Stop::Closed {
                last_param: pt.param,
            }));
        }
        Ok(None)
    };
    let mut core = continuation_until(
        &mut prob,
        sw.solution,
        &guide,
        bounds,
        2 * m,
        &opts.cont,
        &mut check,
    );
    if past_min && core.points.len() >= 2 {
        core.points.pop();
        let n = core.points.len();
        // the special points located on the dropped step
        core.specials.retain(|sp| sp.after + 1 < n);
        if let Stop::PeriodReduced { last_param, .. } = &mut core.stop {
            *last_param = core.points[n - 1].param;
        }
    }
    Ok(core)
}

fn add_stats(a: ContStats, b: ContStats) -> ContStats {
    ContStats {
        accepted: a.accepted + b.accepted,
        rejected: a.rejected + b.rejected,
        locate_solves: a.locate_solves + b.locate_solves,
        natural: a.natural + b.natural,
        dips: a.dips + b.dips,
    }
}

/// The period-`2m` branch switched at the doubling `pd` of a period-`m` branch,
/// continued within `[from, to]` both ways from the switch ([`switch_period_doubling`]:
/// the switch lands at the offset `opts.switch_delta` along the critical eigenvector),
/// each leg until the orbit merges into a period-`m` branch or the branch closes. The
/// backward leg, reversed, comes first: the branch is `(points, the number of backward
/// points, the backward leg's status)`, with the doubling under `switched_from`.
///
/// # Errors
/// The switch fails ([`ContError::NoStart`]); bad parameters.
pub fn switched_branch(
    params: &Model,
    name: &str,
    pd: &SpecialPoint,
    m: usize,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<(Branch, usize, Stop), AnalysisError> {
    let bounds = (from.min(to), from.max(to));
    let fwd = leg(params, name, pd, m, bounds, 1.0, opts)?;
    let bwd = leg(params, name, pd, m, bounds, -1.0, opts)?;
    let tol = opts.cont.newton.tol;
    let f = to_branch(name, from, to, &fwd, tol);
    let b = to_branch(name, from, to, &bwd, tol);
    let nb = b.points.len().saturating_sub(1);
    let flip = |mut p: crate::BranchPoint| {
        p.s = -p.s;
        p.dparam_ds = -p.dparam_ds;
        p
    };
    let mut points: Vec<_> = b.points.iter().skip(1).rev().cloned().map(flip).collect();
    points.extend(f.points.iter().cloned());
    let mut specials: Vec<SpecialPoint> = b
        .special_points
        .iter()
        .rev()
        .map(|sp| SpecialPoint {
            kind: sp.kind,
            data: flip(sp.data.clone()),
            param_bracket: sp.param_bracket,
            contact_before: sp.contact_after,
            contact_after: sp.contact_before,
            stable_before: sp.stable_after,
            stable_after: sp.stable_before,
            after_point: nb - sp.after_point - 1,
        })
        .collect();
    specials.extend(f.special_points.iter().cloned().map(|mut sp| {
        sp.after_point += nb;
        sp
    }));
    let br = Branch {
        points,
        special_points: specials,
        stats: add_stats(f.stats, b.stats),
        switched_from: Some(Box::new(pd.clone())),
        ..f
    };
    Ok((br, nb, b.status))
}
