//! Tentative collisions along a piecewise-constant majorant
//! (docs/transmittance.md, "Flights"): free flights drawn as Exp(1)
//! optical depths of the majorant, t₀ = a, t_{i+1} at majorant depth
//! s_i + E_i, until the flight passes b. Also the point of a given
//! majorant depth, for the power series' majorant-proportional points.

use super::{Lookups, Piece, Problem};
use crate::uniform::Uniform;

/// A tentative collision: its position, the index of its piece, the
/// rate the flight ran at there and its reciprocal (computed once per
/// piece, so that estimators multiply instead of dividing per collision),
/// and the rate's optical depth from a to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    pub t: f64,
    pub piece: usize,
    pub rate: f64,
    pub inv_rate: f64,
    pub done: f64,
}

/// Walks the tentative collisions of flights over `p`'s segment at
/// `rate` (as [`Flights`]), calling `visit` at each in order with the
/// counter and the stream; `visit` returns false to stop the walk there (an estimator at its budget).
/// True when `visit` stopped it, false when the flights passed b.
///
/// The same collisions, draws and arithmetic as [`Flights::next`], with a
/// fast path where the majorant is one piece that covers the segment (the
/// canonical study's cells): one position, one depth and the piece's
/// rate in the loop, and nothing of the walk over pieces. Where a lookup
/// costs little, the walker's own state is a large share of an
/// estimate's time (docs/performance.md, "Harness and arithmetic").
#[inline(always)]
pub fn walk<F, V>(p: &Problem, rate: F, u: &mut dyn Uniform, l: &mut Lookups, mut visit: V) -> bool
where
    F: Fn(usize, &Piece) -> f64,
    V: FnMut(&mut Lookups, &mut dyn Uniform, Collision) -> bool,
{
    if let [q] = p.majorant {
        if q.t0 <= p.a && q.t1 >= p.b && p.b > p.a {
            let r = rate(0, q);
            let ri = 1.0 / r;
            let hi = q.t1.min(p.b);
            let mut t = p.a;
            let mut done = 0.0;
            loop {
                let e = l.exp1(u);
                // The flight lands inside when its depth is less than the
                // room left, r·(hi − t) (false for a NaN or zero rate, as
                // in [`Flights::next`]).
                if !(hi > t && r > 0.0 && e < r * (hi - t)) {
                    return false;
                }
                t += e * ri;
                done += e;
                let c = Collision {
                    t,
                    piece: 0,
                    rate: r,
                    inv_rate: ri,
                    done,
                };
                if !visit(l, u, c) {
                    return true;
                }
            }
        }
    }
    let mut f = Flights::new(p, rate);
    while let Some(c) = f.next(u, l) {
        if !visit(l, u, c) {
            return true;
        }
    }
    false
}

/// [`walk`] at the majorant: the flights of ordinary tracking.
#[inline(always)]
pub fn walk_majorant<V>(p: &Problem, u: &mut dyn Uniform, l: &mut Lookups, visit: V) -> bool
where
    V: FnMut(&mut Lookups, &mut dyn Uniform, Collision) -> bool,
{
    walk(p, |_, q| q.mu, u, l, visit)
}

/// The flights of one estimate, at the rate `rate(i, piece)` on piece i
/// (the majorant itself for ordinary tracking, μ̄ − μ_c for residual
/// tracking). The rate is asked once per piece, when the flight enters
/// it, and kept with the piece's clipped end.
pub struct Flights<'p, F: Fn(usize, &Piece) -> f64> {
    pieces: &'p [Piece],
    b: f64,
    idx: usize,
    t: f64,
    /// The rate's optical depth from a to the current position.
    done: f64,
    finished: bool,
    rate: F,
    /// The current piece's start, its end clipped to b, its rate and
    /// whether it reaches b.
    t0: f64,
    hi: f64,
    r: f64,
    ri: f64,
    last: bool,
}

impl<'p, F: Fn(usize, &Piece) -> f64> Flights<'p, F> {
    /// Flights over `p`'s segment at `rate`. Always inlined: out of line,
    /// the walker's state is returned through memory and every flight
    /// then loads and stores its fields there instead of keeping them in
    /// registers (residual ratio tracking's walker was not inlined).
    #[inline(always)]
    pub fn new(p: &Problem<'p>, rate: F) -> Self {
        let idx = p
            .majorant
            .iter()
            .position(|q| q.t1 > p.a)
            .unwrap_or(p.majorant.len());
        let mut f = Flights {
            pieces: p.majorant,
            b: p.b,
            idx,
            t: p.a,
            done: 0.0,
            finished: p.b.partial_cmp(&p.a) != Some(std::cmp::Ordering::Greater),
            rate,
            t0: 0.0,
            hi: 0.0,
            r: 0.0,
            ri: 0.0,
            last: true,
        };
        if !f.enter() {
            f.finished = true;
        }
        f
    }

    /// Loads piece `idx`; false when there is none.
    #[inline]
    fn enter(&mut self) -> bool {
        match self.pieces.get(self.idx) {
            Some(q) => {
                self.t0 = q.t0;
                self.hi = q.t1.min(self.b);
                self.r = (self.rate)(self.idx, q);
                self.ri = 1.0 / self.r;
                self.last = q.t1 >= self.b;
                true
            }
            None => false,
        }
    }

    /// The next tentative collision inside [a, b), or `None` once the
    /// flight passes b (one uniform and one counted logarithm per
    /// flight).
    #[inline]
    pub fn next(&mut self, u: &mut dyn Uniform, l: &mut Lookups) -> Option<Collision> {
        if self.finished {
            return None;
        }
        let mut e = l.exp1(u);
        loop {
            // max(t, t₀), which is t itself after the first flight of a
            // piece: the test is predicted and keeps the max off the
            // chain from one collision's position to the next (the same
            // value: max returns t whenever t ≥ t₀).
            let lo = if self.t >= self.t0 {
                self.t
            } else {
                self.t.max(self.t0)
            };
            let hi = self.hi;
            let rate = self.r;
            if hi > lo && rate > 0.0 {
                let room = rate * (hi - lo);
                if e < room {
                    self.t = lo + e * self.ri;
                    self.done += e;
                    return Some(Collision {
                        t: self.t,
                        piece: self.idx,
                        rate,
                        inv_rate: self.ri,
                        done: self.done,
                    });
                }
                e -= room;
                self.done += room;
            }
            self.t = hi.max(self.t);
            if self.last {
                break;
            }
            self.idx += 1;
            if !self.enter() {
                break;
            }
        }
        self.finished = true;
        None
    }
}

/// Points of [a, b) at given majorant depths ([`at_depth`]), with a fast
/// path for a one-piece majorant: its start, clipped end and 1/μ̄ are
/// found once per estimate (its clipped end is then not NaN: the
/// comparison that admits it fails for NaN).
pub struct Points<'p> {
    p: Problem<'p>,
    one: Option<(f64, f64, f64)>,
}

impl<'p> Points<'p> {
    /// The points of `p`'s segment.
    pub fn new(p: &Problem<'p>) -> Self {
        let one = match p.majorant {
            [q] if q.mu > 0.0 && q.t1.min(p.b) > q.t0.max(p.a) => {
                Some((q.t0.max(p.a), q.t1.min(p.b), 1.0 / q.mu))
            }
            _ => None,
        };
        Points { p: *p, one }
    }

    /// The point at majorant depth `s` ∈ [0, τ̄) and 1/μ̄ there.
    #[inline(always)]
    pub fn at(&self, s: f64) -> (f64, f64) {
        match self.one {
            // hi is not NaN here, so `at_most` is `min`.
            Some((lo, hi, inv)) => (super::at_most(lo + s * inv, hi), inv),
            None => {
                let (x, mu) = at_depth(&self.p, s);
                (x, 1.0 / mu)
            }
        }
    }
}

/// The point of [a, b) at majorant depth `s` ∈ [0, τ̄), with its majorant:
/// a uniform s gives a point with density μ̄(t)/τ̄.
#[inline]
pub fn at_depth(p: &Problem, mut s: f64) -> (f64, f64) {
    let mut last = (p.a, 0.0);
    for q in p.majorant {
        let lo = q.t0.max(p.a);
        let hi = q.t1.min(p.b);
        if hi <= lo || q.mu <= 0.0 {
            continue;
        }
        let room = q.mu * (hi - lo);
        if s < room {
            return ((lo + s / q.mu).min(hi), q.mu);
        }
        s -= room;
        last = (hi, q.mu);
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uniform::Seeded;

    #[test]
    fn flights_cross_piece_boundaries_and_stop_at_b() {
        let sigma = |_t: f64| 0.0;
        let m = [
            Piece {
                t0: 0.0,
                t1: 1.0,
                mu: 3.0,
            },
            Piece {
                t0: 1.0,
                t1: 2.0,
                mu: 0.0,
            },
            Piece {
                t0: 2.0,
                t1: 4.0,
                mu: 1.0,
            },
        ];
        let p = Problem {
            a: 0.5,
            b: 3.0,
            sigma: &sigma,
            majorant: &m,
            minorant: &[],
        };
        let mut u = Seeded::new(3);
        let mut n = 0u64;
        let runs = 20000;
        for _ in 0..runs {
            let mut l = Lookups::new(&sigma, super::super::Budget::default());
            let mut f = Flights::new(&p, |_, q| q.mu);
            while let Some(c) = f.next(&mut u, &mut l) {
                assert!((0.5..3.0).contains(&c.t) && !(1.0..2.0).contains(&c.t));
                n += 1;
            }
        }
        // τ̄ = 1.5 + 1 = 2.5 expected collisions; SE ≈ sqrt(2.5/20000).
        let mean = n as f64 / runs as f64;
        assert!(
            (mean - 2.5).abs() < 5.0 * (2.5f64 / runs as f64).sqrt(),
            "{mean}"
        );
    }

    /// The walker's one-piece loop gives the collisions of the walk over
    /// pieces: the same positions and depths, bit for bit, from the same
    /// draws, on one-piece majorants that cover the segment (some
    /// reaching past it), at rates with about 0.3 to 60 collisions per
    /// walk.
    #[test]
    fn the_one_piece_walk_is_the_walk_over_pieces() {
        let sigma = |_t: f64| 0.0;
        let mut compared = 0u64;
        for (a, b, t0, t1, mu) in [
            (0.0, 1.0, 0.0, 1.0, 3.0),
            (0.25, 0.75, 0.0, 1.0, 0.7),
            (-2.0, 5.0, -2.0, 9.0, 8.5),
            (1.0, 1.5, 0.5, 1.5, 120.0),
        ] {
            let m = [Piece { t0, t1, mu }];
            let p = Problem {
                a,
                b,
                sigma: &sigma,
                majorant: &m,
                minorant: &[],
            };
            let (mut uw, mut uf) = (Seeded::new(5), Seeded::new(5));
            for _ in 0..2000 {
                let mut lw = Lookups::new(&sigma, super::super::Budget::default());
                let mut seen = Vec::new();
                let cut = walk_majorant(&p, &mut uw, &mut lw, |_, _, c| {
                    seen.push(c);
                    true
                });
                assert!(!cut);
                let mut lf = Lookups::new(&sigma, super::super::Budget::default());
                let mut f = Flights::new(&p, |_, q| q.mu);
                let mut want = Vec::new();
                while let Some(c) = f.next(&mut uf, &mut lf) {
                    want.push(c);
                }
                assert_eq!(seen, want, "[{a}, {b}) at {mu}");
                assert_eq!(lw.lns, lf.lns);
                compared += seen.len() as u64 + 1;
            }
            assert_eq!(uw.next().to_bits(), uf.next().to_bits(), "draws");
        }
        // About 2000·(3 + 0.35 + 59.5 + 60) collisions and 4·2000 walk
        // ends: 2.5e5.
        assert!(compared > 200_000, "{compared}");
    }

    /// A walk stops where its visitor says, with the draws taken so far.
    #[test]
    fn a_walk_stops_where_its_visitor_stops_it() {
        let sigma = |_t: f64| 0.0;
        let m = Piece::constant(0.0, 1.0, 50.0);
        let two = [
            Piece {
                t0: 0.0,
                t1: 0.5,
                mu: 50.0,
            },
            Piece {
                t0: 0.5,
                t1: 1.0,
                mu: 50.0,
            },
        ];
        for maj in [&m[..], &two[..]] {
            let p = Problem {
                a: 0.0,
                b: 1.0,
                sigma: &sigma,
                majorant: maj,
                minorant: &[],
            };
            let mut u = Seeded::new(9);
            let mut l = Lookups::new(&sigma, super::super::Budget::default());
            let mut n = 0;
            let cut = walk_majorant(&p, &mut u, &mut l, |_, _, _| {
                n += 1;
                n < 3
            });
            assert!(cut, "{} pieces", maj.len());
            assert_eq!((n, l.lns), (3, 3), "{} pieces", maj.len());
        }
    }
}
