//! Mesh stiffness waveforms as functions of the mesh angle, and the rational frequency
//! ratios that give the system its common period.

use super::{Fourier, Variation};
use std::f64::consts::PI;

/// Largest denominator of a mesh frequency ratio, and largest common period in base
/// periods `2 pi / W`.
pub(crate) const MAX_DENOMINATOR: u64 = 1000;

/// The waveform of one mesh, ready to evaluate at a mesh angle `theta`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Wave {
    /// A constant value.
    Constant(f64),
    /// `1 + sum_r e_r cos(r theta + phi_r)`.
    Fourier(Vec<(f64, f64)>),
    /// `high` on `[0, d)` of the cycle, `low` on `[d, 1)`, shifted by `phase`.
    Rect {
        low: f64,
        high: f64,
        d: f64,
        phase: f64,
    },
    /// Periodic piecewise-linear samples (positions in `[0, 1)`, first 0).
    Table {
        pos: Vec<f64>,
        val: Vec<f64>,
        phase: f64,
    },
}

/// The cycle fraction `s in [0, 1)` of the mesh angle `theta` shifted by `phase`.
fn cycle(theta: f64, phase: f64) -> f64 {
    let s = ((theta + phase) / (2.0 * PI)).rem_euclid(1.0);
    if s >= 1.0 {
        0.0
    } else {
        s
    }
}

impl Wave {
    pub(crate) fn of(v: Option<&Variation>) -> Wave {
        match v {
            None => Wave::Constant(1.0),
            Some(Variation::Fourier(f)) => fourier_wave(f),
            Some(Variation::ContactRatio(c)) => {
                if c.low == c.high {
                    Wave::Constant(c.low)
                } else {
                    Wave::Rect {
                        low: c.low,
                        high: c.high,
                        d: c.ratio - c.ratio.floor(),
                        phase: c.phase,
                    }
                }
            }
            Some(Variation::Table(t)) => {
                let (mut pos, mut val) = (t.position.clone(), t.value.clone());
                if pos.last() == Some(&1.0) {
                    pos.pop();
                    val.pop();
                }
                if val.iter().all(|v| *v == val[0]) {
                    Wave::Constant(val[0])
                } else {
                    Wave::Table {
                        pos,
                        val,
                        phase: t.phase,
                    }
                }
            }
        }
    }

    /// True when the waveform depends on the angle.
    pub(crate) fn varies(&self) -> bool {
        match self {
            Wave::Constant(_) => false,
            Wave::Fourier(h) => h.iter().any(|(e, _)| *e != 0.0),
            Wave::Rect { .. } | Wave::Table { .. } => true,
        }
    }

    /// `kappa(theta)`.
    pub(crate) fn at(&self, theta: f64) -> f64 {
        match self {
            Wave::Constant(v) => *v,
            Wave::Fourier(h) => {
                1.0 + h
                    .iter()
                    .enumerate()
                    .map(|(i, (e, ph))| e * ((i + 1) as f64 * theta + ph).cos())
                    .sum::<f64>()
            }
            Wave::Rect {
                low,
                high,
                d,
                phase,
            } => {
                if cycle(theta, *phase) < *d {
                    *high
                } else {
                    *low
                }
            }
            Wave::Table { pos, val, phase } => {
                let s = cycle(theta, *phase);
                let i = pos.partition_point(|p| *p <= s) - 1;
                let (s0, v0) = (pos[i], val[i]);
                let (s1, v1) = if i + 1 < pos.len() {
                    (pos[i + 1], val[i + 1])
                } else {
                    (1.0, val[0])
                };
                v0 + (v1 - v0) * (s - s0) / (s1 - s0)
            }
        }
    }

    /// The mean over one cycle.
    pub(crate) fn mean(&self) -> f64 {
        match self {
            Wave::Constant(v) => *v,
            Wave::Fourier(_) => 1.0,
            Wave::Rect { low, high, d, .. } => high * d + low * (1.0 - d),
            Wave::Table { pos, val, .. } => (0..pos.len())
                .map(|i| {
                    let (s1, v1) = if i + 1 < pos.len() {
                        (pos[i + 1], val[i + 1])
                    } else {
                        (1.0, val[0])
                    };
                    0.5 * (val[i] + v1) * (s1 - pos[i])
                })
                .sum(),
        }
    }

    /// An upper bound of `kappa`.
    pub(crate) fn max(&self) -> f64 {
        match self {
            Wave::Constant(v) => *v,
            Wave::Fourier(h) => 1.0 + h.iter().map(|(e, _)| e.abs()).sum::<f64>(),
            Wave::Rect { low, high, .. } => low.max(*high),
            Wave::Table { val, .. } => val.iter().copied().fold(f64::MIN, f64::max),
        }
    }

    /// The highest harmonic of the mesh angle with a nonzero amplitude (Fourier), else 1.
    pub(crate) fn top_harmonic(&self) -> usize {
        match self {
            Wave::Fourier(h) => h.iter().rposition(|(e, _)| *e != 0.0).map_or(1, |i| i + 1),
            _ => 1,
        }
    }

    /// The mesh angles in `[0, 2 pi)` where the waveform is not smooth (jumps of the
    /// rectangular one, nodes of a table), in radians before the phase shift is undone:
    /// `theta = 2 pi s - phase (mod 2 pi)`.
    pub(crate) fn kinks(&self) -> Vec<f64> {
        let back = |s: f64, phase: f64| (2.0 * PI * s - phase).rem_euclid(2.0 * PI);
        match self {
            Wave::Rect { d, phase, .. } => vec![back(0.0, *phase), back(*d, *phase)],
            Wave::Table { pos, phase, .. } => pos.iter().map(|s| back(*s, *phase)).collect(),
            _ => Vec::new(),
        }
    }
}

fn fourier_wave(f: &Fourier) -> Wave {
    Wave::Fourier(f.harmonics().collect())
}

/// The fraction `p / q` (q <= [`MAX_DENOMINATOR`]) equal to `x` to 1e-9 relative, by
/// continued fractions.
pub(crate) fn rational(x: f64) -> Option<(u64, u64)> {
    if !(x.is_finite() && x > 0.0) {
        return None;
    }
    let (mut h0, mut h1) = (0u64, 1u64);
    let (mut k0, mut k1) = (1u64, 0u64);
    let mut r = x;
    for _ in 0..64 {
        let a = r.floor();
        if a > 1e12 {
            return None;
        }
        let a = a as u64;
        let h2 = a.checked_mul(h1)?.checked_add(h0)?;
        let k2 = a.checked_mul(k1)?.checked_add(k0)?;
        if k2 > MAX_DENOMINATOR {
            return None;
        }
        (h0, h1, k0, k1) = (h1, h2, k1, k2);
        if ((h1 as f64 / k1 as f64) - x).abs() <= 1e-9 * x {
            return Some((h1, k1));
        }
        let frac = r - a as f64;
        if frac <= 0.0 {
            return None;
        }
        r = 1.0 / frac;
    }
    None
}

pub(crate) fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

pub(crate) fn lcm(a: u64, b: u64) -> u64 {
    a / gcd(a, b) * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rationals_are_found_and_irrationals_refused() {
        assert_eq!(rational(0.625), Some((5, 8)));
        assert_eq!(rational(1.0), Some((1, 1)));
        assert_eq!(rational(20.0 / 37.0), Some((20, 37)));
        assert_eq!(rational(2.5), Some((5, 2)));
        assert_eq!(rational(std::f64::consts::PI), None);
        assert_eq!(rational(2f64.sqrt()), None);
        assert_eq!(rational(-1.0), None);
    }

    #[test]
    fn table_interpolates_periodically() {
        let w = Wave::Table {
            pos: vec![0.0, 0.5],
            val: vec![1.0, 2.0],
            phase: 0.0,
        };
        assert!((w.at(0.5 * PI) - 1.5).abs() < 1e-15);
        assert!((w.at(1.5 * PI) - 1.5).abs() < 1e-15);
        assert!((w.mean() - 1.5).abs() < 1e-15);
        let r = Wave::Rect {
            low: 1.0,
            high: 2.0,
            d: 0.6,
            phase: 0.0,
        };
        assert_eq!(r.at(2.0 * PI * 0.59), 2.0);
        assert_eq!(r.at(2.0 * PI * 0.61), 1.0);
        assert!((r.mean() - 1.6).abs() < 1e-15);
    }

    /// The documented rule: the highest harmonic r (counted from 1) with a nonzero
    /// amplitude, zeros above it ignored; 1 with none and for the other waveforms.
    #[test]
    fn the_top_harmonic_is_the_last_nonzero_r() {
        let f = |e: &[f64]| Wave::Fourier(e.iter().map(|e| (*e, 0.0)).collect());
        assert_eq!(f(&[0.2]).top_harmonic(), 1);
        assert_eq!(f(&[0.2, 0.0, 0.05, 0.0]).top_harmonic(), 3);
        assert_eq!(f(&[0.0, 0.1]).top_harmonic(), 2);
        assert_eq!(f(&[0.0, 0.0]).top_harmonic(), 1);
        assert_eq!(Wave::Constant(1.0).top_harmonic(), 1);
    }
}
