//! Step 1, anisotropic FEMWARP.
//!
//! The P1 stiffness matrix of `-α u_xx - β u_yy` is assembled on the
//! *initial* mesh, split into interior (I) and fixed (B) blocks, and
//! `A_II x̂_I = -A_IB x̂_B` is solved for both coordinates with one sparse
//! Cholesky factorization (faer's supernodal/simplicial `Llt`, AMD
//! fill-reducing ordering) and one two-column solve.

use std::time::Instant;

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, Par, Side};
use thiserror::Error;

/// Why FEMWARP could not run.
#[derive(Debug, Error, PartialEq)]
pub enum FemwarpError {
    /// A triangle of the initial mesh is not strictly counter-clockwise.
    #[error("initial triangle {triangle} is inverted or flat")]
    InvertedInitial {
        /// Triangle index.
        triangle: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {vertex}, but there are only {n_vertices}")]
    BadIndex {
        /// Triangle index.
        triangle: usize,
        /// The vertex index.
        vertex: u32,
        /// Number of vertices.
        n_vertices: usize,
    },
    /// `fixed` / positions lengths differ.
    #[error("{what} has {got} entries, expected {expected}")]
    Length {
        /// Which array.
        what: &'static str,
        /// Its length.
        got: usize,
        /// Number of vertices.
        expected: usize,
    },
    /// Coefficients must be finite, non-negative and not both zero.
    #[error("coefficients alpha = {alpha}, beta = {beta} are not usable")]
    BadCoefficients {
        /// α.
        alpha: f64,
        /// β.
        beta: f64,
    },
    /// The interior block is not positive definite (an interior vertex not
    /// connected to any fixed vertex along the operator's directions).
    #[error("the FEMWARP matrix is singular: {0}")]
    Factorization(String),
}

/// The coefficients (α, β) of `-α u_xx - β u_yy`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Coefficients {
    /// Weight of `u_xx`.
    pub alpha: f64,
    /// Weight of `u_yy`.
    pub beta: f64,
}

impl Coefficients {
    /// Classic (isotropic) FEMWARP, the Laplacian.
    pub const ISOTROPIC: Coefficients = Coefficients {
        alpha: 1.0,
        beta: 1.0,
    };

    /// The paper's rule made robust to cancelling motions: α and β are the
    /// sums of absolute x and y displacements of the moved vertices,
    /// normalized so the larger is 1, then raised to at least `floor`
    /// (0 keeps them as they are); α = β = 1 when nothing moves.
    ///
    /// Absolute sums give the paper's choices on its cases (a bar moving in
    /// y: (0, 1); bodies moving in x: (1, 0)) and do not vanish when bodies
    /// move apart symmetrically, where the paper's signed sums cancel.
    pub fn from_displacements(
        initial: &[[f64; 2]],
        targets: &[(u32, [f64; 2])],
        floor: f64,
    ) -> Coefficients {
        let (mut sx, mut sy) = (0.0f64, 0.0f64);
        for &(v, t) in targets {
            if let Some(p) = initial.get(v as usize) {
                sx += (t[0] - p[0]).abs();
                sy += (t[1] - p[1]).abs();
            }
        }
        let m = sx.max(sy);
        if m.is_nan() || m <= 0.0 || !m.is_finite() {
            return Self::ISOTROPIC;
        }
        let f = floor.clamp(0.0, 1.0);
        Coefficients {
            alpha: (sx / m).max(f),
            beta: (sy / m).max(f),
        }
    }
}

/// Seconds spent in the phases of one FEMWARP run.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FemwarpTimings {
    /// Element loop and sparse matrix construction.
    pub assemble: f64,
    /// Symbolic analysis (ordering) and numeric Cholesky.
    pub factor: f64,
    /// Right-hand sides and the two-column solve.
    pub solve: f64,
}

/// Which Cholesky kernel the symbolic analysis selects.
const SUPERNODAL: SupernodalThreshold = SupernodalThreshold::FORCE_SUPERNODAL;

/// The symbolic Cholesky analysis (fill-reducing ordering and factor
/// structure) of a FEMWARP operator: it depends only on the connectivity
/// and the fixed set, so the sub-steps of one motion share it.
#[derive(Clone, Debug)]
pub struct SymbolicFactor(Arc<SymbolicCholesky<usize>>);

/// A factorized FEMWARP operator on one mesh; solves for any boundary
/// positions (used again by the sub-step fallback).
pub struct Femwarp {
    n_vertices: usize,
    /// vertex → interior index, or `u32::MAX` for fixed vertices.
    interior_index: Vec<u32>,
    interior: Vec<u32>,
    /// Entries of A_IB: (interior index, fixed vertex, value), summed.
    a_ib: Vec<(u32, u32, f64)>,
    /// Values of the Cholesky factor (layout of `symbolic`).
    factor: Vec<f64>,
    symbolic: Option<SymbolicFactor>,
    /// Phase timings of construction (assemble, factor).
    pub timings: FemwarpTimings,
}

impl Femwarp {
    /// Assembles and factorizes the operator on `positions` / `triangles`
    /// with vertices where `fixed[v]` held at their prescribed positions.
    pub fn new(
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        fixed: &[bool],
        coef: Coefficients,
    ) -> Result<Self, FemwarpError> {
        Self::with_symbolic(positions, triangles, fixed, coef, None)
    }

    /// The symbolic factorization (ordering and elimination tree), shared
    /// cheaply; it depends only on the connectivity and the fixed set.
    pub fn symbolic(&self) -> Option<SymbolicFactor> {
        self.symbolic.clone()
    }

    /// [`Femwarp::new`] reusing the symbolic factorization of an operator on
    /// the same triangles and fixed set (the sub-steps of one motion): only
    /// the numeric factorization is redone.
    pub fn with_symbolic(
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        fixed: &[bool],
        coef: Coefficients,
        symbolic: Option<SymbolicFactor>,
    ) -> Result<Self, FemwarpError> {
        let n = positions.len();
        if fixed.len() != n {
            return Err(FemwarpError::Length {
                what: "fixed",
                got: fixed.len(),
                expected: n,
            });
        }
        let ok = |c: f64| c.is_finite() && c >= 0.0;
        if !ok(coef.alpha) || !ok(coef.beta) || coef.alpha + coef.beta <= 0.0 {
            return Err(FemwarpError::BadCoefficients {
                alpha: coef.alpha,
                beta: coef.beta,
            });
        }
        let t0 = Instant::now();
        let mut interior_index = vec![u32::MAX; n];
        let mut interior = Vec::new();
        for v in 0..n {
            if !fixed[v] {
                interior_index[v] = interior.len() as u32;
                interior.push(v as u32);
            }
        }
        let ni = interior.len();
        let mut trip: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(triangles.len() * 6);
        let mut a_ib = Vec::new();
        for (ti, t) in triangles.iter().enumerate() {
            for &v in t {
                if v as usize >= n {
                    return Err(FemwarpError::BadIndex {
                        triangle: ti,
                        vertex: v,
                        n_vertices: n,
                    });
                }
            }
            let p = [
                positions[t[0] as usize],
                positions[t[1] as usize],
                positions[t[2] as usize],
            ];
            if halfmesh::geom::orient2d(p[0], p[1], p[2]) <= 0.0 {
                return Err(FemwarpError::InvertedInitial { triangle: ti });
            }
            let area2 = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
            // grad φ_i = (y_j − y_k, x_k − x_j) / (2A) for cyclic (i, j, k).
            let mut g = [[0.0; 2]; 3];
            for i in 0..3 {
                let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                g[i] = [p[j][1] - p[k][1], p[k][0] - p[j][0]];
            }
            // K_ij = A (α gx_i gx_j + β gy_i gy_j) / (2A)^2 = (...) / (2 · 2A).
            let s = 1.0 / (2.0 * area2);
            for i in 0..3 {
                for j in 0..3 {
                    let k = s * (coef.alpha * g[i][0] * g[j][0] + coef.beta * g[i][1] * g[j][1]);
                    let (ii, jj) = (interior_index[t[i] as usize], interior_index[t[j] as usize]);
                    if ii != u32::MAX && jj != u32::MAX {
                        if ii <= jj {
                            trip.push(Triplet::new(ii as usize, jj as usize, k));
                        }
                    } else if ii != u32::MAX {
                        a_ib.push((ii, t[j], k));
                    }
                }
            }
        }
        a_ib.sort_unstable_by_key(|e| (e.0, e.1));
        a_ib.dedup_by(|b, a| {
            if a.0 == b.0 && a.1 == b.1 {
                a.2 += b.2;
                true
            } else {
                false
            }
        });
        let mut timings = FemwarpTimings::default();
        let mut symbolic_out = None;
        let mut factor = Vec::new();
        if ni == 0 {
            timings.assemble = t0.elapsed().as_secs_f64();
        } else {
            let a = SparseColMat::<usize, f64>::try_new_from_triplets(ni, ni, &trip)
                .map_err(|e| FemwarpError::Factorization(format!("{e:?}")))?;
            timings.assemble = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let sym = match symbolic {
                Some(s) => s,
                None => {
                    // Supernodal always: on these 2D meshes it factors about
                    // twice as fast as the simplicial kernel faer would pick.
                    let params = CholeskySymbolicParams {
                        supernodal_flop_ratio_threshold: SUPERNODAL,
                        ..Default::default()
                    };
                    let s = factorize_symbolic_cholesky(
                        a.symbolic(),
                        Side::Upper,
                        SymmetricOrdering::Amd,
                        params,
                    )
                    .map_err(|e| FemwarpError::Factorization(format!("{e:?}")))?;
                    SymbolicFactor(Arc::new(s))
                }
            };
            factor = vec![0.0; sym.0.len_val()];
            let req = sym
                .0
                .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
            let mut buf = MemBuffer::new(req);
            sym.0
                .factorize_numeric_llt(
                    &mut factor,
                    a.as_ref(),
                    Side::Upper,
                    LltRegularization::default(),
                    Par::Seq,
                    MemStack::new(&mut buf),
                    Default::default(),
                )
                .map_err(|e| FemwarpError::Factorization(format!("{e:?}")))?;
            symbolic_out = Some(sym);
            timings.factor = t1.elapsed().as_secs_f64();
        }
        Ok(Femwarp {
            n_vertices: n,
            interior_index,
            interior,
            a_ib,
            factor,
            symbolic: symbolic_out,
            timings,
        })
    }

    /// Interior positions for the fixed vertices placed at
    /// `boundary_positions[v]` (entries of free vertices are ignored);
    /// returns all positions.
    pub fn solve(&self, boundary_positions: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, FemwarpError> {
        if boundary_positions.len() != self.n_vertices {
            return Err(FemwarpError::Length {
                what: "boundary positions",
                got: boundary_positions.len(),
                expected: self.n_vertices,
            });
        }
        let mut out = boundary_positions.to_vec();
        let Some(sym) = &self.symbolic else {
            return Ok(out);
        };
        let ni = self.interior.len();
        let mut rhs = Mat::<f64>::zeros(ni, 2);
        for &(i, b, k) in &self.a_ib {
            let xb = boundary_positions[b as usize];
            rhs[(i as usize, 0)] -= k * xb[0];
            rhs[(i as usize, 1)] -= k * xb[1];
        }
        let mut buf = MemBuffer::new(sym.0.solve_in_place_scratch::<f64>(2, Par::Seq));
        LltRef::new(&sym.0, &self.factor).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            Par::Seq,
            MemStack::new(&mut buf),
        );
        for (i, &v) in self.interior.iter().enumerate() {
            out[v as usize] = [rhs[(i, 0)], rhs[(i, 1)]];
        }
        debug_assert!(self.interior_index.len() == self.n_vertices);
        Ok(out)
    }
}

/// Result of [`femwarp`].
#[derive(Clone, Debug)]
pub struct FemwarpResult {
    /// Deformed positions (fixed vertices at their targets).
    pub positions: Vec<[f64; 2]>,
    /// Phase timings.
    pub timings: FemwarpTimings,
}

/// One FEMWARP run: operator on `positions` (the mesh before the move),
/// fixed vertices moved to `boundary_positions`.
pub fn femwarp(
    positions: &[[f64; 2]],
    triangles: &[[u32; 3]],
    fixed: &[bool],
    boundary_positions: &[[f64; 2]],
    coef: Coefficients,
) -> Result<FemwarpResult, FemwarpError> {
    let op = Femwarp::new(positions, triangles, fixed, coef)?;
    let t = Instant::now();
    let positions = op.solve(boundary_positions)?;
    let mut timings = op.timings;
    timings.solve = t.elapsed().as_secs_f64();
    Ok(FemwarpResult { positions, timings })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5×5 grid of the unit square, each cell cut in two.
    fn grid(n: usize) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                p.push([i as f64 / n as f64, j as f64 / n as f64]);
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut t = Vec::new();
        for j in 0..n {
            for i in 0..n {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        (p, t)
    }

    #[test]
    fn affine_boundary_motion_is_reproduced_exactly() {
        // P1 elements reproduce linear functions, whatever α, β.
        let (p, t) = grid(5);
        let fixed = crate::topology::boundary_vertices(p.len(), &t);
        let map = |q: [f64; 2]| [1.3 * q[0] + 0.2 * q[1] + 0.5, -0.1 * q[0] + 0.9 * q[1]];
        let target: Vec<[f64; 2]> = p.iter().map(|&q| map(q)).collect();
        for coef in [
            Coefficients::ISOTROPIC,
            Coefficients {
                alpha: 1.0,
                beta: 0.0,
            },
        ] {
            let r = femwarp(&p, &t, &fixed, &target, coef).unwrap();
            for (a, b) in r.positions.iter().zip(&target) {
                assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn coefficient_rule() {
        let p = [[0.0, 0.0], [1.0, 0.0]];
        let c = Coefficients::from_displacements(&p, &[(0, [-1.0, 0.0]), (1, [2.0, 0.5])], 0.0);
        assert_eq!(
            c,
            Coefficients {
                alpha: 1.0,
                beta: 0.25
            }
        );
        let c = Coefficients::from_displacements(&p, &[(0, [0.0, 0.0])], 0.0);
        assert_eq!(c, Coefficients::ISOTROPIC);
        let c = Coefficients::from_displacements(&p, &[(0, [0.0, 3.0])], 1e-3);
        assert_eq!(
            c,
            Coefficients {
                alpha: 1e-3,
                beta: 1.0
            }
        );
    }

    #[test]
    fn errors() {
        let (p, t) = grid(2);
        let fixed = vec![false; p.len()];
        assert!(matches!(
            Femwarp::new(&p, &t, &fixed[1..], Coefficients::ISOTROPIC),
            Err(FemwarpError::Length { .. })
        ));
        let mut bad = t.clone();
        bad[0].swap(1, 2);
        assert_eq!(
            Femwarp::new(&p, &bad, &fixed, Coefficients::ISOTROPIC).err(),
            Some(FemwarpError::InvertedInitial { triangle: 0 })
        );
        let zero = Coefficients {
            alpha: 0.0,
            beta: 0.0,
        };
        assert!(Femwarp::new(&p, &t, &fixed, zero).is_err());
    }
}
