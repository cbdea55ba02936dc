#include "excitation/fourier.hpp"

#include <cmath>
#include <numbers>
#include <utility>

#include "models/errors.hpp"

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
  // rounding error at O(ε log N).
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = -2.0 * std::numbers::pi / static_cast<double>(len);
    for (std::size_t k = 0; k < len / 2; ++k) {
      const std::complex<double> w = std::polar(1.0, angle * static_cast<double>(k));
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
  const double scale = 2.0 / static_cast<double>(n);  // standards §4.5: A_k = (2/N) Σ ...
  for (auto& c : data) c *= scale;
  return data;
}

}  // namespace torsim::excitation
