//! Second-order forward-mode derivatives over a window of five knot intervals: a [`Jet5`] holds
//! a value with its gradient and Hessian with respect to `h_{s-2}..h_{s+2}`. The exact velocity
//! terms of the barrier ([`crate::optimize`]) map their derivatives to the window through the
//! jets of eight forms (products, reciprocals and a square root of interval sums): the chain rule
//! gives them exactly, without a hand-expanded formula per form.
//!
//! Precondition of every operation: finite inputs (a reciprocal of zero or a square root of a
//! negative number gives non-finite parts, which the barrier rejects with its domain checks).

/// Lower triangle of a symmetric 5x5, row by row (`(u, v)`, `v <= u`, at `u (u + 1) / 2 + v`).
pub type L5 = [f64; 15];

/// A value `v` with its gradient `g` and Hessian `h` (lower triangle) in five variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet5 {
    pub v: f64,
    pub g: [f64; 5],
    pub h: L5,
}

impl Jet5 {
    /// The constant `c`.
    #[inline]
    pub fn constant(c: f64) -> Self {
        Jet5 {
            v: c,
            g: [0.0; 5],
            h: [0.0; 15],
        }
    }

    /// The sum of the window's variables at `positions` (value `value`, which the caller forms
    /// in its own order of additions): a linear form, gradient 1 at those positions.
    #[inline]
    pub fn linear(value: f64, positions: &[usize]) -> Self {
        let mut j = Jet5::constant(value);
        for &p in positions {
            j.g[p] = 1.0;
        }
        j
    }

    /// `self * other`.
    #[inline]
    pub fn mul(&self, o: &Jet5) -> Jet5 {
        let mut out = Jet5::constant(self.v * o.v);
        for u in 0..5 {
            out.g[u] = self.v * o.g[u] + o.v * self.g[u];
        }
        let mut idx = 0;
        for u in 0..5 {
            for v in 0..=u {
                out.h[idx] =
                    self.v * o.h[idx] + o.v * self.h[idx] + self.g[u] * o.g[v] + o.g[u] * self.g[v];
                idx += 1;
            }
        }
        out
    }

    /// `f(self)` for a scalar function with `f(v) = f0`, `f'(v) = f1`, `f''(v) = f2`.
    #[inline]
    pub fn chain(&self, f0: f64, f1: f64, f2: f64) -> Jet5 {
        let mut out = Jet5::constant(f0);
        for u in 0..5 {
            out.g[u] = f1 * self.g[u];
        }
        let mut idx = 0;
        for u in 0..5 {
            for v in 0..=u {
                out.h[idx] = f1 * self.h[idx] + f2 * self.g[u] * self.g[v];
                idx += 1;
            }
        }
        out
    }

    /// `1 / self` (value `1.0 / v`).
    #[inline]
    pub fn recip(&self) -> Jet5 {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }

    /// `sqrt(self)` (value `v.sqrt()`).
    #[inline]
    pub fn sqrt(&self) -> Jet5 {
        let s = self.v.sqrt();
        let d1 = 0.5 / s;
        self.chain(s, d1, -0.5 * d1 / self.v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A function of five variables built from every operation, and its value by plain floats.
    fn build(x: &[f64; 5]) -> Jet5 {
        let a = Jet5::linear(x[0] + x[1] + x[2], &[0, 1, 2]);
        let b = Jet5::linear(x[3], &[3]);
        let c = Jet5::linear(x[2] + x[4], &[2, 4]);
        a.recip().mul(&b).mul(&c).sqrt().mul(&b.recip())
    }

    fn plain(x: &[f64; 5]) -> f64 {
        let a = x[0] + x[1] + x[2];
        let c = x[2] + x[4];
        ((x[3] / a) * c).sqrt() / x[3]
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let x = [0.3, 0.5, 0.2, 0.9, 0.4];
        let j = build(&x);
        assert!((j.v - plain(&x)).abs() < 1e-15);
        let e = 1e-5;
        for u in 0..5 {
            let (mut xp, mut xm) = (x, x);
            xp[u] += e;
            xm[u] -= e;
            let fd = (plain(&xp) - plain(&xm)) / (2.0 * e);
            assert!((fd - j.g[u]).abs() < 1e-8, "grad {u}: {fd} vs {}", j.g[u]);
            let (gp, gm) = (build(&xp).g, build(&xm).g);
            for v in 0..=u {
                let fd2 = (gp[v] - gm[v]) / (2.0 * e);
                let hv = j.h[u * (u + 1) / 2 + v];
                assert!((fd2 - hv).abs() < 1e-7, "hess ({u},{v}): {fd2} vs {hv}");
            }
        }
    }
}
