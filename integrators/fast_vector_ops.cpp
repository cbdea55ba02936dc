#include "integrators/fast_vector_ops.hpp"

#include <algorithm>
#include <cmath>

namespace torsim::integrators {

namespace {

inline sunindextype len(N_Vector v) {
  return NV_LENGTH_S(v);
}
inline double* data(N_Vector v) {
  return NV_DATA_S(v);
}

// Semantics as nvector_serial.c (SUNDIALS 6.4): z = a·x + b·y etc.
void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double* xd = data(x);
  const double* yd = data(y);
  double* zd = data(z);
  const sunindextype n = len(x);
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void constant(double c, N_Vector z) {
  std::fill(data(z), data(z) + len(z), c);
}
void prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  for (sunindextype i = 0; i < n; ++i) data(z)[i] = data(x)[i] * data(y)[i];
}
void div(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  for (sunindextype i = 0; i < n; ++i) data(z)[i] = data(x)[i] / data(y)[i];
}
void scale(double c, N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}
void abs_value(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  for (sunindextype i = 0; i < n; ++i) data(z)[i] = std::abs(data(x)[i]);
}
void inv(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  for (sunindextype i = 0; i < n; ++i) data(z)[i] = 1.0 / data(x)[i];
}
void add_const(N_Vector x, double b, N_Vector z) {
  const sunindextype n = len(x);
  for (sunindextype i = 0; i < n; ++i) data(z)[i] = data(x)[i] + b;
}
double dot(N_Vector x, N_Vector y) {
  const sunindextype n = len(x);
  double s = 0;
  for (sunindextype i = 0; i < n; ++i) s += data(x)[i] * data(y)[i];
  return s;
}
double max_norm(N_Vector x) {
  const sunindextype n = len(x);
  double m = 0;
  for (sunindextype i = 0; i < n; ++i) m = std::max(m, std::abs(data(x)[i]));
  return m;
}
double wsqrsum(N_Vector x, N_Vector w) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  const double* wd = data(w);
  double s = 0;
  for (sunindextype i = 0; i < n; ++i) {
    const double p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}
double wsqrsum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const sunindextype n = len(x);
  double s = 0;
  for (sunindextype i = 0; i < n; ++i) {
    if (data(id)[i] > 0) {
      const double p = data(x)[i] * data(w)[i];
      s += p * p;
    }
  }
  return s;
}
double wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqrsum(x, w) / static_cast<double>(len(x)));
}
double wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(wsqrsum_mask(x, w, id) / static_cast<double>(len(x)));
}
double min_value(N_Vector x) {
  const sunindextype n = len(x);
  double m = data(x)[0];
  for (sunindextype i = 1; i < n; ++i) m = std::min(m, data(x)[i]);
  return m;
}
double wl2_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqrsum(x, w));
}
double l1_norm(N_Vector x) {
  const sunindextype n = len(x);
  double s = 0;
  for (sunindextype i = 0; i < n; ++i) s += std::abs(data(x)[i]);
  return s;
}
void compare(double c, N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  for (sunindextype i = 0; i < n; ++i) data(z)[i] = std::abs(data(x)[i]) >= c ? 1.0 : 0.0;
}
booleantype inv_test(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  booleantype ok = SUNTRUE;
  for (sunindextype i = 0; i < n; ++i) {
    if (data(x)[i] == 0.0) {
      ok = SUNFALSE;
    } else {
      data(z)[i] = 1.0 / data(x)[i];
    }
  }
  return ok;
}
/// z = Σ_k c_k x_k for up to kFused vectors none of which is z, in one pass over the elements:
/// each z_i = c_0 x_0,i + c_1 x_1,i + … summed in that order, as the loop by vectors below
/// (the same roundings: no contraction on the baseline target), with the partial sums in
/// registers instead of z. CVodeGetDky's (the sampling of every output) dominant cost.
constexpr int kFused = 6;
template <int Count>
void combine(const double* c, N_Vector* x, double* __restrict zd, sunindextype n) {
  const double* p[Count];
  for (int k = 0; k < Count; ++k) p[k] = data(x[k]);
  sunindextype i = 0;
  for (; i + 2 <= n; i += 2) {
    double s0 = c[0] * p[0][i], s1 = c[0] * p[0][i + 1];
    for (int k = 1; k < Count; ++k) {
      s0 += c[k] * p[k][i];
      s1 += c[k] * p[k][i + 1];
    }
    zd[i] = s0;
    zd[i + 1] = s1;
  }
  for (; i < n; ++i) {
    double s = c[0] * p[0][i];
    for (int k = 1; k < Count; ++k) s += c[k] * p[k][i];
    zd[i] = s;
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// NOLINTNEXTLINE(modernize-use-using): the typedef form keeps the reduced alignment (Clang).
typedef double Lanes4 __attribute__((vector_size(32), aligned(8), may_alias));

/// combine() four elements at a time (AVX2, which has no fused multiply-add: the same
/// products and sums per element, so the same bits).
template <int Count>
__attribute__((target("avx2"))) void combine_avx2(const double* c, N_Vector* x,
                                                  double* __restrict zd, sunindextype n) {
  const double* p[Count];
  for (int k = 0; k < Count; ++k) p[k] = data(x[k]);
  sunindextype i = 0;
  for (; i + 4 <= n; i += 4) {
    Lanes4 s = c[0] * *reinterpret_cast<const Lanes4*>(p[0] + i);
    for (int k = 1; k < Count; ++k) s += c[k] * *reinterpret_cast<const Lanes4*>(p[k] + i);
    *reinterpret_cast<Lanes4*>(zd + i) = s;
  }
  for (; i < n; ++i) {
    double s = c[0] * p[0][i];
    for (int k = 1; k < Count; ++k) s += c[k] * p[k][i];
    zd[i] = s;
  }
}

template <int Count>
void combine_best(const double* c, N_Vector* x, double* __restrict zd, sunindextype n) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) {
    combine_avx2<Count>(c, x, zd, n);
  } else {
    combine<Count>(c, x, zd, n);
  }
}
#else
template <int Count>
void combine_best(const double* c, N_Vector* x, double* __restrict zd, sunindextype n) {
  combine<Count>(c, x, zd, n);
}
#endif

int linear_combination(int nv, double* c, N_Vector* x, N_Vector z) {
  const sunindextype n = len(z);
  double* zd = data(z);
  bool aliased = false;
  for (int k = 0; k < nv; ++k) aliased = aliased || x[k] == z;
  if (!aliased && nv >= 1 && nv <= kFused) {
    switch (nv) {
      case 1:
        combine_best<1>(c, x, zd, n);
        break;
      case 2:
        combine_best<2>(c, x, zd, n);
        break;
      case 3:
        combine_best<3>(c, x, zd, n);
        break;
      case 4:
        combine_best<4>(c, x, zd, n);
        break;
      case 5:
        combine_best<5>(c, x, zd, n);
        break;
      default:
        combine_best<6>(c, x, zd, n);
        break;
    }
    return 0;
  }
  // z may alias x[0] (nvector_serial.c handles the same cases).
  if (x[0] == z) {
    if (c[0] != 1.0) {
      for (sunindextype i = 0; i < n; ++i) zd[i] *= c[0];
    }
  } else {
    const double* x0 = data(x[0]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
  }
  for (int k = 1; k < nv; ++k) {
    const double* xk = data(x[k]);
    const double ck = c[k];
    for (sunindextype i = 0; i < n; ++i) zd[i] += ck * xk[i];
  }
  return 0;
}
int scale_add_multi(int nv, double* a, N_Vector x, N_Vector* y, N_Vector* z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  for (int k = 0; k < nv; ++k) {
    const double* yd = data(y[k]);
    double* zd = data(z[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}
int dot_prod_multi(int nv, N_Vector x, N_Vector* y, double* d) {
  for (int k = 0; k < nv; ++k) d[k] = dot(x, y[k]);
  return 0;
}
int linear_sum_array(int nv, double a, N_Vector* x, double b, N_Vector* y, N_Vector* z) {
  for (int k = 0; k < nv; ++k) linear_sum(a, x[k], b, y[k], z[k]);
  return 0;
}
int scale_array(int nv, double* c, N_Vector* x, N_Vector* z) {
  for (int k = 0; k < nv; ++k) scale(c[k], x[k], z[k]);
  return 0;
}
int const_array(int nv, double c, N_Vector* z) {
  for (int k = 0; k < nv; ++k) constant(c, z[k]);
  return 0;
}
int wrms_norm_array(int nv, N_Vector* x, N_Vector* w, double* norms) {
  for (int k = 0; k < nv; ++k) norms[k] = wrms_norm(x[k], w[k]);
  return 0;
}
int scale_add_multi_array(int nvec, int nsum, double* a, N_Vector* x, N_Vector** y, N_Vector** z) {
  const sunindextype n = len(x[0]);
  for (int j = 0; j < nsum; ++j) {
    for (int k = 0; k < nvec; ++k) {
      const double* xd = data(x[k]);
      const double* yd = data(y[j][k]);
      double* zd = data(z[j][k]);
      for (sunindextype i = 0; i < n; ++i) zd[i] = a[j] * xd[i] + yd[i];
    }
  }
  return 0;
}
}  // namespace

void install_fast_vector_ops(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = &linear_sum;
  o->nvconst = &constant;
  o->nvprod = &prod;
  o->nvdiv = &div;
  o->nvscale = &scale;
  o->nvabs = &abs_value;
  o->nvinv = &inv;
  o->nvaddconst = &add_const;
  o->nvdotprod = &dot;
  o->nvmaxnorm = &max_norm;
  o->nvwrmsnorm = &wrms_norm;
  o->nvwrmsnormmask = &wrms_norm_mask;
  o->nvmin = &min_value;
  o->nvwl2norm = &wl2_norm;
  o->nvl1norm = &l1_norm;
  o->nvcompare = &compare;
  o->nvinvtest = &inv_test;
  o->nvlinearcombination = &linear_combination;
  o->nvscaleaddmulti = &scale_add_multi;
  o->nvdotprodmulti = &dot_prod_multi;
  o->nvlinearsumvectorarray = &linear_sum_array;
  o->nvscalevectorarray = &scale_array;
  o->nvconstvectorarray = &const_array;
  o->nvwrmsnormvectorarray = &wrms_norm_array;
  o->nvscaleaddmultivectorarray = &scale_add_multi_array;
  o->nvdotprodlocal = &dot;
  o->nvmaxnormlocal = &max_norm;
  o->nvminlocal = &min_value;
  o->nvl1normlocal = &l1_norm;
  o->nvinvtestlocal = &inv_test;
  o->nvwsqrsumlocal = &wsqrsum;
  o->nvwsqrsummasklocal = &wsqrsum_mask;
}

}  // namespace torsim::integrators
