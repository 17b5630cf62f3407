// Negative control for toolchain/check-core-symbols: a fixed-size Eigen LDLT solve, which with
// Debian's Eigen 3.4 and gcc 12 at -O2 references malloc, free and __cxa_guard_acquire on
// arm-none-eabi. The check must reject this file, or it proves nothing.
#include <Eigen/Cholesky>

Eigen::Matrix<double, 6, 6> ldlt_solve(const Eigen::Matrix<double, 6, 6>& A, const Eigen::Matrix<double, 6, 6>& B)
{
  return A.ldlt().solve(B);
}
