//! A bounding volume hierarchy over segment bounding boxes, for closest-hit (primary and
//! bounce) and any-hit (shadow) rays.
//!
//! Built top-down by splitting at the median centroid along the widest centroid axis (a
//! deterministic order: ties are broken by segment index), leaves of at most
//! [`LEAF_SIZE`] segments, stored flat in depth-first order.

use glam::Vec3A;

use super::scene::{Scene, Segment, SegmentHit};

/// Most segments in a leaf.
pub const LEAF_SIZE: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: Vec3A,
    hi: Vec3A,
    /// Leaf: first index into `order`; inner node: index of the second child (the first
    /// child follows the node directly).
    offset: u32,
    /// Segments in a leaf; 0 for an inner node.
    count: u32,
}

/// Segments that a ray must not report: the pieces of one fiber around a shading point
/// (the far-field BCSDF already contains the fiber's own occlusion and transmission).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Skip {
    pub fiber: u32,
    pub index: u32,
}

impl Skip {
    /// Whether `s` is the skipped piece or one of its two neighbours.
    #[inline]
    pub fn skips(&self, s: &Segment) -> bool {
        s.fiber == self.fiber && s.index.abs_diff(self.index) <= 1
    }
}

/// The closest hit of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub segment: u32,
    pub hit: SegmentHit,
}

/// The hierarchy; it borrows nothing and indexes the scene's segments.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

/// Slab test of the ray o + t d (with 1/d precomputed) against a box: whether it overlaps
/// (t_min, t_max).
#[inline]
fn slab(lo: Vec3A, hi: Vec3A, o: Vec3A, inv_d: Vec3A, t_min: f32, t_max: f32) -> bool {
    let a = (lo - o) * inv_d;
    let b = (hi - o) * inv_d;
    let t0 = a.min(b).max_element().max(t_min);
    let t1 = a.max(b).min_element().min(t_max);
    t0 <= t1
}

/// 1/d per component, clamped to ±1e30: a zero component then gives finite slab distances
/// (0 · 1e30 = 0 instead of the NaN of 0 · ∞ when the origin lies on a slab plane), and the
/// clamp changes no hit, since scene coordinates are far below 1e30 · f32::EPSILON.
#[inline]
fn safe_recip(d: Vec3A) -> Vec3A {
    d.recip().clamp(Vec3A::splat(-1e30), Vec3A::splat(1e30))
}

impl Bvh {
    pub fn build(scene: &Scene) -> Bvh {
        let bounds: Vec<(Vec3A, Vec3A)> = scene.segments.iter().map(|s| s.bounds()).collect();
        let centroids: Vec<Vec3A> = bounds.iter().map(|(a, b)| (*a + *b) * 0.5).collect();
        let mut order: Vec<u32> = (0..scene.segments.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * scene.segments.len() / LEAF_SIZE + 1);
        if !order.is_empty() {
            let n = order.len();
            build_node(&mut nodes, &mut order, 0, n, &bounds, &centroids);
        }
        Bvh { nodes, order }
    }

    /// The closest intersection with t ∈ (t_min, t_max), ignoring `skip`.
    pub fn closest(
        &self,
        segs: &[Segment],
        o: Vec3A,
        d: Vec3A,
        t_min: f32,
        mut t_max: f32,
        skip: Option<Skip>,
    ) -> Option<Hit> {
        let inv_d = safe_recip(d);
        let mut best = None;
        self.traverse(o, inv_d, t_min, &mut t_max, |i, t_max| {
            let s = &segs[i as usize];
            if skip.is_some_and(|k| k.skips(s)) {
                return false;
            }
            if let Some(h) = s.intersect(o, d, t_min, *t_max) {
                *t_max = h.t;
                best = Some(Hit { segment: i, hit: h });
            }
            false
        });
        best
    }

    /// Whether anything blocks t ∈ (t_min, t_max), ignoring `skip`.
    pub fn occluded(
        &self,
        segs: &[Segment],
        o: Vec3A,
        d: Vec3A,
        t_min: f32,
        mut t_max: f32,
        skip: Option<Skip>,
    ) -> bool {
        let inv_d = safe_recip(d);
        let mut hit = false;
        self.traverse(o, inv_d, t_min, &mut t_max, |i, t_max| {
            let s = &segs[i as usize];
            if skip.is_some_and(|k| k.skips(s)) {
                return false;
            }
            hit = s.intersect(o, d, t_min, *t_max).is_some();
            hit
        });
        hit
    }

    /// Visit the segments of every leaf the ray reaches; `visit` returns true to stop.
    #[inline]
    fn traverse(
        &self,
        o: Vec3A,
        inv_d: Vec3A,
        t_min: f32,
        t_max: &mut f32,
        mut visit: impl FnMut(u32, &mut f32) -> bool,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 64];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let node = &self.nodes[stack[sp] as usize];
            if !slab(node.lo, node.hi, o, inv_d, t_min, *t_max) {
                continue;
            }
            if node.count > 0 {
                let first = node.offset as usize;
                for &i in &self.order[first..first + node.count as usize] {
                    if visit(i, t_max) {
                        return;
                    }
                }
            } else {
                // The tree depth is at most log2(n / LEAF_SIZE) + 1 (median splits), far
                // below the stack size for any scene that fits in memory.
                let idx = stack[sp] as usize;
                stack[sp] = node.offset;
                stack[sp + 1] = idx as u32 + 1;
                sp += 2;
            }
        }
    }
}

fn build_node(
    nodes: &mut Vec<Node>,
    order: &mut [u32],
    start: usize,
    end: usize,
    bounds: &[(Vec3A, Vec3A)],
    centroids: &[Vec3A],
) -> usize {
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    let (mut clo, mut chi) = (lo, hi);
    for &i in &order[start..end] {
        lo = lo.min(bounds[i as usize].0);
        hi = hi.max(bounds[i as usize].1);
        clo = clo.min(centroids[i as usize]);
        chi = chi.max(centroids[i as usize]);
    }
    let me = nodes.len();
    nodes.push(Node {
        lo,
        hi,
        offset: start as u32,
        count: (end - start) as u32,
    });
    if end - start <= LEAF_SIZE {
        return me;
    }
    let ext = chi - clo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = (start + end) / 2;
    order[start..end].sort_by(|&a, &b| {
        centroids[a as usize][axis]
            .total_cmp(&centroids[b as usize][axis])
            .then(a.cmp(&b))
    });
    build_node(nodes, order, start, mid, bounds, centroids);
    let second = build_node(nodes, order, mid, end, bounds, centroids);
    nodes[me].offset = second as u32;
    nodes[me].count = 0;
    me
}
