// The covering step of the minimisation (internal to the learner): which primes cover every atom
// of ON at the least cost. Exact by branch and bound when the primes left after the essential
// ones are few enough (MinimizeOptions), else greedy.
#pragma once

#include <cstddef>
#include <vector>

#include "btdmp/learn/minimize.hpp"

namespace btdmp::learn {

// Indices into `primes`, ascending. Every atom must lie in some prime (std::logic_error if not).
// `exact` says whether the cover is a proven minimum.
std::vector<std::size_t> choose_cover(const CubeSpace& space, const std::vector<Cube>& primes,
                                      const std::vector<Cube>& atoms,
                                      const MinimizeOptions& options, bool& exact);

}  // namespace btdmp::learn
