//! Removing self-intersections: delete the faces involved, fill the holes
//! again, and repeat (MeshFix's loop), for a bounded number of rounds.
//!
//! Round `r` (from 1) removes every face of an intersecting pair together
//! with the faces within `r` vertex rings of it, so a stubborn spot gets a
//! wider hole, and with it a flatter patch, each time. The faces of smaller
//! fans at bowties the removal leaves go too (so the holes merge), then
//! [`fill_holes`] closes what it may. The loop stops when no pair is left or
//! after the given number of rounds.

use super::bowtie::remove_small_fans;
use super::holes::{fill_holes, HoleOptions};
use super::intersect::{faces_of, self_intersections};
use super::mesh_tables::Incidence;
use super::{RemovalReason, StepReport, Work};
use serde::Serialize;

/// Default number of rounds of [`remove_self_intersections`].
pub const DEFAULT_ROUNDS: usize = 4;

/// One round of [`remove_self_intersections`].
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Round {
    /// Intersecting pairs found at the start of the round.
    pub pairs: usize,
    /// Faces removed (the pairs' faces, their rings and bowtie fans).
    pub faces_removed: usize,
    /// Holes filled again.
    pub holes_filled: usize,
    /// Holes left open.
    pub holes_left_open: usize,
}

/// What [`remove_self_intersections`] did.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct UntangleReport {
    /// Intersecting pairs before the first round.
    pub pairs_before: usize,
    /// Intersecting pairs after the last round.
    pub pairs_after: usize,
    /// The first intersecting pairs left, as current face indices.
    pub first_left: Vec<[u32; 2]>,
    /// Each round.
    pub rounds: Vec<Round>,
    /// Input faces removed (ids: input faces).
    pub removed: StepReport,
}

/// Marks the faces within `rings` vertex rings of `seeds`.
fn grow(work: &Work, seeds: &[u32], rings: usize) -> Vec<bool> {
    let inc = Incidence::new(work.positions.len(), &work.triangles);
    let mut mark = vec![false; work.triangles.len()];
    let mut front: Vec<u32> = seeds.to_vec();
    for &f in &front {
        mark[f as usize] = true;
    }
    for _ in 0..rings {
        let mut next = Vec::new();
        for &f in &front {
            for &v in &work.triangles[f as usize] {
                for c in inc.corners(v as usize) {
                    let g = c.face();
                    if !mark[g as usize] {
                        mark[g as usize] = true;
                        next.push(g);
                    }
                }
            }
        }
        front = next;
    }
    mark
}

/// Removes self-intersections from the oriented manifold `work` by
/// deleting and refilling, for at most `max_rounds` rounds.
pub fn remove_self_intersections(
    work: &mut Work,
    holes: &HoleOptions,
    max_rounds: usize,
) -> UntangleReport {
    let mut report = UntangleReport::default();
    let mut pairs = self_intersections(&work.positions, &work.triangles);
    report.pairs_before = pairs.len();
    for r in 1..=max_rounds {
        if pairs.is_empty() {
            break;
        }
        let mut round = Round {
            pairs: pairs.len(),
            ..Round::default()
        };
        let mark = grow(work, &faces_of(&pairs), r);
        let dead: Vec<Option<RemovalReason>> = mark
            .iter()
            .map(|&m| m.then_some(RemovalReason::SelfIntersection))
            .collect();
        round.faces_removed = mark.iter().filter(|&&m| m).count();
        work.remove_faces(&dead, |_, src| report.removed.push(src));
        let fans = remove_small_fans(work);
        round.faces_removed += fans.count;
        report.removed.absorb(&fans);
        let h = fill_holes(work, holes);
        round.holes_filled = h.filled;
        round.holes_left_open = h.left_open();
        report.rounds.push(round);
        pairs = self_intersections(&work.positions, &work.triangles);
    }
    report.pairs_after = pairs.len();
    report.first_left = pairs.into_iter().take(super::FIRST_IDS).collect();
    report
}
