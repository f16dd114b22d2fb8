//! Symmetric banded matrices and their Cholesky factorisation, for the Newton steps of
//! [`crate::optimize`].
//!
//! Every constraint of problem (8) touches at most four consecutive knot intervals (a jerk
//! bound five), so the Hessian of the barrier is banded with half-bandwidth 3 (or 4): an
//! `n x n` system costs `O(n bw^2)` to factor and `O(n bw)` to solve. nalgebra's Cholesky is
//! dense (`O(n^3)`), so this small band solver stands in for it here.

// Numerical loops over band indices read clearer with ranges; `!(x > 0.0)` is deliberate
// (it also rejects NaN).
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

/// A symmetric `n x n` matrix with half-bandwidth `bw`, lower band stored row by row:
/// entry `(i, i - b)` for `b = 0..=bw` at `data[i * (bw + 1) + b]`.
#[derive(Debug, Clone, Default)]
pub struct SymBanded {
    pub n: usize,
    pub bw: usize,
    pub data: Vec<f64>,
    /// In a Cholesky factor, the reciprocals of its diagonal (empty otherwise).
    pub inv_diag: Vec<f64>,
}

impl SymBanded {
    /// The zero matrix.
    pub fn zeros(n: usize, bw: usize) -> Self {
        SymBanded {
            n,
            bw,
            data: vec![0.0; n * (bw + 1)],
            inv_diag: Vec::new(),
        }
    }

    /// Makes this the `n x n` zero matrix of half-bandwidth `bw`, keeping the allocation.
    pub fn reset(&mut self, n: usize, bw: usize) {
        self.n = n;
        self.bw = bw;
        self.data.clear();
        self.data.resize(n * (bw + 1), 0.0);
    }

    /// Sets every entry to zero (keeps the allocation).
    pub fn clear(&mut self) {
        self.data.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Adds `v` to entry `(i, j)` (and so to `(j, i)`); precondition `|i - j| <= bw`.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(r - c <= self.bw);
        self.data[r * (self.bw + 1) + (r - c)] += v;
    }

    /// Entry `(i, j)` (zero outside the band).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        if r - c > self.bw {
            0.0
        } else {
            self.data[r * (self.bw + 1) + (r - c)]
        }
    }

    /// Cholesky factor `L` (lower, same band) of `self + shift * I` into `out`. Returns `false`
    /// if the shifted matrix is not (numerically) positive definite.
    pub fn cholesky_into(&self, shift: f64, out: &mut SymBanded) -> bool {
        self.cholesky_scaled_into(shift, 0.0, out)
    }

    /// Cholesky factor of `self + shift * I + rel * diag(|self|)` into `out` (see
    /// [`SymBanded::cholesky_into`]). The factor also keeps the reciprocals of its diagonal, so
    /// that a row costs one square root and one division (the solve divides by none).
    pub fn cholesky_scaled_into(&self, shift: f64, rel: f64, out: &mut SymBanded) -> bool {
        let n = self.n;
        out.n = n;
        out.bw = self.bw;
        out.data.resize(self.data.len(), 0.0);
        out.inv_diag.resize(n, 0.0);
        // Half-bandwidths 3 (the barrier) and 4 (with a jerk bound) with the band's length
        // known at compile time, so that full rows unroll; the operations and their order are
        // those of the general loop.
        match self.bw {
            3 => self.cholesky_band::<3>(shift, rel, out),
            4 => self.cholesky_band::<4>(shift, rel, out),
            _ => self.cholesky_general(shift, rel, out),
        }
    }

    #[inline(always)]
    fn cholesky_band<const B: usize>(&self, shift: f64, rel: f64, out: &mut SymBanded) -> bool {
        let w = B + 1;
        let n = self.n;
        // The first B rows (partial band) through the general row.
        for i in 0..B.min(n) {
            let a = self.data[i * w];
            let s = self.factor_row(i, a + shift + rel * a.abs(), out);
            if !(s > 0.0 && s.is_finite()) {
                return false;
            }
            let l = s.sqrt();
            out.data[i * w] = l;
            out.inv_diag[i] = 1.0 / l;
        }
        if n <= B {
            return true;
        }
        let src = &self.data[..n * w];
        let (dst, inv) = (&mut out.data[..n * w], &mut out.inv_diag[..n]);
        // The factor's last B rows and their diagonals' reciprocals ride along in `prev` and
        // `inv_prev` (registers), so that each row reads them without a round trip through
        // memory (the same operands, the same operations).
        let mut prev = [[0.0f64; 8]; B];
        let mut inv_prev = [0.0f64; B];
        for jj in 0..B {
            prev[jj][..w].copy_from_slice(&dst[jj * w..jj * w + w]);
            inv_prev[jj] = inv[jj];
        }
        for i in B..n {
            let row = i * w;
            let srow = &src[row..row + w];
            let a = srow[0];
            let mut s = a + shift + rel * a.abs();
            // L[i][j] for j = i - B + jj: (A[i][j] - sum_{kk < jj} L[i][k] L[j][k]) / L[j][j].
            let mut l = [0.0f64; B];
            for jj in 0..B {
                let pj = &prev[jj];
                let mut t = srow[B - jj];
                for kk in 0..jj {
                    t -= l[kk] * pj[jj - kk];
                }
                l[jj] = t * inv_prev[jj];
            }
            let mut cur = [0.0f64; 8];
            for jj in 0..B {
                cur[B - jj] = l[jj];
            }
            for lv in l {
                s -= lv * lv;
            }
            if !(s > 0.0 && s.is_finite()) {
                return false;
            }
            let lv = s.sqrt();
            cur[0] = lv;
            let il = 1.0 / lv;
            dst[row..row + w].copy_from_slice(&cur[..w]);
            inv[i] = il;
            prev.copy_within(1.., 0);
            prev[B - 1] = cur;
            inv_prev.copy_within(1.., 0);
            inv_prev[B - 1] = il;
        }
        true
    }

    /// Row `i` of the factor left of the diagonal, `L[i][j] = (A[i][j] - sum_{k < j} L[i][k]
    /// L[j][k]) / L[j][j]`, into `out`; returns `s` (the shifted diagonal) minus their squares.
    fn factor_row(&self, i: usize, mut s: f64, out: &mut SymBanded) -> f64 {
        let w = self.bw + 1;
        let row = i * w;
        let j0 = i.saturating_sub(self.bw);
        for j in j0..i {
            let mut t = self.data[row + (i - j)];
            for k in j0..j {
                t -= out.data[row + (i - k)] * out.data[j * w + (j - k)];
            }
            out.data[row + (i - j)] = t * out.inv_diag[j];
        }
        for k in j0..i {
            let l = out.data[row + (i - k)];
            s -= l * l;
        }
        s
    }

    fn cholesky_general(&self, shift: f64, rel: f64, out: &mut SymBanded) -> bool {
        let (n, bw) = (self.n, self.bw);
        let w = bw + 1;
        for i in 0..n {
            let row = i * w;
            let a = self.data[row];
            let s = self.factor_row(i, a + shift + rel * a.abs(), out);
            if !(s > 0.0 && s.is_finite()) {
                return false;
            }
            let l = s.sqrt();
            out.data[row] = l;
            out.inv_diag[i] = 1.0 / l;
        }
        true
    }

    /// Solves `L L^T z = rhs` in place, `self` being a factor from [`SymBanded::cholesky_into`].
    pub fn solve_factored(&self, rhs: &mut [f64]) {
        match self.bw {
            3 => self.solve_band::<3>(rhs),
            4 => self.solve_band::<4>(rhs),
            _ => self.solve_general(rhs),
        }
    }

    /// [`SymBanded::solve_factored`] with the half-bandwidth known at compile time (the same
    /// operations in the same order as the general loop).
    #[inline(always)]
    fn solve_band<const B: usize>(&self, rhs: &mut [f64]) {
        let n = self.n;
        let w = B + 1;
        let (data, inv) = (&self.data[..n * w], &self.inv_diag[..n]);
        let rhs = &mut rhs[..n];
        for i in 0..B.min(n) {
            let mut s = rhs[i];
            for k in 0..i {
                s -= data[i * w + (i - k)] * rhs[k];
            }
            rhs[i] = s * inv[i];
        }
        // The last B solved entries ride along in `back` (registers), so that each row reads
        // its predecessors without a round trip through memory (the same operands).
        if n > B {
            let mut back = [0.0f64; B];
            back.copy_from_slice(&rhs[..B]);
            for i in B..n {
                let r = &data[i * w..i * w + w];
                let mut s = rhs[i];
                for kk in 0..B {
                    s -= r[B - kk] * back[kk];
                }
                let z = s * inv[i];
                rhs[i] = z;
                back.copy_within(1.., 0);
                back[B - 1] = z;
            }
        }
        // Backward: the rows within B of the end in full, then with the next B solved entries
        // in `ahead`.
        let tail = n.saturating_sub(B);
        for i in (tail..n).rev() {
            let mut s = rhs[i];
            for k in i + 1..n {
                s -= data[k * w + (k - i)] * rhs[k];
            }
            rhs[i] = s * inv[i];
        }
        if n > B {
            let mut ahead = [0.0f64; B];
            ahead.copy_from_slice(&rhs[tail..]);
            for i in (0..tail).rev() {
                let rows = &data[(i + 1) * w..(i + 1 + B) * w];
                let mut s = rhs[i];
                for kk in 1..=B {
                    s -= rows[(kk - 1) * w + kk] * ahead[kk - 1];
                }
                let z = s * inv[i];
                rhs[i] = z;
                ahead.copy_within(..B - 1, 1);
                ahead[0] = z;
            }
        }
    }

    fn solve_general(&self, rhs: &mut [f64]) {
        let (n, bw) = (self.n, self.bw);
        let w = bw + 1;
        for i in 0..n {
            let mut s = rhs[i];
            for k in i.saturating_sub(bw)..i {
                s -= self.data[i * w + (i - k)] * rhs[k];
            }
            rhs[i] = s * self.inv_diag[i];
        }
        for i in (0..n).rev() {
            let mut s = rhs[i];
            for k in i + 1..(i + bw + 1).min(n) {
                s -= self.data[k * w + (k - i)] * rhs[k];
            }
            rhs[i] = s * self.inv_diag[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// The unrolled half-bandwidths 3 and 4 (the factor's last rows and the solved entries
    /// kept in registers) give the general loops' numbers bit for bit, for every size from 1
    /// to 14 and for matrices whose factorisation fails at some row (both refuse).
    #[test]
    fn band_kernels_equal_the_general_loops() {
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for bw in [3usize, 4] {
            for n in 1..=14usize {
                for case in 0..6 {
                    let mut a = SymBanded::zeros(n, bw);
                    for i in 0..n {
                        for j in i.saturating_sub(bw)..=i {
                            let v = if i == j { 2.0 + 3.0 * rnd() } else { rnd() };
                            a.add(i, j, v);
                        }
                    }
                    let rel = if case % 2 == 0 {
                        0.0
                    } else {
                        0.05 * (case as f64)
                    };
                    let mut l = SymBanded::zeros(0, bw);
                    let mut lg = SymBanded::zeros(0, bw);
                    lg.n = n;
                    lg.bw = bw;
                    lg.data.resize(a.data.len(), 0.0);
                    lg.inv_diag.resize(n, 0.0);
                    let ok = a.cholesky_scaled_into(0.0, rel, &mut l);
                    assert_eq!(ok, a.cholesky_general(0.0, rel, &mut lg), "bw {bw} n {n}");
                    if !ok {
                        continue;
                    }
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&l.data), bits(&lg.data), "bw {bw} n {n} case {case}");
                    assert_eq!(bits(&l.inv_diag), bits(&lg.inv_diag), "bw {bw} n {n}");
                    let b: Vec<f64> = (0..n).map(|_| rnd()).collect();
                    let (mut z1, mut z2) = (b.clone(), b);
                    l.solve_factored(&mut z1);
                    lg.solve_general(&mut z2);
                    assert_eq!(bits(&z1), bits(&z2), "bw {bw} n {n} case {case}");
                }
            }
        }
    }

    #[test]
    fn banded_cholesky_matches_dense_solve() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for &(n, bw) in &[
            (1usize, 3usize),
            (5, 3),
            (40, 3),
            (33, 4),
            (3, 4),
            (7, 1),
            (9, 2),
        ] {
            let mut a = SymBanded::zeros(n, bw);
            let mut dense = DMatrix::<f64>::zeros(n, n);
            for i in 0..n {
                for j in i.saturating_sub(bw)..=i {
                    let v = if i == j { 4.0 + bw as f64 } else { rnd() };
                    a.add(i, j, v);
                    dense[(i, j)] += v;
                    if i != j {
                        dense[(j, i)] += v;
                    }
                }
            }
            let b: Vec<f64> = (0..n).map(|_| rnd()).collect();
            let mut l = SymBanded::zeros(0, bw);
            assert!(a.cholesky_into(0.0, &mut l));
            let mut z = b.clone();
            l.solve_factored(&mut z);
            let want = dense
                .clone()
                .lu()
                .solve(&DVector::from_vec(b.clone()))
                .unwrap();
            for i in 0..n {
                assert!((z[i] - want[i]).abs() < 1e-12, "n={n} bw={bw} i={i}");
            }
            // The unrolled half-bandwidths give the general loop's numbers bit for bit.
            let mut lg = SymBanded::zeros(0, bw);
            lg.n = n;
            lg.bw = bw;
            lg.data.resize(a.data.len(), 0.0);
            lg.inv_diag.resize(n, 0.0);
            assert!(a.cholesky_general(0.0, 0.1, &mut lg));
            assert!(a.cholesky_scaled_into(0.0, 0.1, &mut l));
            assert_eq!(l.data, lg.data);
            assert_eq!(l.inv_diag, lg.inv_diag);
            let (mut z1, mut z2) = (b.clone(), b.clone());
            l.solve_factored(&mut z1);
            lg.solve_general(&mut z2);
            assert_eq!(z1, z2);
            // An indefinite matrix is refused, and a shift repairs it.
            let mut bad = a.clone();
            bad.add(n / 2, n / 2, -100.0);
            assert!(!bad.cholesky_into(0.0, &mut l));
            assert!(bad.cholesky_into(200.0, &mut l));
        }
    }
}
