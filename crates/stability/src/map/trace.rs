//! Tongue boundaries: the zeros of one test function on the grid edges linked into
//! polylines (marching squares), each labelled by the resonance it approaches.

use super::*;

/// Zeros of one test function on the grid edges, linked into polylines.
pub(super) fn trace(
    plane: &Plane<'_>,
    xs: &[f64],
    ys: &[f64],
    test: BoundaryTest,
    g: &dyn Fn(usize, usize) -> f64,
    stats: &mut MapStats,
) -> Result<Vec<Vec<[f64; 2]>>, StabilityError> {
    let (nx, ny) = (xs.len(), ys.len());
    let pos = |i: usize, j: usize| g(i, j) >= 0.0;
    let valid = |i: usize, j: usize| !g(i, j).is_nan();
    let changes = |a: (usize, usize), b: (usize, usize)| {
        valid(a.0, a.1) && valid(b.0, b.1) && pos(a.0, a.1) != pos(b.0, b.1)
    };
    let mut edges = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            if i + 1 < nx && changes((i, j), (i + 1, j)) {
                edges.push(Edge::H(i, j));
            }
            if j + 1 < ny && changes((i, j), (i, j + 1)) {
                edges.push(Edge::V(i, j));
            }
        }
    }
    let refine = |e: &Edge| -> Result<(Option<[f64; 2]>, u64), StabilityError> {
        let (p0, p1) = match *e {
            Edge::H(i, j) => ((xs[i], ys[j]), (xs[i + 1], ys[j])),
            Edge::V(i, j) => ((xs[i], ys[j]), (xs[i], ys[j + 1])),
        };
        let mut f = plane.segment_fn(p0, p1, test)?;
        let s = illinois(&mut |s| f.value(s))?;
        let point = f.point(s);
        let keep = match test {
            BoundaryTest::ComplexPair => complex_on_circle(&f.monodromy(s)?, 1e-6),
            _ => true,
        };
        Ok((keep.then_some([point.0, point.1]), f.evals))
    };
    let refined: Vec<Result<_, _>> = edges.par_iter().map(refine).collect();
    let mut zero: BTreeMap<Edge, usize> = BTreeMap::new();
    let mut points = Vec::new();
    for (e, r) in edges.iter().zip(refined) {
        let (p, evals) = r?;
        stats.monodromies += evals;
        stats.edge_zeros += 1;
        match p {
            Some(p) => {
                zero.insert(*e, points.len());
                points.push(p);
            }
            None => stats.dropped_zeros += 1,
        }
    }
    // marching squares: link the zeros of each cell
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); points.len()];
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            let sides = [
                Edge::H(i, j),
                Edge::V(i + 1, j),
                Edge::H(i, j + 1),
                Edge::V(i, j),
            ];
            let crossing: Vec<Edge> = sides
                .iter()
                .copied()
                .filter(|e| {
                    let (a, b) = match *e {
                        Edge::H(i, j) => ((i, j), (i + 1, j)),
                        Edge::V(i, j) => ((i, j), (i, j + 1)),
                    };
                    changes(a, b)
                })
                .collect();
            let pairs: Vec<(Edge, Edge)> = match crossing.len() {
                2 => vec![(crossing[0], crossing[1])],
                4 => {
                    // saddle: the sign at the centre decides which corners connect
                    let centre = (0.5 * (xs[i] + xs[i + 1]), 0.5 * (ys[j] + ys[j + 1]));
                    let mut f = plane.segment_fn(centre, centre, test)?;
                    let gc = f.value(0.0)?;
                    stats.monodromies += f.evals;
                    let [bottom, right, top, left] = sides;
                    if (gc >= 0.0) == pos(i, j) {
                        // bottom-left and top-right connected: cut around the others
                        vec![(bottom, right), (top, left)]
                    } else {
                        vec![(left, bottom), (right, top)]
                    }
                }
                _ => Vec::new(),
            };
            for (e1, e2) in pairs {
                if let (Some(&a), Some(&b)) = (zero.get(&e1), zero.get(&e2)) {
                    adj[a].push(b);
                    adj[b].push(a);
                }
            }
        }
    }
    // walk: open chains from their ends first, then closed loops
    let mut used = vec![false; points.len()];
    let mut lines = Vec::new();
    let starts: Vec<usize> = (0..points.len())
        .filter(|&k| adj[k].len() < 2)
        .chain(0..points.len())
        .collect();
    for s in starts {
        if used[s] {
            continue;
        }
        let mut chain = vec![s];
        used[s] = true;
        let mut cur = s;
        let closed;
        loop {
            let next = adj[cur].iter().copied().find(|&k| !used[k]);
            match next {
                Some(k) => {
                    used[k] = true;
                    chain.push(k);
                    cur = k;
                }
                None => {
                    closed = chain.len() > 2 && adj[cur].contains(&s);
                    break;
                }
            }
        }
        if closed {
            chain.push(s);
        }
        lines.push(chain.iter().map(|&k| points[k]).collect());
    }
    Ok(lines)
}

/// Name a polyline by the resonance it approaches most closely.
pub(super) fn label(
    plane: &Plane<'_>,
    base_frequencies: &[f64],
    test: BoundaryTest,
    points: Vec<[f64; 2]>,
) -> Result<Option<Boundary>, StabilityError> {
    if points.is_empty() {
        return Ok(None);
    }
    // (omega, natural frequencies) at each vertex
    let mut at = Vec::with_capacity(points.len());
    for p in &points {
        let ex = plane.excitation_at(p[0], p[1])?;
        at.push((ex.omega, plane.natural_frequencies(p[0], p[1])?));
    }
    let n = base_frequencies.len();
    let mut candidates: Vec<(Vec<usize>, usize)> = Vec::new();
    for k in 1..=plane.opts.max_order {
        match test {
            BoundaryTest::PlusOne | BoundaryTest::MinusOne => {
                if (k % 2 == 0) == (test == BoundaryTest::PlusOne) {
                    candidates.extend((0..n).map(|i| (vec![i], k)));
                }
            }
            _ => {
                for i in 0..n {
                    candidates.extend((i + 1..n).map(|j| (vec![i, j], k)));
                }
            }
        }
    }
    let resonance = |modes: &[usize], k: usize, w: &[f64]| -> f64 {
        let s: f64 = if modes.len() == 1 {
            2.0 * w[modes[0]]
        } else {
            modes.iter().map(|&m| w[m]).sum()
        };
        s / k as f64
    };
    let mut best: Option<(f64, usize)> = None;
    for (c, (modes, k)) in candidates.iter().enumerate() {
        let score = at
            .iter()
            .map(|(om, w)| (om / resonance(modes, *k, w)).ln().abs())
            .fold(f64::INFINITY, f64::min);
        if score.is_finite() && best.is_none_or(|(b, _)| score < b) {
            best = Some((score, c));
        }
    }
    let Some((mismatch, c)) = best else {
        return Ok(None);
    };
    let (modes, k) = &candidates[c];
    let names: Vec<String> = modes.iter().map(|m| format!("w{}", m + 1)).collect();
    let tongue = if modes.len() == 1 {
        format!("2{}/{}", names[0], k)
    } else {
        format!("({})/{}", names.join("+"), k)
    };
    let closed = points.len() > 2 && points.first() == points.last();
    Ok(Some(Boundary {
        tongue,
        kind: if modes.len() == 1 {
            "principal"
        } else {
            "combination"
        }
        .into(),
        modes: modes.iter().map(|m| m + 1).collect(),
        order: *k,
        center: resonance(modes, *k, base_frequencies),
        test,
        label_mismatch: mismatch,
        closed,
        points,
    }))
}
