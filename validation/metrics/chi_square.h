#pragma once
// Chi-square distribution helpers for consistency checks (NEES bands): the CDF through the
// regularised lower incomplete gamma function P(k/2, x/2), and its inverse (the quantile) by a
// safeguarded Newton iteration. Accurate to ~1e-10 relative for dof in [1, 1e5].

namespace omnilivo {

/// P(a, x), the regularised lower incomplete gamma function (a > 0, x >= 0); NaN otherwise.
double regularizedGammaP(double a, double x);

/// CDF of the chi-square distribution with `dof` degrees of freedom at x (0 for x <= 0).
double chiSquareCdf(double x, double dof);

/// The x with chiSquareCdf(x, dof) = p, for p in (0, 1) and dof > 0; NaN otherwise.
double chiSquareQuantile(double p, double dof);

}  // namespace omnilivo
