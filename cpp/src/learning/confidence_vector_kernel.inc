// The kernel of confidence_vector.cpp, included there once per instruction set, inside a
// namespace of its own, after RAPIDADAPT_KERNEL_AVX2 (0 or 1) and RAPIDADAPT_KERNEL_LANES (the
// doubles in a native vector: 2 for SSE2 or NEON, 4 for AVX2) are defined. Everything here is
// inlined into change(), so that each copy is compiled for its own instruction set.

constexpr int kLanes = RAPIDADAPT_KERNEL_LANES;
typedef double V __attribute__((vector_size(8 * kLanes)));
typedef decltype(V{} < V{}) VI;  // the lane masks comparisons give: 64-bit integers, -1 or 0
typedef unsigned long long VU __attribute__((vector_size(8 * kLanes)));

RAPIDADAPT_INLINE V splat(double x) {
  V v;
  for (int i = 0; i < kLanes; ++i) v[i] = x;
  return v;
}
RAPIDADAPT_INLINE V select(const VI& mask, const V& yes, const V& no) { return (V)((mask & (VI)yes) | (~mask & (VI)no)); }
RAPIDADAPT_INLINE bool any(const VI& mask) {
  long long bits = 0;
  for (int i = 0; i < kLanes; ++i) bits |= mask[i];
  return bits != 0;
}
// The biased exponent field of positive normal doubles (a logical shift: AVX2 has no 64-bit
// arithmetic one).
RAPIDADAPT_INLINE VI exponent_field(const V& x) { return (VI)((VU)x >> 52); }
// Small integers (|n| < 2^40) to double, exactly.
RAPIDADAPT_INLINE V to_double(const VI& n) {
  const VI biased = n + (1LL << 40);
  return ((V)(biased | 0x4330000000000000LL) - splat(0x1p52)) - splat(0x1p40);
}
// 2^n for -1022 <= n <= 1023.
RAPIDADAPT_INLINE V power_of_two(const VI& n) { return (V)((n + 1023) << 52); }

RAPIDADAPT_INLINE V sqrt_of(const V& x) {
#if RAPIDADAPT_KERNEL_AVX2
  return (V)_mm256_sqrt_pd((__m256d)x);
#elif defined(__SSE2__) && RAPIDADAPT_KERNEL_LANES == 2
  return (V)_mm_sqrt_pd((__m128d)x);
#else
  V r;
  for (int i = 0; i < kLanes; ++i) r[i] = std::sqrt(x[i]);
  return r;
#endif
}

// The coefficient tables as splats, so that a coefficient is one aligned load (or a memory operand).
template <int N>
struct Coefficients {
  V c[N];
  constexpr explicit Coefficients(const double (&d)[N]) : c{} {
    for (int i = 0; i < N; ++i) {
      if constexpr (kLanes == 2) {
        c[i] = V{d[i], d[i]};
      } else {
        c[i] = V{d[i], d[i], d[i], d[i]};
      }
    }
  }
};
constexpr Coefficients<13> kAtanhV(kAtanh);  // constexpr: ready before any static initializer runs
constexpr Coefficients<11> kExpQV(kExpQ);
constexpr Coefficients<8> kStirlingV(kStirling);

// sum_i c[i] x^i by Estrin's scheme (pairs c[2i] + c[2i+1] x, then pairs of pairs with x^2, x^4,
// x^8): a dependency chain of about log2(N) multiply-adds instead of N.
template <int N, int I = 0, int Step = 1>
struct Estrin {
  // sum over the coefficients I, I + Step, ... (< N) of c[i] x^((i - I)/Step)
  static RAPIDADAPT_INLINE V eval(const Coefficients<N>& k, const V& x) {
    if constexpr (I + Step >= N) {
      return k.c[I];
    } else {
      const V x2 = x * x;
      return Estrin<N, I, 2 * Step>::eval(k, x2) + Estrin<N, I + Step, 2 * Step>::eval(k, x2) * x;
    }
  }
};
template <int N>
RAPIDADAPT_INLINE V polynomial(const V& x, const Coefficients<N>& k) {
  return Estrin<N>::eval(k, x);
}

// log y for positive normal y: y = 2^e f, f in [sqrt(1/2), sqrt(2)), log f = 2 atanh(s).
RAPIDADAPT_INLINE V log_of(const V& y) {
  const VI bits = (VI)y;
  VI e = exponent_field(y) - 1023;
  V f = (V)((bits & 0x000fffffffffffffLL) | 0x3ff0000000000000LL);  // in [1, 2)
  const VI high = f > splat(1.4142135623730951);
  f = select(high, f * splat(0.5), f);
  e = e - high;  // high is -1 where true
  const V s = (f - splat(1.0)) / (f + splat(1.0));
  const V w = s * s;
  const V ed = to_double(e);
  return ed * splat(kLn2Hi) + (ed * splat(kLn2Lo) + (splat(2.0) * s + splat(2.0) * s * w * polynomial(w, kAtanhV)));
}

// e^x for x <= 0 (results below 2^-1022 are subnormal or zero, as with std::exp).
RAPIDADAPT_INLINE V exp_of(const V& x_in) {
  const V x = select(x_in < splat(-1400.0), splat(-1400.0), x_in);
  const V t = x * splat(kInvLn2) + splat(kRound);
  const V n = t - splat(kRound);
  const V r = (x - n * splat(kLn2Hi)) - n * splat(kLn2Lo);
  const V p = splat(1.0) + (r + r * r * polynomial(r, kExpQV));
  const VI ni = (VI)t - (VI)splat(kRound);
  // Two factors, so that each is a normal power of two down to 2^-2044; floor(n / 2) by a logical
  // shift of n + 2048 >= 0 (SSE2 and AVX2 have no 64-bit arithmetic shift).
  const VI half = (VI)((VU)(ni + 2048) >> 1) - 1024;
  return (p * power_of_two(half)) * power_of_two(ni - half);
}

// Loader's deviance bd0(k, mu) = k log(k/mu) + mu - k >= 0, given diff = k - mu to working
// precision. Only diff waits for the double-double b - c u; the lane's branch and the reciprocal
// come from k and mu alone, so diff meets only multiplies.
RAPIDADAPT_INLINE V deviance(const V& k, const V& mu, const V& diff) {
  const VI near = (splat(3.0) * k >= mu) & (k <= splat(3.0) * mu);  // |v| <= 1/2, up to rounding
  const VI e = (exponent_field(k) - exponent_field(mu)) & ~near;   // 0 on the near lanes
  const V scaled = k * power_of_two(-e);                           // within a factor 2 of mu: exact
  const V inverse = splat(1.0) / (scaled + mu);
  const V s = select(near, diff, scaled - mu) * inverse;
  const V w = s * s;
  const V tail = splat(2.0) * s * w * polynomial(w, kAtanhV);  // 2 atanh(s) - 2 s
  const V near_value = diff * s + k * tail;
  const V ed = to_double(e);
  const V far_value = (k * (ed * splat(kLn2Hi)) + k * (ed * splat(kLn2Lo) + (splat(2.0) * s + tail))) - diff;
  return select(near, near_value, far_value);
}

// delta(z) for z in [2^-20, 2^50].
RAPIDADAPT_INLINE V stirling_remainder(const V& z) {
  const VI small = z < splat(8.0);
  const V zz = select(small, z + splat(8.0), z);
  const V t = splat(1.0) / zz;
  V d = t * polynomial(t * t, kStirlingV);
  if (any(small)) {
    const V zs = select(small, z, splat(1.0));  // keeps the unused lanes finite
    const V ys = select(small, zz, splat(9.0));
    const V p = ((zs * (zs + splat(1.0))) * ((zs + splat(2.0)) * (zs + splat(3.0)))) *
                (((zs + splat(4.0)) * (zs + splat(5.0))) * ((zs + splat(6.0)) * (zs + splat(7.0))));
    const V y2 = ys * ys, y4 = y2 * y2;
    const V correction = (zs - splat(0.5)) * log_of(ys / zs) - log_of(p / (y4 * y4)) - splat(8.0);
    d = d + select(small, correction, splat(0.0));
  }
  return d;
}

// Exact sums and products as hi + lo (Knuth's TwoSum; the product by fma, or by Dekker's split
// where there is no fma instruction).
RAPIDADAPT_INLINE void two_sum(double a, double b, double& hi, double& lo) {
  hi = a + b;
  const double bb = hi - a;
  lo = (a - (hi - bb)) + (b - bb);
}
RAPIDADAPT_INLINE void two_sum(const V& a, const V& b, V& hi, V& lo) {
  hi = a + b;
  const V bb = hi - a;
  lo = (a - (hi - bb)) + (b - bb);
}
RAPIDADAPT_INLINE void two_product(double a, double b, double& hi, double& lo) {
  hi = a * b;
#if RAPIDADAPT_KERNEL_AVX2
  lo = __builtin_fma(a, b, -hi);
#else
  const double ta = 134217729.0 * a, tb = 134217729.0 * b;  // 2^27 + 1
  const double ah = ta - (ta - a), al = a - ah, bh = tb - (tb - b), bl = b - bh;
  lo = ((ah * bh - hi) + ah * bl + al * bh) + al * bl;
#endif
}

struct Shared {
  double c, c_lo;    // alpha_0 as a double-double
  double cu, cu_lo;  // c u
  double cx, mu_b;   // c (1 - u) and c u, rounded
  double scale;      // 1 / (2 pi c)
};

// Elements k0 .. k0 + kLanes - 1 (unused lanes repeat an element and are not stored).
RAPIDADAPT_INLINE V change_lanes(const V& a, const V& delta_a, double delta_c, const VI& observed, const Shared& s) {
  // b = c - a as a double-double: its low part matters in b - c u (at c ~ 1e6, rounding b alone
  // costs ~4e-12 relative where the change is near 1e-300).
  V b_hi, b_lo;
  two_sum(splat(s.c), -a, b_hi, b_lo);
  b_lo = b_lo + splat(s.c_lo);
  const V b = b_hi + b_lo;
  const V d = ((b_hi - splat(s.cu)) + b_lo) - splat(s.cu_lo);  // b - c u; a - c x = -d
  const V bd0 = deviance(a, splat(s.cx), -d) + deviance(b, splat(s.mu_b), d);
  const V log_term = (splat(delta_c) - delta_a - stirling_remainder(b)) - bd0;
  const V ratio = select(observed, b, a) / select(observed, a, b);
  const V magnitude = exp_of(log_term) * sqrt_of(ratio * splat(s.scale));
  return select(observed, magnitude, -magnitude);
}

// Elements 0 .. M - 1 for M < kLanes: delta(c) rides in the last lane.
template <int M>
RAPIDADAPT_INLINE bool one_pass(const double* alpha, int j, const Shared& s, const V& lane, double* out) {
  V a = splat(alpha[0]);  // unused lanes repeat element 0
  for (int k = 1; k < M; ++k) a[k] = alpha[k];
  V z = a;
  z[kLanes - 1] = s.c;
  const V delta = stirling_remainder(z);
  const V dc = change_lanes(a, delta, delta[kLanes - 1], lane == splat(j), s);
  for (int k = 0; k < M; ++k) out[k] = dc[k];
  return true;
}

bool change(const double* alpha, int m, int j, double u, double* out) {
  if (!(u >= kMinU)) return false;
  Shared s{};
  for (int k = 0; k < m; ++k) {
    const double a = alpha[k];
    if (!(a >= kMinAlpha && a <= kMaxTotal)) return false;
    double lo;
    two_sum(s.c, a, s.c, lo);
    s.c_lo += lo;
  }
  if (!(s.c <= kMaxTotal)) return false;
  two_product(s.c, u, s.cu, s.cu_lo);
  s.cu_lo += s.c_lo * u;
  s.cx = (s.c - s.cu) + (s.c_lo - s.cu_lo);
  s.mu_b = s.cu + s.cu_lo;
  s.scale = kInvTwoPi / s.c;
  V lane;  // compared as doubles: SSE2 has no 64-bit integer compare
  for (int i = 0; i < kLanes; ++i) lane[i] = i;
  if constexpr (kLanes == 4) {  // m = 2 or 3 in one pass, m known to the compiler
    if (m == 3) return one_pass<3>(alpha, j, s, lane, out);
    if (m == 2) return one_pass<2>(alpha, j, s, lane, out);
  }
  const double delta_c = stirling_remainder(splat(s.c))[0];
  for (int k0 = 0; k0 < m; k0 += kLanes) {
    const int n = m - k0 < kLanes ? m - k0 : kLanes;
    V a = splat(alpha[k0]);  // unused lanes repeat element k0
    for (int i = 1; i < n; ++i) a[i] = alpha[k0 + i];
    const V dc = change_lanes(a, stirling_remainder(a), delta_c, lane == splat(j - k0), s);
    for (int i = 0; i < n; ++i) out[k0 + i] = dc[i];
  }
  return true;
}
