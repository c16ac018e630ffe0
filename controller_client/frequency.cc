#include "controller_client/frequency.h"

#include <cmath>
#include <stdexcept>

namespace hilnet::design {

std::complex<double> freqresp(const TransferFunction& tf, double w) {
  const std::complex<double> s(0.0, w);
  return evaluate(tf, tf.Ts > 0 ? std::exp(s * tf.Ts) : s);
}

namespace {

// Bisection of f's sign change between a and b on a log scale.
template <typename F>
double bisect(const F& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200 && b / a > 1.0 + 1e-15; ++i) {
    const double m = std::sqrt(a * b);
    const double fm = f(m);
    if ((fm > 0) == (fa > 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return std::sqrt(a * b);
}

}  // namespace

Margins margins(const std::function<std::complex<double>(double)>& L, double w_min, double w_max) {
  if (!(w_min > 0) || !(w_max > w_min)) throw std::invalid_argument("margins: need 0 < w_min < w_max");
  Margins m;
  const int n = 20000;
  auto mag = [&](double w) { return std::abs(L(w)) - 1.0; };
  // The phase crosses -180 deg where Im L changes sign with Re L < 0.
  auto im = [&](double w) { return L(w).imag(); };
  double w_prev = w_min;
  for (int i = 1; i <= n; ++i) {
    const double w = w_min * std::pow(w_max / w_min, static_cast<double>(i) / n);
    if ((mag(w_prev) > 0) != (mag(w) > 0)) {
      const double wc = bisect(mag, w_prev, w);
      double pm = 180.0 + std::arg(L(wc)) * 180.0 / M_PI;
      if (pm > 180.0) pm -= 360.0;
      if (!m.phase_margin_deg || pm < *m.phase_margin_deg) {
        m.phase_margin_deg = pm;
        m.gain_crossover_rad_s = wc;
        m.delay_margin_s = pm * M_PI / 180.0 / wc;
      }
    }
    if ((im(w_prev) > 0) != (im(w) > 0)) {
      const double wp = bisect(im, w_prev, w);
      const std::complex<double> l = L(wp);
      if (l.real() < 0) {
        const double gm = -20.0 * std::log10(std::abs(l));
        if (!m.gain_margin_db || gm < *m.gain_margin_db) {
          m.gain_margin_db = gm;
          m.phase_crossover_rad_s = wp;
        }
      }
    }
    w_prev = w;
  }
  return m;
}

Margins margins(const TransferFunction& loop) {
  const double w_max = loop.Ts > 0 ? M_PI / loop.Ts * (1 - 1e-9) : 1e7;
  return margins([&](double w) { return freqresp(loop, w); }, 1e-3, w_max);
}

}  // namespace hilnet::design
