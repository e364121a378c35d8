// Row blocks that are safe on matrices without columns. An orientation-only demo has an n x 0
// position matrix whose data pointer is null, and Eigen's row blocks offset that pointer (undefined
// behaviour, found by fuzz/demo_csv).
#pragma once

#include <Eigen/Core>

namespace btdmp::learn::detail {

inline Eigen::MatrixXd middle_rows(const Eigen::MatrixXd& m, Eigen::Index first,
                                   Eigen::Index count) {
  if (m.cols() == 0) return Eigen::MatrixXd(count, 0);
  return m.middleRows(first, count);
}

}  // namespace btdmp::learn::detail
