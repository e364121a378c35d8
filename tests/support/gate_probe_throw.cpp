// Reaches libstdc++'s throw helper without a throw of its own: std::array::at is range-checked
// even under -fno-exceptions (it calls std::__throw_out_of_range_fmt, which aborts or throws).
// tests/CMakeLists.txt checks that the runtime's symbol gate rejects an archive holding this.
#include <array>
#include <cstddef>

int btdmp_gate_probe_throw(const std::array<int, 4>& a, std::size_t i) {
  return a.at(i);
}
