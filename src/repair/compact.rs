//! Step 7: remove vertices no face uses, keeping the others in order.

use super::{StepReport, Work, REMOVED};

/// Which of the vertices `0..n` some triangle uses (indices `>= n` are
/// ignored): the test of this step, of `halfmesh check`, and of callers
/// that refuse such vertices.
pub fn used_vertices(n: usize, triangles: &[[u32; 3]]) -> Vec<bool> {
    let mut used = vec![false; n];
    for &v in triangles.iter().flatten() {
        if let Some(u) = used.get_mut(v as usize) {
            *u = true;
        }
    }
    used
}

/// Drops unreferenced vertices of `work` (ids: input vertices).
pub fn remove_unreferenced(work: &mut Work) -> StepReport {
    let n = work.positions.len();
    let used = used_vertices(n, &work.triangles);
    let mut report = StepReport::default();
    if used.iter().all(|&u| u) {
        return report;
    }
    let mut map = vec![REMOVED; n];
    let mut w = 0usize;
    for v in 0..n {
        if used[v] {
            map[v] = w as u32;
            work.positions[w] = work.positions[v];
            work.vertex_source[w] = work.vertex_source[v];
            w += 1;
        } else {
            report.push(work.vertex_source[v]);
        }
    }
    work.positions.truncate(w);
    work.vertex_source.truncate(w);
    for t in &mut work.triangles {
        for i in t.iter_mut() {
            *i = map[*i as usize];
        }
    }
    for m in &mut work.vertex_map {
        if *m != REMOVED {
            *m = map[*m as usize];
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unreferenced_vertices_go_and_maps_follow() {
        let p = [
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [9.0; 3],
            [0.0, 1.0, 0.0],
            [8.0; 3],
        ];
        let t = [[0, 1, 3]];
        let mut w = Work::new(&p, &t).unwrap();
        let r = remove_unreferenced(&mut w);
        assert_eq!((r.count, r.first.clone()), (2, vec![2, 4]));
        assert_eq!(w.triangles, vec![[0, 1, 2]]);
        assert_eq!(w.positions, vec![p[0], p[1], p[3]]);
        assert_eq!(w.vertex_map, vec![0, 1, REMOVED, 2, REMOVED]);
        assert_eq!(w.vertex_source, vec![0, 1, 3]);
    }
}
