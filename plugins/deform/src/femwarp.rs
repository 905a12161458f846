//! Step 1, anisotropic FEMWARP.
//!
//! The P1 stiffness matrix of `-α u_xx - β u_yy` is assembled on the
//! *initial* mesh, split into interior (I) and fixed (B) blocks, and
//! `A_II x̂_I = -A_IB x̂_B` is solved for both coordinates with one sparse
//! Cholesky factorization (faer's supernodal `Llt`) and one two-column
//! solve. The fill-reducing ordering of large systems is a geometric nested
//! dissection (the crate's `ordering` module) rather than faer's AMD, whose analysis
//! dominated: one factorization with its analysis takes 357 -> 211 ms on
//! `particles_200k` and 2.75 -> 1.73 s on `particles_1m`, with factors of
//! 1.06 and 0.93 times the size.

use std::time::Instant;

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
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

/// What the FEMWARP operators of one mesh share: the split into interior
/// and fixed vertices, the sparsity pattern of `A_II` with the slot every
/// element entry adds into, and the symbolic Cholesky analysis
/// (fill-reducing ordering and factor structure). It depends only on the
/// connectivity and the fixed set, so the sub-steps of one motion build it
/// once and only redo the element loop and the numeric factorization.
#[derive(Clone, Debug)]
pub struct SymbolicFactor(Arc<Plan>);

#[derive(Debug)]
struct Plan {
    triangles: Vec<[u32; 3]>,
    fixed: Vec<bool>,
    /// vertex → interior index, or `u32::MAX` for fixed vertices.
    interior_index: Vec<u32>,
    interior: Vec<u32>,
    /// Upper triangle of `A_II`, sorted columns.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Per triangle, 9 entries (`i * 3 + j`): a slot of `A_II`'s values,
    /// `IB | k` for entry `k` of `ib`, or `u32::MAX` (not stored).
    slots: Vec<u32>,
    /// Entries of `A_IB`: (interior index, fixed vertex).
    ib: Vec<(u32, u32)>,
    cholesky: Option<SymbolicCholesky<usize>>,
}

/// Interior vertex count from which the ordering is a nested dissection
/// instead of AMD. Below it AMD's analysis costs little (12 ms more at
/// 22K interior vertices) and its factor is smaller, and small meshes keep
/// the results they had: their untangling follows the last bits of the
/// FEMWARP solution (the bar in one step untangled in 1270 iterations with
/// AMD's rounding and 4695 with the dissection's, final maximum IMR 1.39
/// against 1.53).
const DISSECTION_FROM: usize = 50_000;

/// Flag of a slot that points into `A_IB`.
const IB: u32 = 1 << 31;

impl Plan {
    /// The plan and the seconds its symbolic Cholesky analysis took.
    fn new(
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        fixed: &[bool],
        dissection_from: usize,
    ) -> Result<(Plan, f64), FemwarpError> {
        let n = fixed.len();
        let mut interior_index = vec![u32::MAX; n];
        let mut interior = Vec::new();
        for v in 0..n {
            if !fixed[v] {
                interior_index[v] = interior.len() as u32;
                interior.push(v as u32);
            }
        }
        let ni = interior.len();
        if 2 * triangles.len() * 9 >= IB as usize {
            return Err(FemwarpError::Factorization("mesh too large".into()));
        }
        // (column, row, entry) of A_II's upper triangle; (row, vertex, entry) of A_IB.
        let mut ii: Vec<(u32, u32, u32)> = Vec::with_capacity(triangles.len() * 6);
        let mut ib: Vec<(u32, u32, u32)> = Vec::new();
        for (ti, t) in triangles.iter().enumerate() {
            for i in 0..3 {
                for j in 0..3 {
                    let e = (ti * 9 + i * 3 + j) as u32;
                    let (a, b) = (interior_index[t[i] as usize], interior_index[t[j] as usize]);
                    if a != u32::MAX && b != u32::MAX {
                        if a <= b {
                            ii.push((b, a, e));
                        }
                    } else if a != u32::MAX {
                        ib.push((a, t[j], e));
                    }
                }
            }
        }
        let mut slots = vec![u32::MAX; triangles.len() * 9];
        // Bucket the entries by column, then sort each short column by row
        // (a global sort of all entries was most of the assembly time).
        let mut start = vec![0usize; ni + 1];
        for &(c, _, _) in &ii {
            start[c as usize + 1] += 1;
        }
        for c in 0..ni {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut bucket = vec![(0u32, 0u32); ii.len()];
        for &(c, r, e) in &ii {
            bucket[fill[c as usize]] = (r, e);
            fill[c as usize] += 1;
        }
        let mut col_ptr = vec![0usize; ni + 1];
        let mut row_idx = Vec::new();
        for c in 0..ni {
            let col = &mut bucket[start[c]..start[c + 1]];
            col.sort_unstable();
            for k in 0..col.len() {
                let (r, e) = col[k];
                if k == 0 || col[k - 1].0 != r {
                    row_idx.push(r as usize);
                }
                slots[e as usize] = (row_idx.len() - 1) as u32;
            }
            col_ptr[c + 1] = row_idx.len();
        }
        ib.sort_unstable();
        let mut ib_keys: Vec<(u32, u32)> = Vec::new();
        for &(r, v, e) in &ib {
            if ib_keys.last() != Some(&(r, v)) {
                ib_keys.push((r, v));
            }
            slots[e as usize] = IB | (ib_keys.len() - 1) as u32;
        }
        let t_sym = Instant::now();
        let cholesky = if ni == 0 {
            None
        } else {
            let pattern = SymbolicSparseColMatRef::new_checked(ni, ni, &col_ptr, None, &row_idx);
            // Supernodal always: on these 2D meshes it factors about three
            // times as fast as the simplicial kernel faer's heuristic picks.
            let params = CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SUPERNODAL,
                ..Default::default()
            };
            let (fwd, inv);
            let ordering = if ni < dissection_from {
                SymmetricOrdering::Amd
            } else {
                fwd = dissection(positions, &interior, &col_ptr, &row_idx);
                let mut inverse = vec![0usize; ni];
                for (k, &v) in fwd.iter().enumerate() {
                    inverse[v] = k;
                }
                inv = inverse;
                SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(&fwd, &inv, ni))
            };
            Some(
                factorize_symbolic_cholesky(pattern, Side::Upper, ordering, params)
                    .map_err(|e| FemwarpError::Factorization(format!("{e:?}")))?,
            )
        };
        let symbolic_seconds = t_sym.elapsed().as_secs_f64();
        let plan = Plan {
            triangles: triangles.to_vec(),
            fixed: fixed.to_vec(),
            interior_index,
            interior,
            col_ptr,
            row_idx,
            slots,
            ib: ib_keys,
            cholesky,
        };
        Ok((plan, symbolic_seconds))
    }
}

/// The nested-dissection order of the interior vertices (interior
/// numbers), from the upper triangle of `A_II` made symmetric.
fn dissection(
    positions: &[[f64; 2]],
    interior: &[u32],
    col_ptr: &[usize],
    row_idx: &[usize],
) -> Vec<usize> {
    let ni = interior.len();
    let mut degree = vec![0usize; ni + 1];
    for c in 0..ni {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            if r != c {
                degree[r + 1] += 1;
                degree[c + 1] += 1;
            }
        }
    }
    for v in 0..ni {
        degree[v + 1] += degree[v];
    }
    let ptr = degree;
    let mut fill = ptr.clone();
    let mut adjacency = vec![0u32; ptr[ni]];
    for c in 0..ni {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            if r != c {
                adjacency[fill[r]] = c as u32;
                fill[r] += 1;
                adjacency[fill[c]] = r as u32;
                fill[c] += 1;
            }
        }
    }
    let points: Vec<[f64; 2]> = interior.iter().map(|&v| positions[v as usize]).collect();
    crate::ordering::nested_dissection(&points, &ptr, &adjacency)
        .into_iter()
        .map(|v| v as usize)
        .collect()
}

/// A factorized FEMWARP operator on one mesh; solves for any boundary
/// positions (used again by the sub-step fallback).
pub struct Femwarp {
    n_vertices: usize,
    plan: Arc<Plan>,
    /// Values of A_IB, parallel to `plan.ib`.
    a_ib: Vec<f64>,
    /// Values of the Cholesky factor (layout of `plan.cholesky`).
    factor: Vec<f64>,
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

    /// The structure this operator was built on, to share with operators
    /// on the same triangles and fixed set.
    pub fn symbolic(&self) -> Option<SymbolicFactor> {
        Some(SymbolicFactor(self.plan.clone()))
    }

    /// [`Femwarp::new`] reusing the structure of an operator on the same
    /// triangles and fixed set (the sub-steps of one motion): only the
    /// element loop and the numeric factorization are redone. A structure
    /// of other triangles or another fixed set is ignored (rebuilt).
    pub fn with_symbolic(
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        fixed: &[bool],
        coef: Coefficients,
        symbolic: Option<SymbolicFactor>,
    ) -> Result<Self, FemwarpError> {
        Self::build(positions, triangles, fixed, coef, symbolic, DISSECTION_FROM)
    }

    /// [`Femwarp::with_symbolic`] ordered by nested dissection at any size,
    /// for callers that analyse a new pattern often: the frames of a path,
    /// whose adaptation changes the connectivity every frame. Below 50 000
    /// interior vertices, where [`Femwarp::with_symbolic`] orders by AMD,
    /// the dissection's analysis costs half of AMD's for a factor as fast
    /// to compute (the stirrer's 72 frames, 4K unknowns: analysis 0.21 ->
    /// 0.11 s, numeric factorizations 0.16 -> 0.15 s, the same final
    /// quality); the one step keeps AMD there for its published figures.
    pub fn dissected(
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        fixed: &[bool],
        coef: Coefficients,
        symbolic: Option<SymbolicFactor>,
    ) -> Result<Self, FemwarpError> {
        Self::build(positions, triangles, fixed, coef, symbolic, 0)
    }

    /// [`Femwarp::with_symbolic`], ordering by nested dissection from
    /// `dissection_from` interior vertices.
    fn build(
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        fixed: &[bool],
        coef: Coefficients,
        symbolic: Option<SymbolicFactor>,
        dissection_from: usize,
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
        for (ti, t) in triangles.iter().enumerate() {
            if let Some(&v) = t.iter().find(|&&v| v as usize >= n) {
                return Err(FemwarpError::BadIndex {
                    triangle: ti,
                    vertex: v,
                    n_vertices: n,
                });
            }
        }
        let t0 = Instant::now();
        let (plan, symbolic_seconds) = match symbolic {
            Some(SymbolicFactor(p)) if p.triangles == triangles && p.fixed == fixed => (p, 0.0),
            _ => {
                let (p, s) = Plan::new(positions, triangles, fixed, dissection_from)?;
                (Arc::new(p), s)
            }
        };
        let mut a_ii = vec![0.0; plan.row_idx.len()];
        let mut a_ib = vec![0.0; plan.ib.len()];
        for (ti, t) in triangles.iter().enumerate() {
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
            let slots = &plan.slots[ti * 9..ti * 9 + 9];
            for i in 0..3 {
                for j in 0..3 {
                    let slot = slots[i * 3 + j];
                    if slot == u32::MAX {
                        continue;
                    }
                    let k = s * (coef.alpha * g[i][0] * g[j][0] + coef.beta * g[i][1] * g[j][1]);
                    if slot & IB != 0 {
                        a_ib[(slot & !IB) as usize] += k;
                    } else {
                        a_ii[slot as usize] += k;
                    }
                }
            }
        }
        // The ordering counts as factorization, as in the timings' docs.
        let mut timings = FemwarpTimings {
            assemble: t0.elapsed().as_secs_f64() - symbolic_seconds,
            factor: symbolic_seconds,
            ..Default::default()
        };
        let mut factor = Vec::new();
        if let Some(chol) = &plan.cholesky {
            let t1 = Instant::now();
            let ni = plan.interior.len();
            let pattern =
                SymbolicSparseColMatRef::new_checked(ni, ni, &plan.col_ptr, None, &plan.row_idx);
            let a = SparseColMatRef::new(pattern, &a_ii);
            factor = vec![0.0; chol.len_val()];
            let req = chol.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
            let mut buf = MemBuffer::new(req);
            chol.factorize_numeric_llt(
                &mut factor,
                a,
                Side::Upper,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .map_err(|e| FemwarpError::Factorization(format!("{e:?}")))?;
            timings.factor += t1.elapsed().as_secs_f64();
        }
        Ok(Femwarp {
            n_vertices: n,
            plan,
            a_ib,
            factor,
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
        let plan = &self.plan;
        let Some(chol) = &plan.cholesky else {
            return Ok(out);
        };
        let ni = plan.interior.len();
        let mut rhs = Mat::<f64>::zeros(ni, 2);
        for (&(i, b), &k) in plan.ib.iter().zip(&self.a_ib) {
            let xb = boundary_positions[b as usize];
            rhs[(i as usize, 0)] -= k * xb[0];
            rhs[(i as usize, 1)] -= k * xb[1];
        }
        let mut buf = MemBuffer::new(chol.solve_in_place_scratch::<f64>(2, Par::Seq));
        LltRef::new(chol, &self.factor).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            Par::Seq,
            MemStack::new(&mut buf),
        );
        for (i, &v) in plan.interior.iter().enumerate() {
            out[v as usize] = [rhs[(i, 0)], rhs[(i, 1)]];
        }
        debug_assert!(plan.interior_index.len() == self.n_vertices);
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

    #[test]
    fn a_shared_structure_gives_the_same_operator() {
        let (p, t) = grid(6);
        let fixed = crate::topology::boundary_vertices(p.len(), &t);
        let coef = Coefficients {
            alpha: 1.0,
            beta: 0.25,
        };
        // A second mesh state: the same grid sheared (still valid).
        let q: Vec<[f64; 2]> = p.iter().map(|v| [v[0] + 0.2 * v[1], v[1]]).collect();
        let mut moved = q.clone();
        for (v, m) in moved.iter_mut().enumerate() {
            if fixed[v] {
                m[1] += 0.1 * m[0];
            }
        }
        let first = Femwarp::new(&p, &t, &fixed, coef).unwrap();
        let shared = Femwarp::with_symbolic(&q, &t, &fixed, coef, first.symbolic()).unwrap();
        let fresh = Femwarp::new(&q, &t, &fixed, coef).unwrap();
        assert_eq!(shared.solve(&moved).unwrap(), fresh.solve(&moved).unwrap());
        // A structure of other triangles is not used.
        let (p2, t2) = grid(3);
        let fixed2 = crate::topology::boundary_vertices(p2.len(), &t2);
        let other = Femwarp::new(&p2, &t2, &fixed2, coef).unwrap();
        let rebuilt = Femwarp::with_symbolic(&q, &t, &fixed, coef, other.symbolic()).unwrap();
        assert_eq!(rebuilt.solve(&moved).unwrap(), fresh.solve(&moved).unwrap());
    }

    #[test]
    fn both_orderings_solve_the_same_system() {
        let (p, t) = grid(24);
        let fixed = crate::topology::boundary_vertices(p.len(), &t);
        let coef = Coefficients {
            alpha: 0.3,
            beta: 1.0,
        };
        let mut moved = p.clone();
        for (v, m) in moved.iter_mut().enumerate() {
            if fixed[v] {
                *m = [m[0] + 0.05 * (3.0 * m[1]).sin(), m[1] + 0.1 * m[0] * m[0]];
            }
        }
        let amd = Femwarp::build(&p, &t, &fixed, coef, None, usize::MAX).unwrap();
        let nd = Femwarp::build(&p, &t, &fixed, coef, None, 0).unwrap();
        let (a, b) = (amd.solve(&moved).unwrap(), nd.solve(&moved).unwrap());
        let worst = a
            .iter()
            .zip(&b)
            .map(|(u, v)| (u[0] - v[0]).abs().max((u[1] - v[1]).abs()))
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "orderings differ by {worst}");
        // The interior moved (the comparison is not of two copies of `p`).
        assert!(a.iter().zip(&p).any(|(u, v)| (u[1] - v[1]).abs() > 1e-3));
    }
}
