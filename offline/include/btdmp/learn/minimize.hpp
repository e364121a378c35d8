// Two-level logic minimisation over threshold cubes (see sop.hpp for the cell view).
//
// 1. Prime implicants of ON + DC by iterated consensus: for two cubes a, b and a variable v
//    where a_v and b_v together form one contiguous range and every other variable overlaps,
//    the box (a_v u b_v) x prod_w (a_w n b_w) lies inside a u b, so it is again an implicant;
//    repeat until nothing new appears,
//    dropping cubes contained in others. On interval variables this yields every prime (a
//    maximal box inside ON + DC); docs/bt-learning.md has the argument.
// 2. A cover of the ON cells by primes: essential primes first, then an exact minimum-cost
//    cover by branch and bound when at most MinimizeOptions::exact_max_primes candidates are
//    left, greedy (best covered-volume per cost, then redundancy removal) otherwise.
//
// Cost of a cube = the behaviour-tree nodes it needs: its literal count, plus one Sequence when
// it has two or more. Among equal costs, fewer cubes win; the rest is deterministic order.
#pragma once

#include <cstddef>
#include <vector>

#include "btdmp/learn/sop.hpp"

namespace btdmp::learn {

struct MinimizeOptions {
  // Consensus stops when this many cubes are live; every candidate is then expanded against
  // the OFF-set into a prime (Espresso's EXPAND), the ON cubes' expansions are added, and the
  // cover is greedy. Still only implicants: the result stays exact in function, maybe larger.
  std::size_t max_primes = 128;
  std::size_t exact_max_primes = 40;     // branch and bound up to this many non-essential primes
  std::size_t exact_max_nodes = 200000;  // search nodes before settling for the best so far
  std::size_t max_atoms = 20000;         // cover elements before refinement stops
};

struct MinimizeStats {
  std::size_t primes = 0;
  std::size_t atoms = 0;  // ON regions the cover is computed over
  bool primes_truncated = false;
  bool exact = false;  // the cover is a proven minimum
};

// Primes of the union of `cubes`, sorted (fewest literals first, then by ranges).
std::vector<Cube> prime_implicants(const CubeSpace& space, std::vector<Cube> cubes,
                                   std::size_t max_primes = 128, bool* truncated = nullptr);

// A minimum (or, past the limits, small) set of primes of ON + DC that covers every cell of ON.
// `off` (optional): the cells outside ON + DC as cubes, when the caller has them (the other
// classes' leaves); computed by complement when needed and not given.
std::vector<Cube> minimize(const CubeSpace& space, const std::vector<Cube>& on,
                           const std::vector<Cube>& dc, const MinimizeOptions& options = {},
                           MinimizeStats* stats = nullptr, const std::vector<Cube>* off = nullptr);

// The same on equations: terms of `on` and `dc` are turned into cubes (contradictory ones are
// dropped), minimised, and turned back into shortest terms.
Sop minimize(const CubeSpace& space, const Sop& on, const std::vector<Sop>& dc = {},
             const MinimizeOptions& options = {}, MinimizeStats* stats = nullptr);

// Behaviour-tree cost of a cube (literals, plus one Sequence when it has two or more).
std::size_t cube_cost(const CubeSpace& space, const Cube& c);

// Cubes of a set of terms; contradictory terms are dropped.
std::vector<Cube> cubes_of(const CubeSpace& space, const std::vector<Term>& terms);

}  // namespace btdmp::learn
