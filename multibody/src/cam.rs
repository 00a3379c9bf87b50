//! The cam–follower contact solved on parry geometry (thesis Ch. 5.2).
//!
//! A flat follower's face touches a lobe only on its convex hull, so the follower's lift at a cam
//! angle is the hull's support distance in the follower's direction, and the contact point is the
//! support point: exact for non-convex lobes too. The lobe is a parry `ConvexPolyhedron` (the
//! profile extruded across the cam's width); each angle is one support-map query with the
//! direction turned into the lobe's frame, instead of the thesis' rotation of every profile
//! point (Eq. 5.7).
//!
//! A roller follower (beyond the thesis) of radius r_f rides the lobe itself, concave flanks
//! included where the roller fits into them: its centre's height at a cam angle is the highest
//! point of the follower axis within r_f of the lobe outline (a parry `Polyline`, so every
//! segment counts, not only the vertices), found by a best-first search of the outline's parry
//! BVH with each segment's capsule top in closed form.
//!
//! Frame: cam centre at the origin, the follower above it along +y, its face normal −y. A cam
//! angle φ (rad) turns the lobe by s_r·φ, s_r = +1 counter-clockwise, −1 clockwise (Eq. 5.8
//! takes φ = crank angle / 2).

use crate::error::MultibodyError;
use rapier3d_f64::parry::partitioning::BvhNode;
use rapier3d_f64::parry::shape::{ConvexPolyhedron, Polyline, SupportMap};
use rapier3d_f64::prelude::Vector;

/// A follower's contact at one cam angle (the flat follower's, and the roller's too).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatContact {
    /// Follower lift above the base circle (m), before any valve clearance; for a roller, the
    /// rise of its centre above r_b + r_f.
    pub lift: f64,
    /// Effective radius of the cam torque (m), signed (Fig. 5.10): for a flat follower the
    /// contact point's offset across the follower axis, for a roller the moment arm
    /// −y_c·n_x/n_y of the contact force; the cam torque is T = −R_eff·F (Eq. 5.9).
    pub effective_radius: f64,
}

/// A lobe ready for contact queries.
pub struct FlatFollowerSolver {
    hull: ConvexPolyhedron,
    base_radius: f64,
    direction: f64,
    /// The outline's largest radius (m): the support distance at the peak, exactly.
    farthest: f64,
}

impl std::fmt::Debug for FlatFollowerSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FlatFollowerSolver")
            .field("base_radius", &self.base_radius)
            .field("direction", &self.direction)
            .field("farthest", &self.farthest)
            .finish()
    }
}

impl FlatFollowerSolver {
    /// From a profile of (cam angle (rad), radius (m)) points around the lobe; `base_radius` is
    /// the radius lift is measured from (m), `counter_clockwise` the rotation direction.
    pub fn new(
        profile: &[(f64, f64)],
        base_radius: f64,
        counter_clockwise: bool,
    ) -> Result<Self, MultibodyError> {
        let bad = |reason: String| MultibodyError::Setting {
            setting: "cam profile",
            reason,
        };
        let outline = outline(profile)?;
        let width = profile.iter().map(|p| p.1).fold(0.0, f64::max);
        // A flat face touches only the convex hull; build it in the plane (monotone chain) and
        // extrude it into a prism mesh for parry (its 3-D hull builder is slow on the prism's
        // thousands of coplanar cap points).
        let hull2 = convex_hull(&outline);
        if hull2.len() < 3 {
            return Err(bad("its convex hull is degenerate".into()));
        }
        let n = hull2.len() as u32;
        let mut points = Vec::with_capacity(2 * hull2.len());
        for &(x, y) in &hull2 {
            points.push(Vector::new(x, y, -width));
        }
        for &(x, y) in &hull2 {
            points.push(Vector::new(x, y, width));
        }
        let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(4 * hull2.len());
        for i in 1..n - 1 {
            triangles.push([0, i + 1, i]); // bottom cap, facing −z
            triangles.push([n, n + i, n + i + 1]); // top cap, facing +z
        }
        for i in 0..n {
            let j = (i + 1) % n;
            triangles.push([i, j, n + j]);
            triangles.push([i, n + j, n + i]);
        }
        let hull = ConvexPolyhedron::from_convex_mesh(points, &triangles)
            .ok_or_else(|| bad("its convex hull is degenerate".into()))?;
        Ok(Self {
            hull,
            base_radius,
            direction: if counter_clockwise { 1.0 } else { -1.0 },
            farthest: hull2.iter().map(|p| p.0.hypot(p.1)).fold(0.0, f64::max),
        })
    }

    /// The contact at cam angle φ (rad).
    pub fn contact(&self, cam_angle: f64) -> FlatContact {
        // the lobe turned by β = s_r·φ; query the follower's direction (+y) turned by −β
        let beta = self.direction * cam_angle;
        let (s, c) = beta.sin_cos();
        // rotate (0, 1) by −β: (sin β, cos β)
        let d = Vector::new(s, c, 0.0);
        let p = self.hull.local_support_point(d);
        // back into the world: rotate p by +β
        let world_x = p.x * c - p.y * s;
        let world_y = p.x * s + p.y * c;
        FlatContact {
            lift: world_y - self.base_radius,
            effective_radius: world_x,
        }
    }

    /// The cam angle of the lobe's centreline (rad, in [0, 2π)): midway between the opening
    /// and the closing flank where each crosses half the peak lift.
    ///
    /// The equal-lift construction of a lobe's centreline on a cam doctor or a degree wheel:
    /// with h(φ) the follower lift above the base radius and h_max its largest value (the
    /// outline's farthest point from the cam centre less the base radius, exactly),
    /// φ_centre = (φ_up + φ_down)/2, where φ_up is the last angle before the peak with
    /// h = h_max/2 on the way up and φ_down the first after it on the way down (found on a
    /// 0.25° scan, then by bisection to rounding). For a
    /// lobe symmetric about its nose it is the nose; on a measured lobe, read where the flanks
    /// are steep, it does not move with the reading noise on the nose as the peak's own angle
    /// does. Not in the thesis, which times a lobe by its opening and closing (Ch. 5.3).
    ///
    /// An error if the scan finds no lift above the base radius, or none below half the peak.
    ///
    /// ```
    /// use vengine_multibody::cam::FlatFollowerSolver;
    /// // an eccentric circle, radius 20 mm, centred 4 mm from the cam centre along −y of the
    /// // lobe's frame: the flat-follower lift is e·(1 − cos φ), half its 8 mm peak at
    /// // φ = π/2 and 3π/2, so the centreline is at φ = π
    /// let profile: Vec<(f64, f64)> = (0..3600)
    ///     .map(|i| {
    ///         let t = 2.0 * std::f64::consts::PI * i as f64 / 3600.0;
    ///         let (x, y) = (0.02 * t.sin(), -0.004 + 0.02 * t.cos());
    ///         (x.atan2(y), x.hypot(y))
    ///     })
    ///     .collect();
    /// let solver = FlatFollowerSolver::new(&profile, 0.016, true).unwrap();
    /// assert!((solver.lobe_centreline().unwrap() - std::f64::consts::PI).abs() < 1e-9);
    /// ```
    pub fn lobe_centreline(&self) -> Result<f64, MultibodyError> {
        // the peak lift exactly: the farthest outline point is a hull vertex, and the follower
        // meets it square when it points along the follower's axis
        centreline(
            &|phi| self.contact(phi).lift,
            self.farthest - self.base_radius,
            self.farthest,
        )
    }
}

/// The cam angle midway between a lift curve's flanks where each crosses half of `high`, its
/// peak lift (m): [`FlatFollowerSolver::lobe_centreline`]'s construction for any follower.
/// `radius` is the lobe's farthest radius (m): a peak lift below 1e-9 of it is the rounding of
/// a round lobe's points, not a lift, and its centreline is undefined.
fn centreline(lift_at: &dyn Fn(f64) -> f64, high: f64, radius: f64) -> Result<f64, MultibodyError> {
    use std::f64::consts::TAU;
    const SCAN: usize = 1440;
    let bad = |reason: &str| MultibodyError::Setting {
        setting: "cam profile",
        reason: reason.to_string(),
    };
    let step = TAU / SCAN as f64;
    let angle = |k: usize| step * k as f64;
    if !(high > 1e-9 * radius && high.is_finite()) {
        return Err(bad("the lobe has no lift: the centreline is undefined"));
    }
    let lift: Vec<f64> = (0..SCAN).map(|k| lift_at(angle(k))).collect();
    let peak_at = (0..SCAN).fold(0, |best, k| if lift[k] > lift[best] { k } else { best });
    let half = 0.5 * high;
    // walk from the peak to the first scanned angle below half lift, either way round
    let below = |step: isize| {
        (1..=SCAN as isize)
            .map(|j| (peak_at as isize + step * j).rem_euclid(SCAN as isize) as usize)
            .find(|&k| lift[k] < half)
            .ok_or_else(|| {
                bad("the lift never falls below half its peak: the centreline is undefined")
            })
    };
    let crossing = |mut lo: f64, mut hi: f64| {
        // lift(lo) < half ≤ lift(hi), lo and hi one scan step apart (either order): 45
        // halvings take the step's 4.4e-3 rad to 1.2e-16
        for _ in 0..45 {
            let mid = 0.5 * (lo + hi);
            if lift_at(mid) < half {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let up = below(-1)?;
    let down = below(1)?;
    let opening = crossing(angle(up), angle(up) + step);
    let closing = crossing(angle(down), angle(down) - step);
    let width = (closing - opening).rem_euclid(TAU);
    Ok((opening + 0.5 * width).rem_euclid(TAU))
}

/// The lobe outline in its own frame (angle measured from +y towards +x), after checking the
/// profile.
fn outline(profile: &[(f64, f64)]) -> Result<Vec<(f64, f64)>, MultibodyError> {
    let bad = |reason: String| MultibodyError::Setting {
        setting: "cam profile",
        reason,
    };
    if profile.len() < 3 {
        return Err(bad(format!(
            "{} points cannot outline a lobe",
            profile.len()
        )));
    }
    if let Some((a, r)) = profile
        .iter()
        .find(|(a, r)| !a.is_finite() || !r.is_finite() || *r <= 0.0)
    {
        return Err(bad(format!(
            "point ({a}, {r}) is not a finite angle with a positive radius"
        )));
    }
    Ok(profile
        .iter()
        .map(|&(a, r)| {
            let (s, c) = a.sin_cos();
            (r * s, r * c)
        })
        .collect())
}

/// A lobe ready for roller-follower contact queries: an in-line roller of radius r_f whose
/// centre moves along the follower axis (+y through the cam centre).
pub struct RollerFollowerSolver {
    outline: Polyline,
    roller_radius: f64,
    base_radius: f64,
    direction: f64,
    /// The outline's largest radius (m).
    farthest: f64,
}

impl std::fmt::Debug for RollerFollowerSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RollerFollowerSolver")
            .field("roller_radius", &self.roller_radius)
            .field("base_radius", &self.base_radius)
            .field("direction", &self.direction)
            .field("farthest", &self.farthest)
            .finish()
    }
}

impl RollerFollowerSolver {
    /// From a profile of (cam angle (rad), radius (m)) points around the lobe (closed into a
    /// loop), the roller radius r_f (m), the base radius lift is measured from (m) and the
    /// rotation direction. Lift is the roller centre's rise above r_b + r_f.
    pub fn new(
        profile: &[(f64, f64)],
        roller_radius: f64,
        base_radius: f64,
        counter_clockwise: bool,
    ) -> Result<Self, MultibodyError> {
        if !(roller_radius.is_finite() && roller_radius > 0.0) {
            return Err(MultibodyError::Setting {
                setting: "roller radius",
                reason: format!("{roller_radius} m is not a positive length"),
            });
        }
        let outline = outline(profile)?;
        let vertices: Vec<Vector> = outline
            .iter()
            .map(|&(x, y)| Vector::new(x, y, 0.0))
            .collect();
        let n = vertices.len() as u32;
        let indices: Vec<[u32; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
        Ok(Self {
            outline: Polyline::new(vertices, Some(indices)),
            roller_radius,
            base_radius,
            direction: if counter_clockwise { 1.0 } else { -1.0 },
            farthest: outline.iter().map(|p| p.0.hypot(p.1)).fold(0.0, f64::max),
        })
    }

    /// The cam angle of the lobe's centreline (rad, in [0, 2π)) as the roller sees it: midway
    /// between the roller's lift curve's flanks where each crosses half its peak, the
    /// construction of [`FlatFollowerSolver::lobe_centreline`]. The peak is exact here too: no
    /// outline point is farther than r_max from the cam centre, so the roller's centre never
    /// rises above r_max + r_f, and it rests there (touching the farthest point alone, the
    /// rest of the outline inside the roller's circle's lower arc) when the axis passes
    /// through that point: h_max = r_max − r_b.
    ///
    /// ```
    /// use vengine_multibody::cam::RollerFollowerSolver;
    /// // the eccentric circle of FlatFollowerSolver::lobe_centreline's example under a 10 mm
    /// // roller: lift −e·cos φ + √((r_c + r_f)² − e²·sin²φ) − (r_c − e) − r_f, even about
    /// // φ = π, so the centreline is at π
    /// let profile: Vec<(f64, f64)> = (0..3600)
    ///     .map(|i| {
    ///         let t = 2.0 * std::f64::consts::PI * i as f64 / 3600.0;
    ///         let (x, y) = (0.02 * t.sin(), -0.004 + 0.02 * t.cos());
    ///         (x.atan2(y), x.hypot(y))
    ///     })
    ///     .collect();
    /// let solver = RollerFollowerSolver::new(&profile, 0.01, 0.016, true).unwrap();
    /// assert!((solver.lobe_centreline().unwrap() - std::f64::consts::PI).abs() < 1e-6);
    /// ```
    pub fn lobe_centreline(&self) -> Result<f64, MultibodyError> {
        centreline(
            &|phi| self.contact(phi).lift,
            self.farthest - self.base_radius,
            self.farthest,
        )
    }

    /// The contact at cam angle φ (rad). The effective radius is the moment arm of the
    /// follower force about the cam centre: the contact normal n passes through the roller
    /// centre (0, y_c), so with the guide taking the side load R_eff = −y_c·n_x/n_y (for a flat
    /// follower, n = (0, 1) and R_eff is the contact offset). Virtual work makes it the lift's
    /// derivative with respect to the lobe's turn, dh/d(s_r·φ) = R_eff, for both followers.
    /// NaN if the profile does not surround the cam centre (a profile read by
    /// `vengine::logs::read_cam_profile` always does: it covers the revolution).
    pub fn contact(&self, cam_angle: f64) -> FlatContact {
        let beta = self.direction * cam_angle;
        let (sin_b, cos_b) = beta.sin_cos();
        let rf = self.roller_radius;
        let world = |v: Vector| (v.x * cos_b - v.y * sin_b, v.x * sin_b + v.y * cos_b);
        // The roller rests where the highest of the segments' capsules (radius r_f) meets the
        // follower axis: a best-first search of parry's BVH of the outline, each node bounded
        // by its box turned into the world (no segment in it reaches the axis unless the box's
        // x-range comes within r_f of it, nor touches the roller higher than the box's top plus
        // r_f), each segment by the top of the axis' chord through its capsule. Exact, for any
        // roller against any lobe. (Parry's shape cast of the ball, with a refinement, did this
        // before: on a spike's near-vertical flank the refinement jumped clear of the lobe, and
        // a roller 600 times smaller than a spiked lobe was cast through it — the regression
        // tests on damaged lobes.)
        let node_cost = |node: &BvhNode, _: f64| {
            let (lo, hi) = (node.mins(), node.maxs());
            let (mut x_lo, mut x_hi, mut y_hi) = (f64::MAX, f64::MIN, f64::MIN);
            for (x, y) in [(lo.x, lo.y), (lo.x, hi.y), (hi.x, lo.y), (hi.x, hi.y)] {
                let (wx, wy) = world(Vector::new(x, y, 0.0));
                x_lo = x_lo.min(wx);
                x_hi = x_hi.max(wx);
                y_hi = y_hi.max(wy);
            }
            if x_lo > rf || x_hi < -rf {
                f64::MAX
            } else {
                -(y_hi + rf)
            }
        };
        let segment_cost = |i: u32, _: f64| {
            let segment = self.outline.segment(i);
            capsule_top_on_axis(world(segment.a), world(segment.b), rf).map(|top| -top)
        };
        let Some((i, cost)) = self
            .outline
            .bvh()
            .find_best(f64::MAX, node_cost, segment_cost)
        else {
            // unreachable for a valid lobe: its outline surrounds the axis
            return FlatContact {
                lift: f64::NAN,
                effective_radius: f64::NAN,
            };
        };
        let centre = -cost;
        let segment = self.outline.segment(i);
        let (a, b) = (world(segment.a), world(segment.b));
        // the contact normal: from the closest point of the segment to the centre
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let length2 = dx * dx + dy * dy;
        let t = if length2 > 0.0 {
            ((-a.0) * dx + (centre - a.1) * dy) / length2
        } else {
            0.0
        };
        let t = t.clamp(0.0, 1.0);
        let (nx, ny) = (-(a.0 + t * dx), centre - (a.1 + t * dy));
        let n = nx.hypot(ny);
        let normal = Vector::new(nx / n, ny / n, 0.0);
        FlatContact {
            lift: centre - self.base_radius - self.roller_radius,
            effective_radius: -centre * normal.x / normal.y,
        }
    }
}

/// The highest point of the follower axis (x = 0) within `radius` of the segment a–b: the
/// top of the axis' chord through the segment's capsule, where a ball centred there just
/// touches it. It lies on an end cap (y_end + √(r² − x_end²)) or on one of the two lines
/// parallel to the segment at distance r, where the foot of the perpendicular falls within
/// the segment. `None` if the axis misses the capsule.
fn capsule_top_on_axis(a: (f64, f64), b: (f64, f64), radius: f64) -> Option<f64> {
    let mut top: Option<f64> = None;
    let mut consider = |y: f64| {
        if y.is_finite() && top.is_none_or(|t| y > t) {
            top = Some(y);
        }
    };
    for (x, y) in [a, b] {
        if x.abs() <= radius {
            consider(y + (radius * radius - x * x).sqrt());
        }
    }
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let length = dx.hypot(dy);
    // a segment crossing the axis at a slope: its offset lines meet the axis
    if length > 0.0 && dx != 0.0 {
        let (nx, ny) = (-dy / length, dx / length);
        for side in [-1.0, 1.0] {
            // the point (0, y) at distance r on this side: n·((0, y) − a) = side·r
            let y = (side * radius + nx * a.0 + ny * a.1) / ny;
            let t = ((-a.0) * dx + (y - a.1) * dy) / (length * length);
            if (0.0..=1.0).contains(&t) {
                consider(y);
            }
        }
    }
    top
}

/// Convex hull of planar points, counter-clockwise, without collinear points (Andrew's
/// monotone chain).
fn convex_hull(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    // Andrew's monotone chain: the lower hull left to right, then the upper hull right to
    // left, which must not pop into the lower one (without that floor the upper pass, starting
    // from the rightmost point's predecessor, removed the rightmost point itself: a regression
    // found by the eccentric-cam property test, the flat follower's lift 1.5% of a sag low
    // where the follower faces that point)
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * p.len());
    for &q in &p {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
            hull.pop();
        }
        hull.push(q);
    }
    let floor = hull.len() + 1;
    for &q in p.iter().rev().skip(1) {
        while hull.len() >= floor && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
            hull.pop();
        }
        hull.push(q);
    }
    hull.pop(); // the first point again
    hull
}

#[cfg(test)]
mod capsule_tests {
    use super::capsule_top_on_axis;

    /// Worked by hand: a flat segment's offset line, an end cap, a vertical segment's cap, a
    /// 45° segment's offset line at r·√2, and a miss.
    #[test]
    fn the_top_of_the_axis_chord_through_a_capsule() {
        let close = |got: Option<f64>, want: f64| {
            assert!((got.unwrap() - want).abs() < 1e-15, "{got:?} vs {want}");
        };
        close(capsule_top_on_axis((-1.0, 2.0), (1.0, 2.0), 0.5), 2.5);
        // the segment stops short of the axis: its end's cap, 1 + √(0.25 − 0.09)
        close(
            capsule_top_on_axis((0.3, 1.0), (2.0, 1.0), 0.5),
            1.0 + 0.16f64.sqrt(),
        );
        close(
            capsule_top_on_axis((0.2, 0.0), (0.2, 1.0), 0.5),
            1.0 + 0.21f64.sqrt(),
        );
        close(
            capsule_top_on_axis((-1.0, -1.0), (1.0, 1.0), 0.5),
            0.5 * std::f64::consts::SQRT_2,
        );
        assert_eq!(capsule_top_on_axis((1.0, 0.0), (2.0, 0.0), 0.5), None);
    }
}

#[cfg(test)]
mod hull_tests {
    use super::convex_hull;
    use std::f64::consts::PI;

    /// Points on a circle (any centre, any count, through the polar round trip a cam profile
    /// takes) are all vertices of their hull, the extreme ones included; points inside are
    /// not. Regression: the upper pass used to pop the rightmost point of the eccentric cam the
    /// property test found (r_c = 24.25 mm, e = 0.103·r_c, 3600 points).
    #[test]
    fn every_point_on_a_circle_is_a_hull_vertex() {
        let rc = 0.02424868646219868;
        for (n, cx, cy) in [
            (3600, 0.0, -0.10306242038392448 * rc),
            (3600, 0.0, -0.0025),
            (3600, 0.0, 0.0),
            (7, 0.003, 0.001),
            (1000, -0.001, 0.002),
        ] {
            let mut points: Vec<(f64, f64)> = (0..n)
                .map(|i| {
                    let t = 2.0 * PI * i as f64 / n as f64;
                    let (x, y) = (cx + rc * t.sin(), cy + rc * t.cos());
                    // as a profile: (angle, radius), then back, as the solvers read it
                    let (a, r) = (x.atan2(y), x.hypot(y));
                    (r * a.sin(), r * a.cos())
                })
                .collect();
            points.push((cx, cy)); // the centre: inside
            points.push((cx + 0.001, cy - 0.002));
            let hull = convex_hull(&points);
            for p in &points[..n] {
                assert!(
                    hull.contains(p),
                    "{p:?} dropped (n = {n}, centre {cx}, {cy})"
                );
            }
            assert_eq!(hull.len(), n, "n = {n}");
            // counter-clockwise, every point on or left of every edge
            for k in 0..hull.len() {
                let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
                for p in &points {
                    let cross = (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
                    assert!(cross >= -1e-18, "{p:?} right of edge {k}");
                }
            }
        }
    }
}
