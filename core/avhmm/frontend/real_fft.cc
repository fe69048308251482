#include "avhmm/frontend/real_fft.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace avhmm {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

}  // namespace

RealFft::RealFft(int n) : n_(n) {
  const int m = n / 2;
  for (int b = 0; b < 2; ++b) {
    re_[b].assign(m, 0.0);
    im_[b].assign(m, 0.0);
  }
  // Radix-4 passes while the sub-transform length is a multiple of 4, then one radix-2 pass
  // when log2(m) is odd.
  for (int len = m, stride = 1; len > 1; stride *= (len % 4 == 0 ? 4 : 2), len /= (len % 4 == 0 ? 4 : 2)) {
    Stage st;
    st.len = len;
    st.stride = stride;
    if (len % 4 == 0) {
      const int quarter = len / 4;
      for (auto* v : {&st.w1r, &st.w1i, &st.w2r, &st.w2i, &st.w3r, &st.w3i}) v->resize(quarter);
      for (int p = 0; p < quarter; ++p) {
        const double a = kTwoPi * p / len;
        st.w1r[p] = std::cos(a), st.w1i[p] = -std::sin(a);
        st.w2r[p] = std::cos(2 * a), st.w2i[p] = -std::sin(2 * a);
        st.w3r[p] = std::cos(3 * a), st.w3i[p] = -std::sin(3 * a);
      }
    }
    stages_.push_back(std::move(st));
  }
  split_c_.resize(m + 1);
  split_s_.resize(m + 1);
  for (int k = 0; k <= m; ++k) {
    split_c_[k] = std::cos(kTwoPi * k / n);
    split_s_[k] = std::sin(kTwoPi * k / n);
  }
}

void RealFft::magnitudes(const double* in, double* out, int num_bins) {
  const int m = n_ / 2;
  if (num_bins < 0 || num_bins > m + 1) num_bins = m + 1;
  double* xr = re_[0].data();
  double* xi = im_[0].data();
  double* yr = re_[1].data();
  double* yi = im_[1].data();
  for (int j = 0; j < m; ++j) {
    xr[j] = in[2 * j];
    xi[j] = in[2 * j + 1];
  }
  // Stockham pass over sub-transforms of length len at stride s: element (p, q) of input
  // block p + k·len/4 (k = 0..3) goes to output 4p + k, for p < len/4 and q < s.
  for (const Stage& st : stages_) {
    const int s = st.stride;
    if (st.len == 2) {  // the last pass when log2(m) is odd: twiddles all 1
      for (int q = 0; q < s; ++q) {
        const double ar = xr[q], ai = xi[q], br = xr[q + s], bi = xi[q + s];
        yr[q] = ar + br, yi[q] = ai + bi;
        yr[q + s] = ar - br, yi[q + s] = ai - bi;
      }
    } else {
      const int quarter = st.len / 4;
      for (int p = 0; p < quarter; ++p) {
        const double w1r = st.w1r[p], w1i = st.w1i[p], w2r = st.w2r[p], w2i = st.w2i[p];
        const double w3r = st.w3r[p], w3i = st.w3i[p];
        const double* ar = xr + s * p;
        const double* ai = xi + s * p;
        const double* br = ar + s * quarter;
        const double* bi = ai + s * quarter;
        const double* cr = br + s * quarter;
        const double* ci = bi + s * quarter;
        const double* dr = cr + s * quarter;
        const double* di = ci + s * quarter;
        double* o0r = yr + s * 4 * p;
        double* o0i = yi + s * 4 * p;
        for (int q = 0; q < s; ++q) {
          const double apcr = ar[q] + cr[q], apci = ai[q] + ci[q];
          const double amcr = ar[q] - cr[q], amci = ai[q] - ci[q];
          const double bpdr = br[q] + dr[q], bpdi = bi[q] + di[q];
          const double bmdr = br[q] - dr[q], bmdi = bi[q] - di[q];
          // (a − c) ∓ i(b − d): i·(b − d) = (−bmdi, bmdr)
          const double u1r = amcr + bmdi, u1i = amci - bmdr;
          const double u2r = apcr - bpdr, u2i = apci - bpdi;
          const double u3r = amcr - bmdi, u3i = amci + bmdr;
          o0r[q] = apcr + bpdr, o0i[q] = apci + bpdi;
          o0r[q + s] = u1r * w1r - u1i * w1i, o0i[q + s] = u1r * w1i + u1i * w1r;
          o0r[q + 2 * s] = u2r * w2r - u2i * w2i, o0i[q + 2 * s] = u2r * w2i + u2i * w2r;
          o0r[q + 3 * s] = u3r * w3r - u3i * w3i, o0i[q + 3 * s] = u3r * w3i + u3i * w3r;
        }
      }
    }
    std::swap(xr, yr);
    std::swap(xi, yi);
  }
  // x now holds Z = FFT_m(z); split it into X (see the header).
  out[0] = std::fabs(xr[0] + xi[0]);
  const int last = std::min(num_bins, m);  // bins 1 … last − 1 from the general formula
  for (int k = 1; k < last; ++k) {
    const int j = m - k;
    const double ar = xr[k], ai = xi[k], br = xr[j], bi = -xi[j];
    const double er = 0.5 * (ar + br), ei = 0.5 * (ai + bi);
    const double odr = 0.5 * (ai - bi), odi = -0.5 * (ar - br);  // −(i/2)(A − B)
    const double c = split_c_[k], s = split_s_[k];
    const double re = er + c * odr + s * odi, im = ei + c * odi - s * odr;
    out[k] = std::sqrt(re * re + im * im);
  }
  if (num_bins == m + 1) out[m] = std::fabs(xr[0] - xi[0]);
}

}  // namespace avhmm
