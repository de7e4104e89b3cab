//! Distance from points to a polyline (the reference tip path), exactly as the brute
//! force "minimum over all segments" but in O(N·(M/B + k·B)) instead of O(N·M).
//!
//! The squared distance from p to segment [a, b] is |p − (a + t·(b − a))|² with
//! t = clamp((p − a)·(b − a)/|b − a|², 0, 1) ([`segment_distance2`]). The segments are
//! grouped in blocks of [`BLOCK`] consecutive ones with their axis-aligned bounding box;
//! the squared distance from p to a block's box is a lower bound of its distance to every
//! segment of the block (each closest point lies in the box, which is convex). A query
//! starts with the block that held the previous query's nearest segment (tip samples
//! move along the path, so it is usually the nearest again) and skips every block whose
//! bound exceeds the best distance found so far by more than a round-off margin
//! (1e-12 m² + 1e-9 relative, far above the floating-point error of either quantity).
//! The blocks are grouped again, [`GROUP`] to a box, and a group whose bound exceeds
//! the margin is skipped whole: its box contains its blocks' boxes, so its computed
//! bound is at most each of theirs (max, subtraction, product and sum are monotone in
//! floating point), and a skipped group holds no block the flat scan would evaluate.
//! A path of 800 points then costs ≈ 7 group bounds and one group's 16 block bounds
//! per query instead of 50 block bounds.
//! Every segment that can hold the minimum is evaluated with the same formula as the
//! brute force and the minimum of a set of floats does not depend on the order it is
//! taken in, so the result is bit-identical to the brute force (tested).

use crate::kinematics::Point2;

/// Segments per block.
pub const BLOCK: usize = 16;

/// Blocks per group.
pub const GROUP: usize = 8;

/// Squared distance from `p` to the segment [a, b] (a point when a = b), m².
#[inline]
pub fn segment_distance2(p: &Point2, a: &Point2, b: &Point2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + t * ab)).norm_squared()
}

/// Brute-force minimum of [`segment_distance2`] over all segments of `path` (the oracle).
pub fn distance2_brute_force(p: &Point2, path: &[Point2]) -> f64 {
    path.windows(2)
        .map(|w| segment_distance2(p, &w[0], &w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// A run of segments (a block) or of blocks (a group) with its bounding box.
#[derive(Clone, Copy, Debug)]
struct Block {
    /// First segment (segment i joins points i and i + 1), or first block of a group.
    start: usize,
    /// One past the last segment (block).
    end: usize,
    lo: Point2,
    hi: Point2,
}

impl Block {
    /// Squared distance from p to the box, m².
    #[inline]
    fn bound(&self, p: &Point2) -> f64 {
        let dx = (self.lo.x - p.x).max(p.x - self.hi.x).max(0.0);
        let dz = (self.lo.y - p.y).max(p.y - self.hi.y).max(0.0);
        dx * dx + dz * dz
    }
}

/// A polyline with its blocks' and groups' bounding boxes, for repeated distance
/// queries.
#[derive(Clone, Debug)]
pub struct Polyline<'a> {
    points: &'a [Point2],
    blocks: Vec<Block>,
    groups: Vec<Block>,
}

/// Whether a box at squared distance `bound` can hold a point nearer than `best` (with
/// the round-off margin of the module doc).
#[inline]
fn may_hold(bound: f64, best: f64) -> bool {
    bound <= best + 1e-12 + 1e-9 * best
}

impl<'a> Polyline<'a> {
    /// Blocks of `points` (at least two points for a segment; fewer: no segment).
    pub fn new(points: &'a [Point2]) -> Self {
        let segments = points.len().saturating_sub(1);
        let blocks = (0..segments)
            .step_by(BLOCK)
            .map(|start| {
                let end = (start + BLOCK).min(segments);
                let pts = &points[start..=end];
                let lo = pts.iter().fold(pts[0], |m, p| m.inf(p));
                let hi = pts.iter().fold(pts[0], |m, p| m.sup(p));
                Block { start, end, lo, hi }
            })
            .collect::<Vec<Block>>();
        let groups = blocks
            .chunks(GROUP)
            .enumerate()
            .map(|(g, bs)| Block {
                start: g * GROUP,
                end: g * GROUP + bs.len(),
                lo: bs.iter().fold(bs[0].lo, |m, b| m.inf(&b.lo)),
                hi: bs.iter().fold(bs[0].hi, |m, b| m.sup(&b.hi)),
            })
            .collect();
        Polyline {
            points,
            blocks,
            groups,
        }
    }

    #[inline]
    fn block_min(&self, b: &Block, p: &Point2) -> f64 {
        (b.start..b.end)
            .map(|i| segment_distance2(p, &self.points[i], &self.points[i + 1]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Squared distance from `p` to the polyline (∞ without segments), equal to
    /// [`distance2_brute_force`]. `hint` is the block to try first; it is updated to the
    /// block of the nearest segment.
    pub fn distance2(&self, p: &Point2, hint: &mut usize) -> f64 {
        if self.blocks.is_empty() {
            return f64::INFINITY;
        }
        let first = (*hint).min(self.blocks.len() - 1);
        let mut best = self.block_min(&self.blocks[first], p);
        *hint = first;
        for g in &self.groups {
            if !may_hold(g.bound(p), best) {
                continue;
            }
            for k in g.start..g.end {
                let b = &self.blocks[k];
                if k == first || !may_hold(b.bound(p), best) {
                    continue;
                }
                let m = self.block_min(b, p);
                if m < best {
                    best = m;
                    *hint = k;
                }
            }
        }
        best
    }

    /// RMS over `tip` of the distance to the polyline, m (0 for no samples or no segment).
    pub fn rms_distance(&self, tip: &[Point2]) -> f64 {
        if tip.is_empty() || self.blocks.is_empty() {
            return 0.0;
        }
        let mut hint = 0;
        let s: f64 = tip.iter().map(|p| self.distance2(p, &mut hint)).sum();
        (s / tip.len() as f64).sqrt()
    }
}
