// Metric: the customized Riemannian metric, one symmetric 2x2 tensor per face stored as its log
// (paper Sec. 3.2): logG_t = 𝔤_t = [[a, b], [b, c]] in B̄_t coordinates, g_t = exp(𝔤_t).
#pragma once
#include "core/common/types.h"

namespace mf {

struct Metric {
  FaceData<Mat2> logG;  // symmetric
};

// Closed-form functions of symmetric 2x2 matrices (𝔤 = m I + [[p, q], [q, −p]], ρ = √(p²+q²)).
Mat2 expSym(const Mat2& logG);
Mat2 logSym(const Mat2& g);     // g symmetric positive definite
Mat2 sqrtSym(const Mat2& g);    // principal square root of an SPD matrix
Mat2 sqrtExpSym(const Mat2& logG);  // sqrt(exp(𝔤)) = exp(𝔤/2)

}  // namespace mf
