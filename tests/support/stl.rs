//! An independent ASCII STL parser for the export tests.
#![allow(dead_code)] // each test file uses a part

use glam::DVec3;

/// An ASCII STL parser: solids with their triangles and facet normals.
pub fn parse_stl(text: &str) -> Vec<(String, Vec<[DVec3; 3]>, Vec<DVec3>)> {
    let mut out: Vec<(String, Vec<[DVec3; 3]>, Vec<DVec3>)> = Vec::new();
    let mut verts = Vec::new();
    for l in text.lines() {
        let t: Vec<&str> = l.split_whitespace().collect();
        let v = |k: usize| {
            DVec3::new(
                t[k].parse().unwrap(),
                t[k + 1].parse().unwrap(),
                t[k + 2].parse().unwrap(),
            )
        };
        match t.first().copied() {
            Some("solid") => out.push((t[1].to_string(), Vec::new(), Vec::new())),
            Some("facet") => out.last_mut().unwrap().2.push(v(2)),
            Some("vertex") => verts.push(v(1)),
            Some("endloop") => {
                assert_eq!(verts.len(), 3);
                out.last_mut()
                    .unwrap()
                    .1
                    .push([verts[0], verts[1], verts[2]]);
                verts.clear();
            }
            _ => {}
        }
    }
    out
}
