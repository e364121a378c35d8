// Hand-made datasets shared by the CART and pruning tests.
#pragma once

#include "btdmp/learn/dataset.hpp"

namespace btdmp::learn::test {

// Nine rows over a, b: a = 0 -> A (4 rows); a = 1, b = 0 -> B (2 rows); a = 1, b = 1 -> A, B, B
// (identical states: an impure leaf whose majority is B).
inline Dataset nine_rows() {
  Dataset d;
  d.features = {"a", "b"};
  d.add_row({0, 0}, "A");
  d.add_row({0, 0}, "A");
  d.add_row({0, 1}, "A");
  d.add_row({0, 1}, "A");
  d.add_row({1, 0}, "B");
  d.add_row({1, 1}, "A");
  d.add_row({1, 0}, "B");
  d.add_row({1, 1}, "B");
  d.add_row({1, 1}, "B");
  return d;
}

}  // namespace btdmp::learn::test
