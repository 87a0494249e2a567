#include "validation/metrics/chi_square.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omnilivo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEps = 1e-15;
constexpr int kMaxTerms = 100000;

/// Series for P(a, x), good for x < a + 1 (Numerical Recipes 6.2.5).
double gammaPSeries(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kMaxTerms; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * kEps) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

/// Continued fraction for Q(a, x) = 1 - P(a, x), good for x >= a + 1 (modified Lentz).
double gammaQContinuedFraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < kMaxTerms; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double regularizedGammaP(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0) || !std::isfinite(a)) return kNaN;
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  return x < a + 1.0 ? gammaPSeries(a, x) : 1.0 - gammaQContinuedFraction(a, x);
}

double chiSquareCdf(double x, double dof) {
  if (!(dof > 0.0)) return kNaN;
  if (std::isnan(x)) return kNaN;
  if (x <= 0.0) return 0.0;
  return regularizedGammaP(0.5 * dof, 0.5 * x);
}

double chiSquareQuantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0) || !std::isfinite(dof)) return kNaN;
  // Start from the Wilson-Hilferty approximation, then Newton on the CDF inside a bracket.
  // The normal quantile z it needs: Newton on Phi(z) = p from 0 (steps clamped to 1).
  double z = 0.0;
  {
    for (int i = 0; i < 60; ++i) {
      const double f = 0.5 * std::erfc(-z / std::sqrt(2.0)) - p;
      const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI);
      if (pdf < 1e-300) break;
      const double step = f / pdf;
      z -= std::clamp(step, -1.0, 1.0);
      if (std::abs(step) < 1e-14) break;
    }
  }
  const double h = 2.0 / (9.0 * dof);
  double x = dof * std::pow(std::max(1.0 - h + z * std::sqrt(h), 1e-3), 3.0);
  double lo = 0.0, hi = std::max(2.0 * x, dof + 20.0 * std::sqrt(2.0 * dof) + 50.0);
  while (chiSquareCdf(hi, dof) < p) hi *= 2.0;
  const double k = 0.5 * dof;
  for (int i = 0; i < 200; ++i) {
    const double f = chiSquareCdf(x, dof) - p;
    if (f > 0.0)
      hi = x;
    else
      lo = x;
    // Density of chi2(dof) at x.
    const double log_pdf = (k - 1.0) * std::log(x) - 0.5 * x - k * std::log(2.0) - std::lgamma(k);
    const double pdf = std::exp(log_pdf);
    double next = pdf > 0.0 ? x - f / pdf : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // safeguard: bisection
    if (std::abs(next - x) <= 1e-13 * std::max(1.0, x)) return next;
    x = next;
  }
  return x;
}

}  // namespace omnilivo
