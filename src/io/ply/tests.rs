use super::*;

#[test]
fn ascii_quad_and_extra_properties() {
    let text = "ply\nformat ascii 1.0\ncomment c\nelement vertex 4\nproperty float x\n\
                property float y\nproperty float z\nproperty uchar red\nelement face 1\n\
                property uchar flags\nproperty list uchar int vertex_indices\nend_header\n\
                0 0 0 255\n1 0 0 0\n1 1 0 7\n0 1 0 9\n0 4 0 1 2 3\n";
    let m = read_ply_bytes(text.as_bytes(), "q.ply").unwrap();
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.triangle_tags, vec![0, 0]);
}
