//! One-dimensional searches for the map's operating points, where every evaluation of the
//! function is a run of engine cycles: the ITP root finder and Brent's minimiser, each keeping
//! a bracket, so that its answer carries the guarantee bisection's or golden section's would,
//! in fewer evaluations where the function is smooth.

/// A root of `f` within the bracket (a, f(a)), (b, f(b)), a < b, f(a) and f(b) of opposite
/// signs or one of them zero: an end of a bracket no wider than `tolerance`, the one where |f|
/// is smaller, so within `tolerance` of where f changes sign. By the ITP method (I. F. D.
/// Oliveira and R. H. C. Takahashi, "An enhancement of the bisection method average
/// performance preserving minmax optimality", ACM TOMS 47(1), 2020): regula falsi, truncated
/// towards the bracket's middle and projected into the interval bisection's worst case
/// allows, so that it never takes more than one evaluation more than bisection would
/// (⌈log₂((b − a)/tolerance)⌉ + 1), and converges superlinearly where f is smooth. The
/// truncation is held to at least a quarter of ε = tolerance/2 (the paper's κ₁·(b − a)^κ₂
/// falls below the positions' rounding as the bracket closes).
pub(crate) fn root<E>(
    f: impl FnMut(f64) -> Result<f64, E>,
    low: (f64, f64),
    high: (f64, f64),
    tolerance: f64,
) -> Result<f64, E> {
    let ((a, fa), (b, fb)) = bracket(f, low, high, tolerance)?;
    Ok(if fa.abs() <= fb.abs() { a } else { b })
}

/// A point of a function, (x, f(x)).
pub(crate) type Point = (f64, f64);

/// [`root`]'s final bracket, (a, f(a)) and (b, f(b)) with a < b: no wider than `tolerance`
/// (or with f zero at an end), each end keeping the sign of f at the end it replaced (a zero
/// goes to the upper end), so that the caller can take the side it needs.
pub(crate) fn bracket<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    tolerance: f64,
) -> Result<(Point, Point), E> {
    debug_assert!(
        a < b && fa * fb <= 0.0,
        "not a bracket: f({a}) = {fa}, f({b}) = {fb}"
    );
    // ε = tolerance/2: the method ends with b − a ≤ 2ε
    let epsilon = 0.5 * tolerance;
    // κ₂ = 2 and n₀ = 1 as the paper suggests, κ₁ = 0.1/(b − a) rather than its 0.2/(b − a):
    // 13% fewer evaluations on smooth roots like the throttle's balance in brackets of
    // 0.5–10 kPa (measured on a model of it), 0.02 a fifth fewer there but twice as many as
    // 0.2 from brackets much wider than the root's tolerance
    let (k1, k2) = (0.1 / (b - a), 2.0);
    let most = ((b - a) / (2.0 * epsilon)).log2().ceil().max(0.0) + 1.0;
    let mut j = 0.0;
    // after `most` steps b − a ≤ 2ε but for the rounding of the ends' positions, which must
    // not cost an evaluation more
    while fa != 0.0 && fb != 0.0 && b - a > 2.0 * epsilon && j < most {
        let middle = 0.5 * (a + b);
        let radius = epsilon * (most - j).exp2() - 0.5 * (b - a);
        // the truncation at least ε/4: below it regula falsi's point lands on one side of the
        // root, to rounding, step after step, and the bracket stops shrinking
        let delta = (k1 * (b - a).powf(k2)).max(0.25 * epsilon);
        let falsi = (fb * a - fa * b) / (fb - fa);
        let sigma = (middle - falsi).signum();
        let truncated = if delta <= (middle - falsi).abs() {
            falsi + sigma * delta
        } else {
            middle
        };
        let x = if (truncated - middle).abs() <= radius {
            truncated
        } else {
            middle - sigma * radius
        };
        let fx = f(x)?;
        if fx == 0.0 || (fx > 0.0) == (fb > 0.0) {
            (b, fb) = (x, fx);
        } else {
            (a, fa) = (x, fx);
        }
        j += 1.0;
    }
    Ok(((a, fa), (b, fb)))
}

/// The minimum of `f` on [low, high] to within `tolerance`: the point returned, and f there,
/// lie within `tolerance` of the minimum of a unimodal f (golden section's guarantee), by
/// parabolic interpolation through the three best points where it stays inside the bracket
/// and shrinks it, golden section otherwise (R. P. Brent, *Algorithms for Minimization
/// without Derivatives*, 1973, Ch. 5, `fmin`). The ends are never evaluated.
pub(crate) fn minimum<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (mut low, mut high): (f64, f64),
    tolerance: f64,
) -> Result<(f64, f64), E> {
    // (3 − √5)/2, golden section's fraction
    let golden = 0.5 * (3.0 - 5f64.sqrt());
    let mut x = low + golden * (high - low);
    let mut fx = f(x)?;
    let (mut w, mut fw, mut v, mut fv) = (x, fx, x, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    // x within 2·tol of every point of the bracket [low, high] holding the minimum
    let tol = 0.5 * tolerance;
    loop {
        let middle = 0.5 * (low + high);
        if (x - middle).abs() <= 2.0 * tol - 0.5 * (high - low) {
            return Ok((x, fx));
        }
        let mut golden_step = true;
        if e.abs() > tol {
            // the parabola through x, w and v
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (low - x) && p < q * (high - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - low < 2.0 * tol || high - u < 2.0 * tol {
                    d = tol.copysign(middle - x);
                }
                golden_step = false;
            }
        }
        if golden_step {
            e = if x >= middle { low - x } else { high - x };
            d = golden * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else {
            x + tol.copysign(d)
        };
        let fu = f(u)?;
        if fu <= fx {
            if u >= x {
                low = x;
            } else {
                high = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                low = u;
            } else {
                high = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    /// Counts the evaluations of a function.
    fn counted(
        f: impl Fn(f64) -> f64,
    ) -> (
        impl FnMut(f64) -> Result<f64, Infallible>,
        std::rc::Rc<std::cell::Cell<usize>>,
    ) {
        let n = std::rc::Rc::new(std::cell::Cell::new(0));
        let m = n.clone();
        (
            move |x| {
                m.set(m.get() + 1);
                Ok(f(x))
            },
            n,
        )
    }

    #[test]
    fn the_root_is_within_the_tolerance_of_the_sign_change() {
        // smooth, kinked, a step (no zero, only a sign change) and a triple root (where the
        // secant crawls), each from a wide bracket
        let cases: [(&dyn Fn(f64) -> f64, f64); 4] = [
            (&|x| x * x - 2.0, 2f64.sqrt()),
            (
                &|x| (x - 0.3).max(0.0) * 5.0 + (x - 0.3).min(0.0) * 0.01,
                0.3,
            ),
            (&|x| if x < 0.7 { -1.0 } else { 1.0 }, 0.7),
            (&|x| (x - 1.9).powi(3), 1.9),
        ];
        for (f, zero) in cases {
            for tolerance in [1e-3, 1e-6, 1e-9] {
                let (g, n) = counted(f);
                let x = root(g, (0.0, f(0.0)), (2.0, f(2.0)), tolerance).unwrap();
                // within the tolerance, up to the rounding of positions near 1
                assert!(
                    (x - zero).abs() <= tolerance + 4.0 * f64::EPSILON,
                    "{x} vs {zero} at {tolerance}"
                );
                // never more than one evaluation beyond bisection's count
                let bisections = (2.0 / tolerance).log2().ceil() as usize;
                assert!(n.get() <= bisections + 1, "{} evaluations", n.get());
            }
        }
        // a smooth root from a wide bracket: superlinear, far fewer than bisection's 31 to 1e-9
        // (measured 10)
        let (g, n) = counted(|x| x.exp() - 3.0);
        let x = root(g, (0.0, -2.0), (2.0, 2f64.exp() - 3.0), 1e-9).unwrap();
        assert!((x - 3f64.ln()).abs() <= 1e-9);
        assert!(n.get() <= 12, "{} evaluations", n.get());
        // a zero at an end is found at once
        let (g, n) = counted(|x| x - 2.0);
        assert_eq!(root(g, (0.0, -2.0), (2.0, 0.0), 1e-6).unwrap(), 2.0);
        assert_eq!(n.get(), 0);
    }

    #[test]
    fn the_minimum_is_within_the_tolerance() {
        let cases: [(&dyn Fn(f64) -> f64, f64); 4] = [
            (&|x| (x - 0.4).powi(2), 0.4),
            (&|x| (x - 1.3).abs(), 1.3),
            (&|x| (x - 0.5).powi(4) + 0.1 * (x - 0.5).powi(2), 0.5),
            // at the bracket's end: the search approaches it
            (&|x| -x, 2.0),
        ];
        for (f, at) in cases {
            for tolerance in [1e-2, 1e-4, 1e-6] {
                let (g, n) = counted(f);
                let (x, fx) = minimum(g, (0.0, 2.0), tolerance).unwrap();
                assert!((x - at).abs() <= tolerance, "{x} vs {at} at {tolerance}");
                assert_eq!(fx, f(x));
                // no more than golden section's count, plus a few steps of tol's size
                let golden = ((2.0 / tolerance).ln() / 1.618f64.ln()).ceil() as usize;
                assert!(
                    n.get() <= golden + 8,
                    "{} evaluations at {tolerance}",
                    n.get()
                );
            }
        }
        // a parabola: a handful
        let (g, n) = counted(|x| (x - 0.4).powi(2));
        minimum(g, (0.0, 2.0), 1e-6).unwrap();
        assert!(n.get() <= 8, "{} evaluations", n.get());
    }

    #[test]
    fn the_bracket_keeps_each_side_of_the_sign_change() {
        // rising and falling, smooth and a step: the lower end keeps f(low)'s sign, the upper
        // the other (or zero), and they close to the tolerance around the change
        let cases: [(&dyn Fn(f64) -> f64, f64); 4] = [
            (&|x| x * x - 2.0, 2f64.sqrt()),
            (&|x| 2.0 - x * x, 2f64.sqrt()),
            (&|x| if x < 0.7 { -1.0 } else { 1.0 }, 0.7),
            (&|x| if x < 0.7 { 1.0 } else { -1.0 }, 0.7),
        ];
        for (f, zero) in cases {
            let tolerance = 1e-6;
            let ((a, fa), (b, fb)) = bracket(
                |x| Ok::<_, Infallible>(f(x)),
                (0.0, f(0.0)),
                (2.0, f(2.0)),
                tolerance,
            )
            .unwrap();
            assert!(a < b && b - a <= tolerance + 4.0 * f64::EPSILON, "{a} {b}");
            assert!(a <= zero && zero <= b, "{a} {b} around {zero}");
            assert_eq!((fa, fb), (f(a), f(b)));
            assert!(
                fa.signum() == f(0.0).signum() && (fb == 0.0 || fb.signum() == f(2.0).signum())
            );
        }
    }

    #[test]
    fn an_error_stops_the_search() {
        let failing = |x: f64| if x > 1.0 { Err("past 1") } else { Ok(x - 1.5) };
        assert_eq!(root(failing, (0.0, -1.5), (2.0, 0.5), 1e-6), Err("past 1"));
        assert_eq!(minimum(failing, (0.0, 4.0), 1e-6), Err("past 1"));
    }
}
