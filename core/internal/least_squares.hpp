#pragma once
// Small dense least squares (a dozen unknowns): the fits of lighting/sun.cpp and of the reports'
// ideal probe grids. Normal equations and Gaussian elimination with partial pivoting; fine at
// these sizes, where the normal equations' squared condition number stays far from float limits
// in double.
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace prtlight::detail {

// The x minimising |rows x - b|^2 (every row the same length). A singular direction gets 0.
inline std::vector<double> leastSquares(const std::vector<std::vector<double>>& rows,
                                        const std::vector<double>& b) {
  const std::size_t n = rows.empty() ? 0 : rows[0].size();
  std::vector<std::vector<double>> m(n, std::vector<double>(n + 1, 0.0));
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) m[i][j] += rows[r][i] * rows[r][j];
      m[i][n] += rows[r][i] * b[r];
    }
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t pivot = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::abs(m[r][c]) > std::abs(m[pivot][c])) pivot = r;
    std::swap(m[c], m[pivot]);
    if (m[c][c] == 0.0) continue;
    for (std::size_t r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = m[r][c] / m[c][c];
      for (std::size_t k = c; k <= n; ++k) m[r][k] -= f * m[c][k];
    }
  }
  std::vector<double> x(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    if (m[i][i] != 0.0) x[i] = m[i][n] / m[i][i];
  return x;
}

} // namespace prtlight::detail
