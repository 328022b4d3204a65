//! Polygons: signed areas and triangulation, for Sweet Home 3D's room outlines and the polygon
//! faces of OBJ models.

use glam::{Vec2, Vec3};

/// Signed area (shoelace; positive counter-clockwise in x-right, y-up axes).
pub(crate) fn polygon_area(points: &[Vec2]) -> f32 {
    let n = points.len();
    (0..n).map(|i| points[i].perp_dot(points[(i + 1) % n])).sum::<f32>() / 2.0
}

/// Ear-clipping triangulation of a simple polygon (either orientation); returns index triples,
/// counter-clockwise in the polygon's axes. A polygon that is not simple gets a fan over what no
/// ear could be clipped from, rather than an error: a slightly wrong floor is still a floor.
pub(crate) fn triangulate(points: &[Vec2]) -> Vec<[usize; 3]> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    if polygon_area(points) < 0.0 {
        idx.reverse();
    }
    let mut out = Vec::new();
    while idx.len() > 3 {
        let n = idx.len();
        let ear = (0..n).find(|&i| {
            let (a, b, c) = (points[idx[(i + n - 1) % n]], points[idx[i]], points[idx[(i + 1) % n]]);
            if (b - a).perp_dot(c - b) <= 0.0 {
                return false;
            }
            idx.iter().all(|&j| {
                let p = points[j];
                if p == a || p == b || p == c {
                    return true;
                }
                // Outside (or on the edge of) triangle abc.
                (b - a).perp_dot(p - a) <= 0.0
                    || (c - b).perp_dot(p - b) <= 0.0
                    || (a - c).perp_dot(p - c) <= 0.0
            })
        });
        match ear {
            Some(i) => {
                out.push([idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]]);
                idx.remove(i);
            }
            None => break,
        }
    }
    for k in 1..idx.len().saturating_sub(1) {
        out.push([idx[0], idx[k], idx[k + 1]]);
    }
    out
}

/// Triangles of one polygon face of a mesh (`face`: indices into `positions`), with the face's
/// winding. A convex face is fanned from its first corner, as `tobj` does; a concave one (the
/// U-shaped front of a door frame, an L-shaped table top) is ear-clipped in the plane it lies
/// most nearly in, since a fan would cover its notches (a door frame's fan closes the doorway).
pub(crate) fn triangulate_face(positions: &[Vec3], face: &[u32]) -> Vec<[u32; 3]> {
    let fan = || (1..face.len().saturating_sub(1)).map(|k| [face[0], face[k], face[k + 1]]).collect();
    if face.len() <= 3 || face.iter().any(|&i| i as usize >= positions.len()) {
        return fan();
    }
    let p: Vec<Vec3> = face.iter().map(|&i| positions[i as usize]).collect();
    // Newell's normal; the polygon is projected along its largest axis.
    let mut normal = Vec3::ZERO;
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        normal += Vec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    let n = normal.abs();
    let flat: Vec<Vec2> = if n.x >= n.y && n.x >= n.z {
        p.iter().map(|q| Vec2::new(q.y, q.z)).collect()
    } else if n.y >= n.z {
        p.iter().map(|q| Vec2::new(q.z, q.x)).collect()
    } else {
        p.iter().map(|q| Vec2::new(q.x, q.y)).collect()
    };
    let area = polygon_area(&flat);
    if area == 0.0 || !area.is_finite() {
        return fan();
    }
    let k = flat.len();
    let convex = (0..k).all(|i| {
        let (a, b, c) = (flat[i], flat[(i + 1) % k], flat[(i + 2) % k]);
        (b - a).perp_dot(c - b) * area.signum() >= 0.0
    });
    if convex {
        return fan();
    }
    // `triangulate` turns its triangles counter-clockwise; a clockwise face turns them back.
    triangulate(&flat)
        .into_iter()
        .map(|[a, b, c]| if area > 0.0 { [face[a], face[b], face[c]] } else { [face[a], face[c], face[b]] })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convex_faces_are_fanned_and_concave_ones_ear_clipped() {
        // A square in the plane z = 1: the fan of `tobj`.
        let sq = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
        ];
        assert_eq!(triangulate_face(&sq, &[0, 1, 2, 3]), vec![[0, 1, 2], [0, 2, 3]]);
        // A U (a door frame's front) standing in the plane z = 0: 6 triangles, none over the
        // doorway between x = 1 and x = 2 below y = 3, all facing +Z as the face does.
        let u =
            [(0.0, 0.0), (1.0, 0.0), (1.0, 3.0), (2.0, 3.0), (2.0, 0.0), (3.0, 0.0), (3.0, 4.0), (0.0, 4.0)]
                .map(|(x, y)| Vec3::new(x, y, 0.0));
        let face: Vec<u32> = (0..8).collect();
        for idx in [face.clone(), face.iter().rev().copied().collect()] {
            let tris = triangulate_face(&u, &idx);
            assert_eq!(tris.len(), 6);
            let want = (u[idx[1] as usize] - u[idx[0] as usize])
                .cross(u[idx[2] as usize] - u[idx[1] as usize])
                .z
                .signum();
            let mut area = 0.0;
            for t in &tris {
                let [a, b, c] = t.map(|i| u[i as usize]);
                let z = (b - a).cross(c - a).z;
                assert_eq!(z.signum(), want, "{t:?}");
                area += z.abs() / 2.0;
                let m = (a + b + c) / 3.0;
                assert!(!(m.x > 1.0 && m.x < 2.0 && m.y < 3.0), "{t:?} covers the doorway");
            }
            assert!((area - 9.0).abs() < 1e-5, "{area}");
        }
    }
}
