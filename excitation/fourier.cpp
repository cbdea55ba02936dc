#include "excitation/fourier.hpp"

#include <cmath>
#include <numbers>
#include <utility>

#include "models/core/errors.hpp"

namespace torsim::excitation {

void fft(std::vector<std::complex<double>>& data) {
  const std::size_t n = data.size();
  TORSIM_ASSERT(n >= 1 && (n & (n - 1)) == 0);
  // Bit-reversal permutation.
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(data[i], data[j]);
  }
  // Butterflies (Cooley–Tukey); twiddles computed directly, not by recurrence, to keep the
  // rounding error at O(ε log N). One table w_m = e^{−i 2π m/N}, m < N/2, for every stage:
  // stage len needs e^{−i 2π k/len} = w_{k·N/len}, and the angle (−2π/len)·k is the same double
  // as (−2π/N)·(k·N/len) (the two differ by powers of two only, which round alike), so the table
  // gives bit for bit the twiddles of a direct computation per stage, with N/2 instead of N − 1
  // evaluations of sin and cos.
  std::vector<std::complex<double>> twiddle(n / 2);
  const double base = -2.0 * std::numbers::pi / static_cast<double>(n);
  for (std::size_t m = 0; m < n / 2; ++m)
    twiddle[m] = std::polar(1.0, base * static_cast<double>(m));
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t stride = n / len;
    for (std::size_t k = 0; k < len / 2; ++k) {
      const std::complex<double> w = twiddle[k * stride];
      for (std::size_t i = k; i < n; i += len) {
        const std::complex<double> u = data[i];
        const std::complex<double> v = data[i + len / 2] * w;
        data[i] = u + v;
        data[i + len / 2] = u - v;
      }
    }
  }
}

std::vector<std::complex<double>> compute_fourier_coefficients(std::span<const double> samples) {
  std::vector<std::complex<double>> data(samples.begin(), samples.end());
  fft(data);
  const std::size_t n = data.size();
  data.resize(n / 2);
  const double scale = 2.0 / static_cast<double>(n);  // docs/references.md §4.5: A_k = (2/N) Σ ...
  for (auto& c : data) c *= scale;
  return data;
}

}  // namespace torsim::excitation
