//! Edge structure: unique edges, Bullet's bending pairs, closedness.

use super::TriMesh;

impl TriMesh {
    /// Every undirected edge once, as `[low, high]`, sorted. Bullet's
    /// `btSoftBodyHelpers::CreateFromTriMesh` makes one link per such edge.
    ///
    /// Weld first: an unwelded STL has no shared edges. Edges of a triangle with repeated
    /// indices that join a vertex to itself are left out.
    pub fn unique_edges(&self) -> Vec<[u32; 2]> {
        let mut edges: Vec<[u32; 2]> = self.edge_iter().filter(|[a, b]| a != b).collect();
        edges.sort_unstable();
        edges.dedup();
        edges
    }

    /// Each undirected edge with the number of triangles that use it, sorted by edge.
    pub fn edge_triangle_counts(&self) -> Vec<([u32; 2], usize)> {
        let mut edges: Vec<[u32; 2]> = self.edge_iter().filter(|[a, b]| a != b).collect();
        edges.sort_unstable();
        let mut counts: Vec<([u32; 2], usize)> = Vec::new();
        for e in edges {
            match counts.last_mut() {
                Some((last, n)) if *last == e => *n += 1,
                _ => counts.push((e, 1)),
            }
        }
        counts
    }

    /// Whether every edge is shared by exactly two triangles (a closed 2-manifold surface,
    /// given a welded mesh).
    pub fn is_closed(&self) -> bool {
        let counts = self.edge_triangle_counts();
        !counts.is_empty() && counts.iter().all(|&(_, n)| n == 2)
    }

    /// Vertex pairs `[low, high]` at graph distance exactly 2 along the unique edges (joined
    /// by a path of two edges but not by an edge), sorted.
    ///
    /// These are the bending links of Bullet's `generateBendingConstraints(2)`, which appends
    /// them in this same order (outer loop over the lower index, inner over the higher). It
    /// builds an n x n distance matrix; this walks neighbours of neighbours, O(sum of degree^2).
    pub fn bending_pairs(&self) -> Vec<[u32; 2]> {
        let edges = self.unique_edges();
        let n = edges.iter().map(|&[_, b]| b as usize + 1).max().unwrap_or(0).max(self.vertices.len());
        let adjacency = Adjacency::new(n, &edges);
        let mut pairs = Vec::new();
        let mut found = Vec::new();
        for a in 0..n {
            found.clear();
            let direct = adjacency.neighbours(a);
            for &k in direct {
                for &j in adjacency.neighbours(k as usize) {
                    if (j as usize) > a && direct.binary_search(&j).is_err() {
                        found.push(j);
                    }
                }
            }
            found.sort_unstable();
            found.dedup();
            pairs.extend(found.iter().map(|&j| [a as u32, j]));
        }
        pairs
    }

    fn edge_iter(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.triangles.iter().flat_map(|&[a, b, c]| [[a, b], [b, c], [c, a]].map(|[p, q]| [p.min(q), p.max(q)]))
    }
}

/// Compressed sparse adjacency lists, each sorted.
struct Adjacency {
    start: Vec<usize>,
    neighbours: Vec<u32>,
}

impl Adjacency {
    fn new(n: usize, edges: &[[u32; 2]]) -> Self {
        let mut degree = vec![0usize; n + 1];
        for &[a, b] in edges {
            degree[a as usize + 1] += 1;
            degree[b as usize + 1] += 1;
        }
        for i in 0..n {
            degree[i + 1] += degree[i];
        }
        let start = degree;
        let mut fill = start.clone();
        let mut neighbours = vec![0u32; start[n]];
        for &[a, b] in edges {
            neighbours[fill[a as usize]] = b;
            fill[a as usize] += 1;
            neighbours[fill[b as usize]] = a;
            fill[b as usize] += 1;
        }
        for i in 0..n {
            neighbours[start[i]..start[i + 1]].sort_unstable();
        }
        Adjacency { start, neighbours }
    }

    fn neighbours(&self, v: usize) -> &[u32] {
        &self.neighbours[self.start[v]..self.start[v + 1]]
    }
}
