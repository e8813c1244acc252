// Body of the dense kernels (dense_kernels.h), included by dense_kernels.cpp once per instruction set
// inside its own namespace, with these defined before:
//   V             vector of VL doubles;  VL = 2 or 4
//   MF_FMA(a,b,c) a·b + c (fused where the instruction set has it)
//   MF_SWAP(v)    v with the two doubles of each complex number exchanged
//   MF_SIGN       the vector (1, −1, 1, −1, …)
// and kKC, kMC, kNB (dense_kernels.cpp). No lambdas and no templates here, so that the target
// attributes of the including region apply to every function.

// ---------------------------------------------------------------- helpers
static inline V loadV(const double* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
static inline void storeV(double* p, V v) { __builtin_memcpy(p, &v, sizeof v); }
static inline V broadcastV(double x) {
  V v = {};
  return v + x;
}

// Register blocks: real MR = 2·VL rows × 4 columns (8 accumulators); complex 2 vectors = VL complex
// rows × 3 columns (12 accumulators: the products with the real and the imaginary part of B kept apart,
// combined once after the inner loop). Both fit the 16 vector registers of SSE2/AVX2 with room for
// the operands.
constexpr int kRealMR = 2 * VL, kRealNR = 4;
constexpr int kComplexMR = VL, kComplexNR = 3;

// ---------------------------------------------------------------- real product
// Packs rows [i0, i0 + mc) × inner [l0, l0 + kc) of A into slivers of kRealMR rows (zero-padded).
static void packRealA(int m, int i0, int mc, int l0, int kc, const double* A, int lda, double* out) {
  for (int s = 0; s < mc; s += kRealMR) {
    const int rows = (i0 + s + kRealMR <= m) ? kRealMR : m - (i0 + s);
    for (int l = 0; l < kc; ++l) {
      const double* a = A + static_cast<long>(l0 + l) * lda + i0 + s;
      int r = 0;
      for (; r < rows; ++r) out[r] = a[r];
      for (; r < kRealMR; ++r) out[r] = 0.0;
      out += kRealMR;
    }
  }
}
// Packs columns [j0, j0 + nr) of Bᴴ (rows of B) × inner [l0, l0 + kc) as kRealNR values per inner index.
static void packRealB(int j0, int nr, int l0, int kc, const double* B, int ldb, double* out) {
  for (int l = 0; l < kc; ++l) {
    const double* b = B + static_cast<long>(l0 + l) * ldb + j0;
    int j = 0;
    for (; j < nr; ++j) out[j] = b[j];
    for (; j < kRealNR; ++j) out[j] = 0.0;
    out += kRealNR;
  }
}
static void realKernel(int kc, const double* pa, const double* pb, double* C, int ldc, int mr, int nr) {
  V r00 = {}, r10 = {}, r01 = {}, r11 = {}, r02 = {}, r12 = {}, r03 = {}, r13 = {};
  for (int l = 0; l < kc; ++l) {
    const V a0 = loadV(pa), a1 = loadV(pa + VL);
    V b = broadcastV(pb[0]);
    r00 = MF_FMA(a0, b, r00);
    r10 = MF_FMA(a1, b, r10);
    b = broadcastV(pb[1]);
    r01 = MF_FMA(a0, b, r01);
    r11 = MF_FMA(a1, b, r11);
    b = broadcastV(pb[2]);
    r02 = MF_FMA(a0, b, r02);
    r12 = MF_FMA(a1, b, r12);
    b = broadcastV(pb[3]);
    r03 = MF_FMA(a0, b, r03);
    r13 = MF_FMA(a1, b, r13);
    pa += 2 * VL;
    pb += kRealNR;
  }
  V t[2][kRealNR] = {{r00, r01, r02, r03}, {r10, r11, r12, r13}};
  if (mr == kRealMR && nr == kRealNR) {
    for (int j = 0; j < kRealNR; ++j) {
      double* c = C + static_cast<long>(j) * ldc;
      storeV(c, loadV(c) - t[0][j]);
      storeV(c + VL, loadV(c + VL) - t[1][j]);
    }
  } else {
    double tile[2 * VL * kRealNR];
    for (int j = 0; j < kRealNR; ++j) {
      storeV(tile + j * 2 * VL, t[0][j]);
      storeV(tile + j * 2 * VL + VL, t[1][j]);
    }
    for (int j = 0; j < nr; ++j)
      for (int i = 0; i < mr; ++i) C[static_cast<long>(j) * ldc + i] -= tile[j * 2 * VL + i];
  }
}
static void gemmReal(int m, int n, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc,
                     bool lowerOnly, double* work) {
  double* packA = work;
  double* packB = work + kMC * kKC;
  for (int l0 = 0; l0 < k; l0 += kKC) {
    const int kc = (k - l0 < kKC) ? k - l0 : kKC;
    for (int i0 = 0; i0 < m; i0 += kMC) {
      const int mc = (m - i0 < kMC) ? m - i0 : kMC;
      const int nmax = lowerOnly ? ((n < i0 + mc) ? n : i0 + mc) : n;
      if (nmax <= 0) continue;
      packRealA(m, i0, mc, l0, kc, A, lda, packA);
      for (int j0 = 0; j0 < nmax; j0 += kRealNR) {
        const int nr = (n - j0 < kRealNR) ? n - j0 : kRealNR;
        packRealB(j0, nr, l0, kc, B, ldb, packB);
        for (int ii = 0; ii < mc; ii += kRealMR) {
          const int i = i0 + ii, mr = (m - i < kRealMR) ? m - i : kRealMR;
          if (lowerOnly && i + mr - 1 < j0) continue;  // wholly above the diagonal
          realKernel(kc, packA + static_cast<long>(ii / kRealMR) * kc * kRealMR, packB,
                     C + static_cast<long>(j0) * ldc + i, ldc, mr, nr);
        }
      }
    }
  }
}

// ---------------------------------------------------------------- complex product (interleaved re, im)
static void packComplexA(int m, int i0, int mc, int l0, int kc, const double* A, int lda, double* out) {
  for (int s = 0; s < mc; s += kComplexMR) {
    const int rows = (i0 + s + kComplexMR <= m) ? kComplexMR : m - (i0 + s);
    for (int l = 0; l < kc; ++l) {
      const double* a = A + 2 * (static_cast<long>(l0 + l) * lda + i0 + s);
      int r = 0;
      for (; r < 2 * rows; ++r) out[r] = a[r];
      for (; r < 2 * kComplexMR; ++r) out[r] = 0.0;
      out += 2 * kComplexMR;
    }
  }
}
static void packComplexB(int j0, int nr, int l0, int kc, const double* B, int ldb, double* out) {
  for (int l = 0; l < kc; ++l) {
    const double* b = B + 2 * (static_cast<long>(l0 + l) * ldb + j0);
    int j = 0;
    for (; j < 2 * nr; ++j) out[j] = b[j];
    for (; j < 2 * kComplexNR; ++j) out[j] = 0.0;
    out += 2 * kComplexNR;
  }
}
// With a = (ar, ai) and b = (br, bi): r = a·br = (ar br, ai br), s = a·bi = (ar bi, ai bi), and
// a·conj(b) = (ar br + ai bi, ai br − ar bi) = r + swap(s)·(1, −1).
static void complexKernel(int kc, const double* pa, const double* pb, double* C, int ldc, int mr, int nr) {
  V r00 = {}, r10 = {}, r01 = {}, r11 = {}, r02 = {}, r12 = {};
  V s00 = {}, s10 = {}, s01 = {}, s11 = {}, s02 = {}, s12 = {};
  for (int l = 0; l < kc; ++l) {
    const V a0 = loadV(pa), a1 = loadV(pa + VL);
    V b = broadcastV(pb[0]);
    r00 = MF_FMA(a0, b, r00);
    r10 = MF_FMA(a1, b, r10);
    b = broadcastV(pb[1]);
    s00 = MF_FMA(a0, b, s00);
    s10 = MF_FMA(a1, b, s10);
    b = broadcastV(pb[2]);
    r01 = MF_FMA(a0, b, r01);
    r11 = MF_FMA(a1, b, r11);
    b = broadcastV(pb[3]);
    s01 = MF_FMA(a0, b, s01);
    s11 = MF_FMA(a1, b, s11);
    b = broadcastV(pb[4]);
    r02 = MF_FMA(a0, b, r02);
    r12 = MF_FMA(a1, b, r12);
    b = broadcastV(pb[5]);
    s02 = MF_FMA(a0, b, s02);
    s12 = MF_FMA(a1, b, s12);
    pa += 2 * VL;
    pb += 2 * kComplexNR;
  }
  const V sign = MF_SIGN;
  V t[2][kComplexNR] = {{r00 + MF_SWAP(s00) * sign, r01 + MF_SWAP(s01) * sign, r02 + MF_SWAP(s02) * sign},
                        {r10 + MF_SWAP(s10) * sign, r11 + MF_SWAP(s11) * sign, r12 + MF_SWAP(s12) * sign}};
  if (mr == kComplexMR && nr == kComplexNR) {
    for (int j = 0; j < kComplexNR; ++j) {
      double* c = C + 2 * static_cast<long>(j) * ldc;
      storeV(c, loadV(c) - t[0][j]);
      storeV(c + VL, loadV(c + VL) - t[1][j]);
    }
  } else {
    double tile[2 * VL * kComplexNR];
    for (int j = 0; j < kComplexNR; ++j) {
      storeV(tile + j * 2 * VL, t[0][j]);
      storeV(tile + j * 2 * VL + VL, t[1][j]);
    }
    for (int j = 0; j < nr; ++j)
      for (int i = 0; i < 2 * mr; ++i) C[2 * static_cast<long>(j) * ldc + i] -= tile[j * 2 * VL + i];
  }
}
static void gemmComplex(int m, int n, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc,
                        bool lowerOnly, double* work) {
  double* packA = work;
  double* packB = work + 2 * kMC * kKC;
  for (int l0 = 0; l0 < k; l0 += kKC) {
    const int kc = (k - l0 < kKC) ? k - l0 : kKC;
    for (int i0 = 0; i0 < m; i0 += kMC) {
      const int mc = (m - i0 < kMC) ? m - i0 : kMC;
      const int nmax = lowerOnly ? ((n < i0 + mc) ? n : i0 + mc) : n;
      if (nmax <= 0) continue;
      packComplexA(m, i0, mc, l0, kc, A, lda, packA);
      for (int j0 = 0; j0 < nmax; j0 += kComplexNR) {
        const int nr = (n - j0 < kComplexNR) ? n - j0 : kComplexNR;
        packComplexB(j0, nr, l0, kc, B, ldb, packB);
        for (int ii = 0; ii < mc; ii += kComplexMR) {
          const int i = i0 + ii, mr = (m - i < kComplexMR) ? m - i : kComplexMR;
          if (lowerOnly && i + mr - 1 < j0) continue;
          complexKernel(kc, packA + static_cast<long>(ii / kComplexMR) * kc * 2 * kComplexMR, packB,
                        C + 2 * (static_cast<long>(j0) * ldc + i), ldc, mr, nr);
        }
      }
    }
  }
}

// ---------------------------------------------------------------- panel Cholesky
// Column by column (left-looking) for narrow panels: column j gets the updates of columns l < j,
// then its pivot and scaling.
static int panelRealBase(int m, int n, double* P, int ld) {
  for (int j = 0; j < n; ++j) {
    double* pj = P + static_cast<long>(j) * ld;
    for (int l = 0; l < j; ++l) {
      const double* pl = P + static_cast<long>(l) * ld;
      const double c = pl[j];
      const V cv = broadcastV(c);
      int i = j;
      for (; i + VL <= m; i += VL) storeV(pj + i, loadV(pj + i) - loadV(pl + i) * cv);
      for (; i < m; ++i) pj[i] -= pl[i] * c;
    }
    const double d = pj[j];
    if (!(d > 0) || !(d < __builtin_inf())) return j;
    const double s = __builtin_sqrt(d), inv = 1.0 / s;
    pj[j] = s;
    for (int i = j + 1; i < m; ++i) pj[i] *= inv;
  }
  return -1;
}
static int panelReal(int m, int n, double* P, int ld, double* work) {
  if (n <= kNB) return panelRealBase(m, n, P, ld);
  const int n1 = (n / 2 + 3) & ~3;
  int bad = panelReal(m, n1, P, ld, work);
  if (bad >= 0) return bad;
  double* P22 = P + static_cast<long>(n1) * ld + n1;
  gemmReal(m - n1, n - n1, n1, P + n1, ld, P + n1, ld, P22, ld, true, work);
  bad = panelReal(m - n1, n - n1, P22, ld, work);
  return bad >= 0 ? bad + n1 : -1;
}

static int panelComplexBase(int m, int n, double* P, int ld) {
  for (int j = 0; j < n; ++j) {
    double* pj = P + 2 * static_cast<long>(j) * ld;
    for (int l = 0; l < j; ++l) {
      const double* pl = P + 2 * static_cast<long>(l) * ld;
      // pj −= pl·conj(c), c = P(j, l): x·conj(c) = x·cr + swap(x)·(ci, −ci).
      const double cr = pl[2 * j], ci = pl[2 * j + 1];
      const V crv = broadcastV(cr), civ = broadcastV(ci) * MF_SIGN;
      int i = 2 * j;
      for (; i + VL <= 2 * m; i += VL) {
        const V x = loadV(pl + i);
        storeV(pj + i, loadV(pj + i) - (x * crv + MF_SWAP(x) * civ));
      }
      for (; i < 2 * m; i += 2) {
        const double xr = pl[i], xi = pl[i + 1];
        pj[i] -= xr * cr + xi * ci;
        pj[i + 1] -= xi * cr - xr * ci;
      }
    }
    const double d = pj[2 * j];
    if (!(d > 0) || !(d < __builtin_inf())) return j;
    const double s = __builtin_sqrt(d), inv = 1.0 / s;
    pj[2 * j] = s;
    pj[2 * j + 1] = 0.0;
    for (int i = 2 * (j + 1); i < 2 * m; ++i) pj[i] *= inv;
  }
  return -1;
}
static int panelComplex(int m, int n, double* P, int ld, double* work) {
  if (n <= kNB) return panelComplexBase(m, n, P, ld);
  const int n1 = (n / 2 + 3) & ~3;
  int bad = panelComplex(m, n1, P, ld, work);
  if (bad >= 0) return bad;
  double* P22 = P + 2 * (static_cast<long>(n1) * ld + n1);
  gemmComplex(m - n1, n - n1, n1, P + 2 * n1, ld, P + 2 * n1, ld, P22, ld, true, work);
  bad = panelComplex(m - n1, n - n1, P22, ld, work);
  return bad >= 0 ? bad + n1 : -1;
}

// ---------------------------------------------------------------- panel solves (one right-hand side)
// Forward: v (m entries, the panel's rows) on entry holds b on the first n and 0 below; on exit the
// first n hold L_D⁻¹ b and the rest −X L_D⁻¹ b. Column j: v_j /= L_jj, then v_{j+1..m} −= L_{·j} v_j —
// one pass over the panel in storage order.
static void forwardReal(int m, int n, const double* P, int ld, double* v) {
  for (int j = 0; j < n; ++j) {
    const double* p = P + static_cast<long>(j) * ld;
    const double x = v[j] / p[j];
    v[j] = x;
    const V xv = broadcastV(x);
    int i = j + 1;
    for (; i + VL <= m; i += VL) storeV(v + i, loadV(v + i) - loadV(p + i) * xv);
    for (; i < m; ++i) v[i] -= p[i] * x;
  }
}
// Backward: u on entry holds y on the first n and the solution at the rows below; on exit the first
// n hold L_D⁻ᴴ (y − Xᴴ u_below). Column j (last first): u_j = (u_j − Σ_{i>j} conj(L_ij) u_i) / L_jj.
static void backwardReal(int m, int n, const double* P, int ld, double* u) {
  for (int j = n - 1; j >= 0; --j) {
    const double* p = P + static_cast<long>(j) * ld;
    V acc0 = {}, acc1 = {};
    int i = j + 1;
    for (; i + 2 * VL <= m; i += 2 * VL) {
      acc0 = MF_FMA(loadV(p + i), loadV(u + i), acc0);
      acc1 = MF_FMA(loadV(p + i + VL), loadV(u + i + VL), acc1);
    }
    double tail[VL];
    storeV(tail, acc0 + acc1);
    double s = 0;
    for (int q = 0; q < VL; ++q) s += tail[q];
    for (; i < m; ++i) s += p[i] * u[i];
    u[j] = (u[j] - s) / p[j];
  }
}
// Complex (interleaved): x·v with x = (xr, xi): a·x = a·xr + swap(a)·(−xi, xi).
static void forwardComplex(int m, int n, const double* P, int ld, double* v) {
  for (int j = 0; j < n; ++j) {
    const double* p = P + 2 * static_cast<long>(j) * ld;
    const double d = p[2 * j];  // real positive diagonal
    const double xr = v[2 * j] / d, xi = v[2 * j + 1] / d;
    v[2 * j] = xr;
    v[2 * j + 1] = xi;
    const V xrv = broadcastV(xr), xiv = broadcastV(xi) * MF_SIGN;  // (xi, −xi, …)
    int i = 2 * (j + 1);
    for (; i + VL <= 2 * m; i += VL) {
      const V a = loadV(p + i);
      storeV(v + i, loadV(v + i) - (a * xrv - MF_SWAP(a) * xiv));
    }
    for (; i < 2 * m; i += 2) {
      const double ar = p[i], ai = p[i + 1];
      v[i] -= ar * xr - ai * xi;
      v[i + 1] -= ai * xr + ar * xi;
    }
  }
}
// conj(l)·u = (lr ur + li ui, lr ui − li ur): with l·u = (lr ur, li ui) and l·swap(u) = (lr ui, li ur)
// summed apart, re = Σ(first + second) and im = Σ(first − second) of each pair.
static void backwardComplex(int m, int n, const double* P, int ld, double* u) {
  for (int j = n - 1; j >= 0; --j) {
    const double* p = P + 2 * static_cast<long>(j) * ld;
    V accP = {}, accQ = {};
    int i = 2 * (j + 1);
    for (; i + VL <= 2 * m; i += VL) {
      const V l = loadV(p + i), w = loadV(u + i);
      accP = MF_FMA(l, w, accP);
      accQ = MF_FMA(l, MF_SWAP(w), accQ);
    }
    double tp[VL], tq[VL];
    storeV(tp, accP);
    storeV(tq, accQ);
    double re = 0, im = 0;
    for (int q = 0; q < VL; q += 2) {
      re += tp[q] + tp[q + 1];
      im += tq[q] - tq[q + 1];
    }
    for (; i < 2 * m; i += 2) {
      re += p[i] * u[i] + p[i + 1] * u[i + 1];
      im += p[i] * u[i + 1] - p[i + 1] * u[i];
    }
    const double d = p[2 * j];
    u[2 * j] = (u[2 * j] - re) / d;
    u[2 * j + 1] = (u[2 * j + 1] - im) / d;
  }
}
