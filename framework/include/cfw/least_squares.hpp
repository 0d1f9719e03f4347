// Least-squares helpers shared by the kernel (the certificate's dual fit, the nearest
// representable start point) and open to plugins and tests.
#pragma once

#include <cfw/types.hpp>

namespace cfw {

// min |K z - h| subject to z >= 0, by Lawson and Hanson's active-set method ("Solving Least
// Squares Problems", 1974, ch. 23). Exact up to round-off; at most 3 K.cols() + 10 outer steps.
Vector nonnegative_least_squares(const Matrix& K, const Vector& h);

// min |K z + F v - h| subject to z >= 0, v free (the certificate's stationarity fit): z by
// nonnegative_least_squares with the range of F projected out of K and h, then v = F^+ (h - K z),
// the least-norm v for that z. Either K or F may have no columns.
struct PartlyNonnegativeFit {
  Vector nonnegative;  // z
  Vector free;         // v
};
PartlyNonnegativeFit partly_nonnegative_least_squares(const Matrix& K, const Matrix& F, const Vector& h);

}  // namespace cfw
