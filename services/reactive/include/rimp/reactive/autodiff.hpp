// Forward-mode automatic differentiation in two variables (reactive.md §2: "forward-mode AD is
// the recommended way to get Dh and D²h"). Dual<double> carries a value and its gradient;
// Dual<Dual<double>> carries value, gradient and Hessian. Only the operations the
// diffeomorphism needs are provided.
#pragma once

#include <cmath>

namespace rimp::reactive::ad {

template <class T>
struct Dual {
  T v{};     ///< value
  T d[2]{};  ///< partial derivatives with respect to x and y

  Dual() = default;
  Dual(double c) : v(c) {}  // NOLINT: constants promote implicitly
  Dual(const T& value, const T& dx, const T& dy) : v(value), d{dx, dy} {}
};

inline double value(double a) { return a; }
template <class T>
double value(const Dual<T>& a) { return value(a.v); }

// ---- arithmetic ----
template <class T> Dual<T> operator+(const Dual<T>& a, const Dual<T>& b) { return {a.v + b.v, a.d[0] + b.d[0], a.d[1] + b.d[1]}; }
template <class T> Dual<T> operator-(const Dual<T>& a, const Dual<T>& b) { return {a.v - b.v, a.d[0] - b.d[0], a.d[1] - b.d[1]}; }
template <class T> Dual<T> operator-(const Dual<T>& a) { return {-a.v, -a.d[0], -a.d[1]}; }
template <class T> Dual<T> operator*(const Dual<T>& a, const Dual<T>& b) {
  return {a.v * b.v, a.d[0] * b.v + a.v * b.d[0], a.d[1] * b.v + a.v * b.d[1]};
}
template <class T> Dual<T> operator/(const Dual<T>& a, const Dual<T>& b) {
  const T q = a.v / b.v;
  return {q, (a.d[0] - q * b.d[0]) / b.v, (a.d[1] - q * b.d[1]) / b.v};
}
template <class T> Dual<T> operator+(const Dual<T>& a, double b) { return {a.v + b, a.d[0], a.d[1]}; }
template <class T> Dual<T> operator+(double b, const Dual<T>& a) { return a + b; }
template <class T> Dual<T> operator-(const Dual<T>& a, double b) { return {a.v - b, a.d[0], a.d[1]}; }
template <class T> Dual<T> operator-(double b, const Dual<T>& a) { return {b - a.v, -a.d[0], -a.d[1]}; }
template <class T> Dual<T> operator*(const Dual<T>& a, double b) { return {a.v * b, a.d[0] * b, a.d[1] * b}; }
template <class T> Dual<T> operator*(double b, const Dual<T>& a) { return a * b; }
template <class T> Dual<T> operator/(const Dual<T>& a, double b) { return a * (1.0 / b); }
template <class T> Dual<T> operator/(double b, const Dual<T>& a) { return Dual<T>(b) / a; }

// ---- elementary functions (chain rule applied at every nesting level) ----
inline double pown(double a, int n) {
  double r = 1.0, base = a;
  for (int k = n; k > 0; k >>= 1) {
    if (k & 1) r *= base;
    base *= base;
  }
  return r;
}
/// a^n for an integer n >= 1.
template <class T> Dual<T> pown(const Dual<T>& a, int n) {
  const T dv = n * pown(a.v, n - 1);
  return {pown(a.v, n), dv * a.d[0], dv * a.d[1]};
}
inline double powr(double a, double q) { return std::pow(a, q); }
/// a^q for a real q; the base must be positive.
template <class T> Dual<T> powr(const Dual<T>& a, double q) {
  const T dv = q * powr(a.v, q - 1.0);
  return {powr(a.v, q), dv * a.d[0], dv * a.d[1]};
}
using std::exp;
template <class T> Dual<T> exp(const Dual<T>& a) {
  const T e = exp(a.v);
  return {e, e * a.d[0], e * a.d[1]};
}
using std::sqrt;
template <class T> Dual<T> sqrt(const Dual<T>& a) {
  const T s = sqrt(a.v);
  const T k = 0.5 / s;
  return {s, k * a.d[0], k * a.d[1]};
}
inline double absolute(double a) { return std::abs(a); }
template <class T> Dual<T> absolute(const Dual<T>& a) { return value(a) < 0.0 ? -a : a; }

}  // namespace rimp::reactive::ad
