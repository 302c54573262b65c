//! The sparse LLE cost matrix `M = (I − W)ᵀ(I − W)` and the k-NN graph checks.

use rayon::prelude::*;

use crate::LleError;

/// A square sparse matrix in compressed-row form (symmetric here, so also compressed-column).
#[derive(Debug, Clone)]
pub(crate) struct Csr {
    pub n: usize,
    pub row_ptr: Vec<usize>,
    pub col: Vec<u32>,
    pub val: Vec<f64>,
}

impl Csr {
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.val.len()
    }

    /// `y = M x` for a row-major `n × b` block `x`.
    pub fn mul_block(&self, x: &[f64], b: usize, y: &mut [f64]) {
        assert_eq!(x.len(), self.n * b);
        assert_eq!(y.len(), self.n * b);
        y.par_chunks_mut(b).enumerate().with_min_len(256).for_each(|(r, yr)| {
            yr.iter_mut().for_each(|v| *v = 0.0);
            for p in self.row_ptr[r]..self.row_ptr[r + 1] {
                let c = self.col[p] as usize;
                let v = self.val[p];
                let xc = &x[c * b..(c + 1) * b];
                for (o, xi) in yr.iter_mut().zip(xc) {
                    *o += v * xi;
                }
            }
        });
    }

    /// Largest absolute row sum (the ∞-norm, an upper bound of the spectral radius).
    pub fn norm_inf(&self) -> f64 {
        (0..self.n)
            .into_par_iter()
            .map(|r| self.val[self.row_ptr[r]..self.row_ptr[r + 1]].iter().map(|v| v.abs()).sum::<f64>())
            .reduce(|| 0.0, f64::max)
    }

    /// The diagonal.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n)
            .map(|r| {
                (self.row_ptr[r]..self.row_ptr[r + 1])
                    .find(|&p| self.col[p] as usize == r)
                    .map_or(0.0, |p| self.val[p])
            })
            .collect()
    }
}

/// Assembles `M = (I − W)ᵀ(I − W)` from the neighbour table (`n × k`, row-major) and the
/// matching weights. Column `c` of `M` is `Σ_i a_i[c] a_i` over the rows `a_i = e_i − Σ_j w_ij e_nij`
/// of `I − W` whose support contains `c`; columns are assembled in parallel.
pub(crate) fn cost_matrix(n: usize, k: usize, neighbours: &[u32], weights: &[f64]) -> Csr {
    assert_eq!(neighbours.len(), n * k);
    assert_eq!(weights.len(), n * k);
    // Incidence: for each c, the rows i whose support contains c, with coefficient a_i[c].
    let mut count = vec![0usize; n + 1];
    for i in 0..n {
        count[i + 1] += 1;
        for &c in &neighbours[i * k..(i + 1) * k] {
            count[c as usize + 1] += 1;
        }
    }
    for c in 0..n {
        count[c + 1] += count[c];
    }
    let mut fill = count.clone();
    let mut inc_row = vec![0u32; count[n]];
    let mut inc_coef = vec![0.0f64; count[n]];
    for i in 0..n {
        inc_row[fill[i]] = i as u32;
        inc_coef[fill[i]] = 1.0;
        fill[i] += 1;
        for j in 0..k {
            let c = neighbours[i * k + j] as usize;
            inc_row[fill[c]] = i as u32;
            inc_coef[fill[c]] = -weights[i * k + j];
            fill[c] += 1;
        }
    }
    drop(fill);
    let columns: Vec<Vec<(u32, f64)>> = (0..n)
        .into_par_iter()
        .with_min_len(512)
        .map(|c| {
            let mut acc: Vec<(u32, f64)> = Vec::with_capacity((count[c + 1] - count[c]) * (k + 1));
            for p in count[c]..count[c + 1] {
                let i = inc_row[p] as usize;
                let ac = inc_coef[p];
                acc.push((i as u32, ac));
                for j in 0..k {
                    acc.push((neighbours[i * k + j], -weights[i * k + j] * ac));
                }
            }
            acc.sort_unstable_by_key(|e| e.0);
            let mut out: Vec<(u32, f64)> = Vec::with_capacity(acc.len());
            for (r, v) in acc {
                match out.last_mut() {
                    Some(last) if last.0 == r => last.1 += v,
                    _ => out.push((r, v)),
                }
            }
            out
        })
        .collect();
    let mut row_ptr = Vec::with_capacity(n + 1);
    row_ptr.push(0);
    let total: usize = columns.iter().map(Vec::len).sum();
    let mut col = Vec::with_capacity(total);
    let mut val = Vec::with_capacity(total);
    for c in columns {
        for (r, v) in c {
            col.push(r);
            val.push(v);
        }
        row_ptr.push(col.len());
    }
    Csr { n, row_ptr, col, val }
}

/// Connected components of the undirected k-NN graph; an error when there is more than one.
pub(crate) fn check_connected(n: usize, k: usize, neighbours: &[u32]) -> Result<(), LleError> {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            let g = p[p[x as usize] as usize];
            p[x as usize] = g;
            x = g;
        }
        x
    }
    for i in 0..n {
        for &j in &neighbours[i * k..(i + 1) * k] {
            let (a, b) = (find(&mut parent, i as u32), find(&mut parent, j));
            if a != b {
                let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                parent[hi as usize] = lo;
            }
        }
    }
    let mut size = vec![0usize; n];
    for i in 0..n {
        let r = find(&mut parent, i as u32);
        size[r as usize] += 1;
    }
    let roots: Vec<usize> = (0..n).filter(|&i| size[i] > 0).collect();
    if roots.len() > 1 {
        let smallest = *roots.iter().min_by_key(|&&r| (size[r], r)).expect("non-empty");
        let example_row =
            (0..n).find(|&i| find(&mut parent, i as u32) as usize == smallest).unwrap_or(smallest);
        return Err(LleError::Disconnected {
            neighbors: k,
            components: roots.len(),
            example_row,
            example_size: size[smallest],
        });
    }
    Ok(())
}
