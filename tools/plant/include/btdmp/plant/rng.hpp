// The plant's deterministic random numbers, for everything that randomises a scene (the plant's
// sensors, the teacher, the simulator's ball start): one seed gives the same numbers with every
// standard library.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "btdmp/plant/plant.hpp"

namespace btdmp::plant {

// Deterministic random numbers: mt19937_64's output is fixed by the standard, and the conversions
// below are ours, so a seed gives the same numbers with every standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {                     // Box-Muller, one value per call
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  Vec3 normal3(double sigma) { return sigma * Vec3(normal(), normal(), normal()); }
  Vec3 uniform3(double half) {
    return Vec3(uniform(-half, half), uniform(-half, half), uniform(-half, half));
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace btdmp::plant
