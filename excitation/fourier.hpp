#pragma once
/// \file
/// Harmonic analysis of one period of a sampled signal (docs/references.md §4.5).
///
/// Convention used everywhere in torsim::excitation: a signal f over one period P, sampled at
/// N equally spaced points t_j = j·P/N (endpoint excluded), has the coefficients
///
///   c_k = (2/N) Σ_j f_j e^{−i 2π k j/N}                         (docs/references.md §4.5, step 3)
///
/// so that f(t) = c_0/2 + Σ_{k≥1} Re(c_k e^{i 2π k t/P}): the mean is c_0/2 and |c_k| is the
/// amplitude of harmonic k, arg c_k its phase (cosine phase).

#include <complex>
#include <span>
#include <vector>

namespace torsim::excitation {

/// Samples per working cycle used for every harmonic analysis (a power of two ≥ 2·720, i.e.
/// finer than ½° of crank angle for a four-stroke cycle).
/// Why 4096: a four-stroke cycle is sampled every 0.18°, so even a digitised pressure trace with
/// points 1–2° apart near the peak is sampled ≥ 5 times per segment, and the highest order of
/// interest (24, harmonic k = 48) is far below the Nyquist harmonic N/2 = 2048. The trace and
/// torque curves are continuous and piecewise smooth, so their coefficients fall off like 1/k²
/// and the aliased contribution to k ≤ 48 from k ≈ N ± 48 is below (48/4000)² ≈ 1.5e-4 of the
/// low harmonics. One radix-2 FFT of 4096 points costs well under a millisecond.
inline constexpr int kSamplesPerCycle = 4096;

/// In-place radix-2 decimation-in-time FFT, X_k = Σ_j x_j e^{−i 2π k j/N}.
/// \param data size N, a power of two (programmer error otherwise).
void fft(std::vector<std::complex<double>>& data);

/// Coefficients c_0 … c_{N/2−1} of the convention above.
/// \param samples one period, N values, N a power of two ≥ 2.
std::vector<std::complex<double>> compute_fourier_coefficients(std::span<const double> samples);

}  // namespace torsim::excitation
