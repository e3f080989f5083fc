//! A 4-wide bounding-volume hierarchy over boxes: binned-SAH binary build, collapsed to
//! four children per node, stored as one flat array, traversed nearest child first.
//!
//! The same structure serves as BLAS (primitives are triangles) and TLAS (primitives are
//! instances); the caller owns the primitives and intersects them in a leaf callback, so the
//! traversal here knows only boxes. Primitive order: the build returns the permutation it chose,
//! and the caller stores its primitives in that order, so a leaf is the contiguous range
//! `[first, first + count)`.

use glam::{Vec3, Vec3A, Vec4};
use std::mem::MaybeUninit;
use sylva_scene::Aabb;

/// Bins per axis of the SAH sweep.
const BINS: usize = 16;
/// The binary tree is cut off at this depth (the rest of a range becomes one leaf), which also
/// bounds the traversal stack: at most 3 entries per 4-wide level plus one.
const MAX_DEPTH: usize = 60;
/// Traversal stack size (3 · MAX_DEPTH + 1 rounded up).
const STACK: usize = 192;
/// Cost of a box test relative to a primitive test in the SAH.
const COST_TRAVERSAL: f32 = 1.0;

/// One node of four children in structure-of-arrays form: `b[2a]` holds the four lower bounds on
/// axis `a`, `b[2a + 1]` the upper. An empty slot has every bound at +∞ and is never entered.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Node4 {
    b: [Vec4; 6],
    /// Node index (inner child, `count == 0`) or first primitive (leaf, `count > 0`).
    child: [u32; 4],
    /// Primitives of a leaf child; 0 for an inner child or an empty slot.
    count: [u32; 4],
}

const EMPTY_NODE: Node4 = Node4 {
    b: [Vec4::INFINITY; 6],
    child: [u32::MAX; 4],
    count: [0; 4],
};

/// A ray prepared for box tests: origin and the reciprocal of its direction (no component is
/// infinite: a zero component is replaced by ±1e-30 first, so slab products never form 0 · ∞),
/// and the slab index of the near face on each axis.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxRay {
    o: [Vec4; 3],
    inv: [Vec4; 3],
    near: [usize; 3],
}

impl BoxRay {
    /// Prepares the ray from `o` along `d` (any length).
    #[inline]
    pub(crate) fn new(o: Vec3, d: Vec3) -> Self {
        let inv = |v: f32| {
            let v = if v.abs() < 1e-30 {
                1e-30f32.copysign(v)
            } else {
                v
            };
            1.0 / v
        };
        let i = [inv(d.x), inv(d.y), inv(d.z)];
        BoxRay {
            o: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(i[0]), Vec4::splat(i[1]), Vec4::splat(i[2])],
            near: [
                (i[0] < 0.0) as usize,
                2 + (i[1] < 0.0) as usize,
                4 + (i[2] < 0.0) as usize,
            ],
        }
    }

    /// Entry distances of the four children and the mask of those the ray meets in
    /// [0, `t_max`].
    #[inline(always)]
    fn test(&self, n: &Node4, t_max: f32) -> (Vec4, u32) {
        let [nx, ny, nz] = self.near;
        let tn_x = (n.b[nx] - self.o[0]) * self.inv[0];
        let tf_x = (n.b[nx ^ 1] - self.o[0]) * self.inv[0];
        let tn_y = (n.b[ny] - self.o[1]) * self.inv[1];
        let tf_y = (n.b[ny ^ 1] - self.o[1]) * self.inv[1];
        let tn_z = (n.b[nz] - self.o[2]) * self.inv[2];
        let tf_z = (n.b[nz ^ 1] - self.o[2]) * self.inv[2];
        let t_near = tn_x.max(tn_y).max(tn_z).max(Vec4::ZERO);
        let t_far = tf_x.min(tf_y).min(tf_z).min(Vec4::splat(t_max));
        (t_near, t_near.cmple(t_far).bitmask())
    }
}

/// A built hierarchy: the nodes (root at 0; empty when there are no primitives) and the
/// primitive order the leaves index.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh4 {
    nodes: Vec<Node4>,
}

#[derive(Clone, Copy)]
struct BinNode {
    bounds: Bx,
    /// Left child index (inner) or first primitive (leaf).
    first: u32,
    /// 0 for an inner node.
    count: u32,
}

/// The build's box: SIMD lanes and inlined operations (the scene's `Aabb` methods are not
/// inlined across crates, which made the build several times slower).
#[derive(Clone, Copy, Debug)]
struct Bx {
    min: Vec3A,
    max: Vec3A,
}

impl Bx {
    const EMPTY: Bx = Bx {
        min: Vec3A::INFINITY,
        max: Vec3A::NEG_INFINITY,
    };

    #[inline(always)]
    fn union(self, o: Bx) -> Bx {
        Bx {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    #[inline(always)]
    fn grow(&mut self, p: Vec3A) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// Half the surface area (0 for an empty box).
    #[inline(always)]
    fn area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3A::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

impl Bvh4 {
    /// Builds over primitive `boxes` (non-empty, finite), at most `max_leaf` primitives per leaf
    /// unless the depth limit forces more. Returns the hierarchy and the primitive order.
    pub(crate) fn build(boxes: &[Aabb], max_leaf: usize) -> (Bvh4, Vec<u32>) {
        if boxes.is_empty() {
            return (Bvh4::default(), Vec::new());
        }
        let boxes: Vec<Bx> = boxes
            .iter()
            .map(|b| Bx {
                min: b.min.into(),
                max: b.max.into(),
            })
            .collect();
        let centroids: Vec<Vec3A> = boxes.iter().map(|b| (b.min + b.max) * 0.5).collect();
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        let bin = build_binary(&boxes, &centroids, &mut order, max_leaf.max(1));
        (
            Bvh4 {
                nodes: collapse(&bin),
            },
            order,
        )
    }

    /// The boxes of the root's grandchildren (or of its children where those are leaves): up
    /// to 16 boxes whose union is the whole, used to bound a transformed instance far more
    /// tightly than its transformed overall box.
    pub(crate) fn cover(&self) -> Vec<Aabb> {
        let mut out = Vec::new();
        let Some(root) = self.nodes.first() else {
            return out;
        };
        let slot_box = |n: &Node4, s: usize| Aabb {
            min: Vec3::new(n.b[0][s], n.b[2][s], n.b[4][s]),
            max: Vec3::new(n.b[1][s], n.b[3][s], n.b[5][s]),
        };
        for s in 0..4 {
            if root.child[s] == u32::MAX {
                continue;
            }
            if root.count[s] > 0 {
                out.push(slot_box(root, s));
                continue;
            }
            let n = &self.nodes[root.child[s] as usize];
            for t in 0..4 {
                if n.child[t] != u32::MAX {
                    out.push(slot_box(n, t));
                }
            }
        }
        out
    }

    /// Number of 4-wide nodes.
    pub(crate) fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes held by the nodes.
    pub(crate) fn bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node4>()
    }

    /// Visits the leaves the ray meets, nearest box first, calling `leaf(first, count, t_max)`;
    /// the callback lowers `t_max` when it finds a closer hit, which prunes the rest.
    #[inline(always)]
    pub(crate) fn closest<F: FnMut(u32, u32, &mut f32)>(
        &self,
        ray: &BoxRay,
        t_max: &mut f32,
        mut leaf: F,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        // Left uninitialised: filling 2 kB per query cost 5 % of the render.
        let mut stack = [const { MaybeUninit::<(u32, u32, f32)>::uninit() }; STACK];
        let mut sp = 0usize;
        let (mut node, mut count) = (0u32, 0u32);
        loop {
            if count == 0 {
                let n = &self.nodes[node as usize];
                let (t_near, mut mask) = ray.test(n, *t_max);
                if mask == 0 {
                    if !pop(&stack, &mut sp, &mut node, &mut count, *t_max) {
                        return;
                    }
                    continue;
                }
                let tn = t_near.to_array();
                if mask & (mask - 1) == 0 {
                    let i = mask.trailing_zeros() as usize;
                    node = n.child[i];
                    count = n.count[i];
                    continue;
                }
                let i0 = mask.trailing_zeros() as usize;
                let rest = mask & (mask - 1);
                if rest & (rest - 1) == 0 {
                    // Exactly two children, the common case: push the farther one.
                    let i1 = rest.trailing_zeros() as usize;
                    let (near, far) = if tn[i1] < tn[i0] { (i1, i0) } else { (i0, i1) };
                    stack[sp].write((n.child[far], n.count[far], tn[far]));
                    sp += 1;
                    node = n.child[near];
                    count = n.count[near];
                    continue;
                }
                // Three or four children: sort by entry distance, push all but the nearest.
                let mut hit = [(0u32, 0u32, 0f32); 4];
                let mut k = 0usize;
                while mask != 0 {
                    let i = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let item = (n.child[i], n.count[i], tn[i]);
                    let mut j = k;
                    while j > 0 && hit[j - 1].2 < item.2 {
                        hit[j] = hit[j - 1];
                        j -= 1;
                    }
                    hit[j] = item;
                    k += 1;
                }
                // `hit` is sorted farthest first; the last one is the nearest.
                for &h in &hit[..k - 1] {
                    stack[sp].write(h);
                    sp += 1;
                }
                node = hit[k - 1].0;
                count = hit[k - 1].1;
            } else {
                leaf(node, count, t_max);
                if !pop(&stack, &mut sp, &mut node, &mut count, *t_max) {
                    return;
                }
            }
        }
    }

    /// Visits the leaves the ray meets in [0, `t_max`] until `leaf(first, count)` returns true;
    /// returns whether it did.
    #[inline(always)]
    pub(crate) fn any<F: FnMut(u32, u32) -> bool>(
        &self,
        ray: &BoxRay,
        t_max: f32,
        mut leaf: F,
    ) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut stack = [const { MaybeUninit::<(u32, u32)>::uninit() }; STACK];
        let mut sp = 0usize;
        let (mut node, mut count) = (0u32, 0u32);
        loop {
            if count == 0 {
                let n = &self.nodes[node as usize];
                let (_, mut mask) = ray.test(n, t_max);
                while mask != 0 {
                    let i = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    stack[sp].write((n.child[i], n.count[i]));
                    sp += 1;
                }
            } else if leaf(node, count) {
                return true;
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            // SAFETY: every entry below `sp` was written by the push above before `sp` passed it.
            (node, count) = unsafe { stack[sp].assume_init() };
        }
    }
}

#[inline(always)]
fn pop(
    stack: &[MaybeUninit<(u32, u32, f32)>; STACK],
    sp: &mut usize,
    node: &mut u32,
    count: &mut u32,
    t_max: f32,
) -> bool {
    while *sp > 0 {
        *sp -= 1;
        // SAFETY: every entry below `sp` was written by a push before `sp` passed it.
        let (n, c, t) = unsafe { stack[*sp].assume_init() };
        if t <= t_max {
            *node = n;
            *count = c;
            return true;
        }
    }
    false
}

/// Binned-SAH binary build; reorders `order` so that every leaf is a contiguous range.
fn build_binary(
    boxes: &[Bx],
    centroids: &[Vec3A],
    order: &mut [u32],
    max_leaf: usize,
) -> Vec<BinNode> {
    let range_bounds = |ids: &[u32]| -> (Bx, Bx) {
        let mut b = Bx::EMPTY;
        let mut c = Bx::EMPTY;
        for &i in ids {
            b = b.union(boxes[i as usize]);
            c.grow(centroids[i as usize]);
        }
        (b, c)
    };
    let mut nodes = Vec::with_capacity(2 * order.len() / max_leaf.max(1) + 1);
    let placeholder = BinNode {
        bounds: Bx::EMPTY,
        first: 0,
        count: 0,
    };
    nodes.push(placeholder);
    // (node, start, end, depth)
    let mut todo = vec![(0usize, 0usize, order.len(), 0usize)];
    while let Some((ni, start, end, depth)) = todo.pop() {
        let n = end - start;
        let ids = &mut order[start..end];
        let (bounds, cb) = range_bounds(ids);
        let as_leaf = BinNode {
            bounds,
            first: start as u32,
            count: n as u32,
        };
        if n <= 1 || depth >= MAX_DEPTH {
            nodes[ni] = as_leaf;
            continue;
        }
        // Equal-width centroid bins on all three axes in one pass.
        let extent = cb.max - cb.min;
        let scale = Vec3A::select(
            extent.cmpgt(Vec3A::ZERO),
            Vec3A::splat(BINS as f32) / extent,
            Vec3A::ZERO,
        );
        let bin_of = |c: Vec3A| -> [usize; 3] {
            let k = ((c - cb.min) * scale).min(Vec3A::splat((BINS - 1) as f32));
            [k.x as usize, k.y as usize, k.z as usize]
        };
        let mut bin_b = [[Bx::EMPTY; BINS]; 3];
        let mut bin_n = [[0u32; BINS]; 3];
        for &i in ids.iter() {
            let k = bin_of(centroids[i as usize]);
            let b = boxes[i as usize];
            for a in 0..3 {
                bin_b[a][k[a]] = bin_b[a][k[a]].union(b);
                bin_n[a][k[a]] += 1;
            }
        }
        let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, first right bin)
        for a in 0..3 {
            if extent[a] <= 0.0 || extent[a].is_nan() {
                continue;
            }
            let mut left_area = [0.0f32; BINS];
            let mut left_n = [0u32; BINS];
            let mut acc = Bx::EMPTY;
            let mut cnt = 0;
            for k in 0..BINS - 1 {
                acc = acc.union(bin_b[a][k]);
                cnt += bin_n[a][k];
                left_area[k] = acc.area();
                left_n[k] = cnt;
            }
            let mut acc = Bx::EMPTY;
            let mut cnt = 0;
            for k in (1..BINS).rev() {
                acc = acc.union(bin_b[a][k]);
                cnt += bin_n[a][k];
                let ln = left_n[k - 1];
                if ln == 0 || cnt == 0 {
                    continue;
                }
                let cost = left_area[k - 1] * ln as f32 + acc.area() * cnt as f32;
                if best.is_none_or(|b| cost < b.0) {
                    best = Some((cost, a, k));
                }
            }
        }
        let parent_area = bounds.area().max(f32::MIN_POSITIVE);
        let split_at = match best {
            Some((cost, a, k)) => {
                let sah = COST_TRAVERSAL + cost / parent_area;
                if sah >= n as f32 && n <= max_leaf {
                    nodes[ni] = as_leaf;
                    continue;
                }
                let mut mid = 0;
                for j in 0..n {
                    if bin_of(centroids[ids[j] as usize])[a] < k {
                        ids.swap(j, mid);
                        mid += 1;
                    }
                }
                mid
            }
            None => {
                // All centroids coincide: split in index order if the leaf would be too big.
                if n <= max_leaf {
                    nodes[ni] = as_leaf;
                    continue;
                }
                n / 2
            }
        };
        let split_at = if split_at == 0 || split_at == n {
            n / 2
        } else {
            split_at
        };
        let left = nodes.len();
        nodes.push(placeholder);
        nodes.push(placeholder);
        nodes[ni] = BinNode {
            bounds,
            first: left as u32,
            count: 0,
        };
        todo.push((left + 1, start + split_at, end, depth + 1));
        todo.push((left, start, start + split_at, depth + 1));
    }
    nodes
}

/// Collapses the binary tree into 4-wide nodes: each node takes its binary node's two children
/// and repeatedly opens the inner child of largest surface area until it has four.
fn collapse(bin: &[BinNode]) -> Vec<Node4> {
    let mut out = vec![EMPTY_NODE];
    // (binary node, 4-wide slot to fill)
    let mut todo = vec![(0usize, 0usize)];
    while let Some((bi, oi)) = todo.pop() {
        let b = bin[bi];
        let mut kids: Vec<usize> = if b.count > 0 {
            vec![bi]
        } else {
            vec![b.first as usize, b.first as usize + 1]
        };
        while kids.len() < 4 {
            let open = kids
                .iter()
                .enumerate()
                .filter(|(_, &k)| bin[k].count == 0)
                .max_by(|a, b| bin[*a.1].bounds.area().total_cmp(&bin[*b.1].bounds.area()));
            let Some((pos, &k)) = open else { break };
            let first = bin[k].first as usize;
            kids[pos] = first;
            kids.push(first + 1);
        }
        let mut node = EMPTY_NODE;
        for (slot, &k) in kids.iter().enumerate() {
            let c = bin[k];
            for a in 0..3 {
                node.b[2 * a][slot] = c.bounds.min[a];
                node.b[2 * a + 1][slot] = c.bounds.max[a];
            }
            if c.count > 0 {
                node.child[slot] = c.first;
                node.count[slot] = c.count;
            } else {
                node.child[slot] = out.len() as u32;
                node.count[slot] = 0;
                todo.push((k, out.len()));
                out.push(EMPTY_NODE);
            }
        }
        out[oi] = node;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use sylva_optics::rng::Rng;

    fn random_boxes(n: usize, seed: u32) -> Vec<Aabb> {
        let mut r = Rng::new(seed, 0, 0, 0);
        (0..n)
            .map(|_| {
                let c = Vec3::new(r.next_f32(), r.next_f32(), r.next_f32()) * 10.0;
                let e = Vec3::new(r.next_f32(), r.next_f32(), r.next_f32()) * 0.3;
                Aabb {
                    min: c - e,
                    max: c + e,
                }
            })
            .collect()
    }

    fn slab(b: &Aabb, o: Vec3, d: Vec3, t_max: f32) -> bool {
        let mut t0 = 0.0f32;
        let mut t1 = t_max;
        for a in 0..3 {
            let inv = 1.0 / d[a];
            let (mut n, mut f) = ((b.min[a] - o[a]) * inv, (b.max[a] - o[a]) * inv);
            if n > f {
                std::mem::swap(&mut n, &mut f);
            }
            t0 = t0.max(n);
            t1 = t1.min(f);
        }
        t0 <= t1
    }

    #[test]
    fn every_primitive_is_in_exactly_one_leaf() {
        for (n, leaf) in [(1usize, 4usize), (2, 1), (7, 4), (1000, 4), (333, 1)] {
            let boxes = random_boxes(n, n as u32);
            let (bvh, order) = Bvh4::build(&boxes, leaf);
            let mut seen = vec![0u32; n];
            for node in &bvh.nodes {
                for s in 0..4 {
                    if node.count[s] > 0 {
                        for p in node.child[s]..node.child[s] + node.count[s] {
                            seen[order[p as usize] as usize] += 1;
                        }
                    }
                }
            }
            assert!(seen.iter().all(|&s| s == 1), "n {n}: {seen:?}");
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n as u32).collect::<Vec<_>>());
        }
    }

    #[test]
    fn traversal_finds_every_box_a_ray_meets() {
        let boxes = random_boxes(500, 9);
        let (bvh, order) = Bvh4::build(&boxes, 2);
        let mut r = Rng::new(4, 0, 0, 0);
        for _ in 0..300 {
            let o = Vec3::new(r.next_f32(), r.next_f32(), r.next_f32()) * 12.0 - 1.0;
            let d = Vec3::new(r.next_f32() - 0.5, r.next_f32() - 0.5, r.next_f32() - 0.5);
            let t_max = 8.0 * r.next_f32();
            let want: Vec<u32> = (0..boxes.len() as u32)
                .filter(|&i| slab(&boxes[i as usize], o, d, t_max))
                .collect();
            let ray = BoxRay::new(o, d);
            let mut got = Vec::new();
            let mut t = t_max;
            bvh.closest(&ray, &mut t, |first, count, _| {
                got.extend((first..first + count).map(|p| order[p as usize]));
            });
            got.retain(|&i| slab(&boxes[i as usize], o, d, t_max));
            got.sort_unstable();
            assert_eq!(got, want);
            let any = bvh.any(&ray, t_max, |first, count| {
                (first..first + count)
                    .any(|p| slab(&boxes[order[p as usize] as usize], o, d, t_max))
            });
            assert_eq!(any, !want.is_empty());
        }
    }

    #[test]
    fn identical_boxes_still_build() {
        let b = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        let (bvh, order) = Bvh4::build(&vec![b; 100], 4);
        assert_eq!(order.len(), 100);
        assert!(bvh.node_count() > 1);
    }
}
