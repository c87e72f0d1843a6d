#pragma once
// The cross-case fit of hopper-study.md §7: m = C G (D - k)^(3/2) over cases that differ in the
// orifice width D, as the straight line (m / G)^(2/3) = C^(2/3) (D - k) in D (the Beverloo plot).
#include <vector>

#include "kdem/field_fits.hpp"

namespace kdem {

struct BeverlooFit {
  FitValue C, k;
  LinearFit line;  // y = (m / G)^(2/3) against D: intercept -C^(2/3) k, slope C^(2/3)
};

// D, m, m_se and G per case (dimensionless, as in the paper; G = 1 for every case fits the plain
// Beverloo law m = C (D - k)^(3/2)). Cases with a non-finite or non-positive m or G are left out;
// m_se propagates to y as (2/3) y m_se / m. C and k are NaN with fewer than 3 usable cases (2 points
// leave no error estimate) or a slope that is not positive.
BeverlooFit fit_beverloo(const std::vector<double>& D, const std::vector<double>& m, const std::vector<double>& m_se,
                         const std::vector<double>& G);

}  // namespace kdem
