//! Plate geometry, spanwise shape functions (docs/model.md §2, Eqs. 7–8) and the
//! spanwise stations where the model is evaluated.

/// Quadratic spanwise shape: η(x0) = η1 N1(x0/R) + η2 N2(x0/R), zero at the
/// root, with N1(½) = 1, N1(1) = 0, N2(½) = 0, N2(1) = 1 (equivalent to the
/// a1, a2 form of docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// N1, N2 at the station.
    pub n: [f64; 2],
    /// dN/dx0.
    pub dn: [f64; 2],
    /// d²N/dx0².
    pub ddn: [f64; 2],
}

impl Shape {
    pub fn at(x0: f64, span: f64) -> Shape {
        let xi = x0 / span;
        Shape {
            n: [4.0 * xi - 4.0 * xi * xi, -xi + 2.0 * xi * xi],
            dn: [(4.0 - 8.0 * xi) / span, (-1.0 + 4.0 * xi) / span],
            ddn: [-8.0 / (span * span), 4.0 / (span * span)],
        }
    }
}

/// A spanwise station: material position x0, integration weight (m), shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Station {
    pub x0: f64,
    pub weight: f64,
    pub shape: Shape,
}

/// N blade-element strips of equal width, evaluated at their midpoints (§4).
pub fn strips(span: f64, n: usize) -> Vec<Station> {
    let dx = span / n as f64;
    (0..n)
        .map(|k| {
            let x0 = (k as f64 + 0.5) * dx;
            Station {
                x0,
                weight: dx,
                shape: Shape::at(x0, span),
            }
        })
        .collect()
}

/// Gauss–Legendre stations on [0, span] for the plate integrals of §3.
pub fn gauss(span: f64, n: usize) -> Vec<Station> {
    gauss_legendre(n)
        .into_iter()
        .map(|(t, w)| {
            let x0 = 0.5 * span * (t + 1.0);
            Station {
                x0,
                weight: 0.5 * span * w,
                shape: Shape::at(x0, span),
            }
        })
        .collect()
}

/// Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1]
/// (Newton iteration on the Legendre polynomial, Golub–Welsch accuracy).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (x * pn - pn1) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out.reverse();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gauss–Legendre with n points integrates x^(2n−1) exactly.
    #[test]
    fn gauss_rule_is_exact_for_degree_2n_minus_1() {
        for n in [2, 5, 8] {
            let deg = 2 * n - 2; // even power, nonzero integral
            let s: f64 = gauss_legendre(n)
                .iter()
                .map(|(x, w)| w * x.powi(deg as i32))
                .sum();
            assert!((s - 2.0 / (deg as f64 + 1.0)).abs() < 1e-13, "n={n}: {s}");
        }
    }

    #[test]
    fn shapes_hit_their_nodes() {
        let s = Shape::at(0.025, 0.05);
        assert!((s.n[0] - 1.0).abs() < 1e-15 && s.n[1].abs() < 1e-15);
        let s = Shape::at(0.05, 0.05);
        assert!(s.n[0].abs() < 1e-15 && (s.n[1] - 1.0).abs() < 1e-15);
    }
}
