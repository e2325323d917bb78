//! The carry-sweep: a sequence of parameter values, each point computed from the
//! final state of the one before (so a sweep follows one attractor through its
//! coexistence range), or every point from the same start.

/// A sweep stopped by a failed point: the points done before it and the failure.
#[derive(Debug, Clone, PartialEq)]
pub struct Interrupted<T, E> {
    /// The points computed before the failure, in sweep order.
    pub points: Vec<T>,
    /// The failure of the next point.
    pub error: E,
}

/// Compute `point(value, start)` for each of `values` in order. `point` returns its
/// result and its final state; with `carry` that state is the next point's start,
/// otherwise every point starts from `start`. `progress` is called after each point.
///
/// # Errors
/// The first failed point ends the sweep: [`Interrupted`] with the points done.
pub fn carry<P, T, St, E>(
    values: impl IntoIterator<Item = P>,
    start: St,
    carry: bool,
    mut point: impl FnMut(P, &St) -> Result<(T, St), E>,
    mut progress: impl FnMut(),
) -> Result<Vec<T>, Interrupted<T, E>> {
    let values = values.into_iter();
    let mut points = Vec::with_capacity(values.size_hint().0);
    let mut state = start;
    for v in values {
        match point(v, &state) {
            Ok((t, end)) => {
                if carry {
                    state = end;
                }
                points.push(t);
            }
            Err(error) => return Err(Interrupted { points, error }),
        }
        progress();
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One contraction step toward `l`: its end is the next start when carried.
    fn halve(l: f64, x: &f64) -> Result<(f64, f64), String> {
        let y = 0.25 * x + 0.75 * l;
        Ok((y, y))
    }

    #[test]
    fn carried_and_fixed_starts() {
        let carried = carry([1.0, 2.0, 3.0], 0.0, true, halve, || {}).unwrap();
        assert_eq!(carried, vec![0.75, 1.6875, 2.671875]);
        let fixed = carry([1.0, 2.0, 3.0], 0.0, false, halve, || {}).unwrap();
        assert_eq!(fixed, vec![0.75, 1.5, 2.25]);
    }

    #[test]
    fn failure_keeps_the_points_done_and_counts_progress() {
        let mut ticks = 0;
        let r = carry(
            [1.0, 2.0, -1.0, 4.0],
            0.0,
            true,
            |l, x| {
                if l < 0.0 {
                    Err(format!("bad value {l}"))
                } else {
                    halve(l, x)
                }
            },
            || ticks += 1,
        );
        let e = r.unwrap_err();
        assert_eq!(e.points, vec![0.75, 1.6875]);
        assert_eq!(e.error, "bad value -1");
        assert_eq!(ticks, 2);
    }
}
