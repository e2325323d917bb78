//! The fixed-point branch of the logistic map `x -> r x (1 - x)` from r = 2.5 to 3.4, its
//! period doubling (at r = 3 in closed form), and the period-2 branch switched onto there:
//! `cargo run --release -p geardyn-cont --example logistic`.

use geardyn_cont::palc::branch_from;
use geardyn_cont::samples::LogisticMap;
use geardyn_cont::switching::switch_period_doubling;
use geardyn_cont::{continuation, ContOptions, SpecialKind};
use nalgebra::DVector;

fn main() -> Result<(), geardyn_cont::ContError> {
    let opts = ContOptions::default();
    let mut map = LogisticMap { r: 2.5 };
    let br = branch_from(&mut map, &DVector::from_element(1, 0.6), 3.4, 1, &opts)?;
    println!(
        "period 1: {} points, r = {} .. {}",
        br.points.len(),
        br.points[0].param,
        br.points.last().map_or(f64::NAN, |p| p.param)
    );
    for sp in &br.specials {
        println!(
            "  {:?} at r = {:.12} (bracket {:.1e}), x = {:.12}",
            sp.kind, sp.point.param, sp.param_bracket, sp.point.x[0]
        );
    }
    let Some(pd) = br
        .specials
        .iter()
        .find(|s| s.kind == SpecialKind::PeriodDoubling)
    else {
        println!("no period doubling");
        return Ok(());
    };
    let sw = switch_period_doubling(&mut map, &pd.point.x, pd.point.param, 1, 1e-2, &opts.newton)?;
    let br2 = continuation(&mut map, sw.solution, &sw.guide, (2.5, 3.4), 2, &opts);
    println!("period 2: {} points, stop {:?}", br2.points.len(), br2.stop);
    for pt in br2.points.iter().step_by(10) {
        let (lo, hi) = LogisticMap::period_two(pt.param);
        println!(
            "  r = {:.6}: x = {:.12} (closed form {lo:.12} / {hi:.12}), stable {}",
            pt.param, pt.x[0], pt.stable
        );
    }
    Ok(())
}
