// Minimisation: textbook cases by hand, and random functions against brute force (every box of
// the grid enumerated, every subset of primes tried) - on boolean and on interval variables.
#include <algorithm>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include "btdmp/learn/minimize.hpp"

using namespace btdmp::learn;

namespace {

Literal pos(std::size_t f) {
  return {f, CompareOp::Greater, 0.5};
}
Literal neg(std::size_t f) {
  return {f, CompareOp::LessEq, 0.5};
}

CubeSpace booleans(std::size_t n) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < n; ++i) {
    names.push_back(std::string(1, static_cast<char>('a' + i)));
  }
  return {names, std::vector<std::vector<double>>(n, {0.5}), std::vector<bool>(n, true)};
}

// --- brute force over a grid of cells, independent of the library's cube algebra ---
using Cell = std::vector<std::uint16_t>;

std::vector<Cell> all_cells(const CubeSpace& s) {
  std::vector<Cell> out{Cell(s.vars(), 0)};
  for (std::size_t v = 0; v < s.vars(); ++v) {
    std::vector<Cell> next;
    for (const Cell& c : out) {
      for (std::size_t k = 0; k < s.cells(v); ++k) {
        Cell d = c;
        d[v] = static_cast<std::uint16_t>(k);
        next.push_back(d);
      }
    }
    out = next;
  }
  return out;
}

std::vector<Cube> all_boxes(const CubeSpace& s) {
  std::vector<Cube> out{Cube{std::vector<CellRange>(s.vars())}};
  for (std::size_t v = 0; v < s.vars(); ++v) {
    std::vector<Cube> next;
    for (const Cube& c : out) {
      for (std::size_t lo = 0; lo < s.cells(v); ++lo) {
        for (std::size_t hi = lo; hi < s.cells(v); ++hi) {
          Cube d = c;
          d.r[v] = {static_cast<std::uint16_t>(lo), static_cast<std::uint16_t>(hi)};
          next.push_back(d);
        }
      }
    }
    out = next;
  }
  return out;
}

bool in_box(const Cube& b, const Cell& c) {
  for (std::size_t v = 0; v < c.size(); ++v) {
    if (c[v] < b.r[v].lo || c[v] > b.r[v].hi) {
      return false;
    }
  }
  return true;
}

bool box_inside(const Cube& inner, const Cube& outer) {
  for (std::size_t v = 0; v < inner.r.size(); ++v) {
    if (inner.r[v].lo < outer.r[v].lo || inner.r[v].hi > outer.r[v].hi) {
      return false;
    }
  }
  return true;
}

enum class Val { Off, On, Dc };

struct Problem {
  std::vector<Cell> cells;
  std::vector<Val> value;
  std::vector<Cube> on, dc;  // single-cell cubes
};

Problem random_problem(const CubeSpace& s, std::mt19937& rng) {
  Problem p;
  p.cells = all_cells(s);
  for (const Cell& c : p.cells) {
    const unsigned r = rng() % 10;
    const Val v = r < 4 ? Val::On : r < 6 ? Val::Dc : Val::Off;
    p.value.push_back(v);
    Cube cube{std::vector<CellRange>(c.size())};
    for (std::size_t k = 0; k < c.size(); ++k) {
      cube.r[k] = {c[k], c[k]};
    }
    if (v == Val::On) {
      p.on.push_back(cube);
    }
    if (v == Val::Dc) {
      p.dc.push_back(cube);
    }
  }
  return p;
}

// Primes by definition: boxes inside ON + DC not inside a larger such box.
std::vector<Cube> brute_primes(const CubeSpace& s, const Problem& p) {
  std::vector<Cube> implicants;
  for (const Cube& b : all_boxes(s)) {
    bool ok = true;
    for (std::size_t i = 0; i < p.cells.size() && ok; ++i) {
      ok = !(in_box(b, p.cells[i]) && p.value[i] == Val::Off);
    }
    if (ok) {
      implicants.push_back(b);
    }
  }
  std::vector<Cube> primes;
  for (const Cube& b : implicants) {
    const bool maximal = std::none_of(implicants.begin(), implicants.end(),
                                      [&](const Cube& o) { return o != b && box_inside(b, o); });
    if (maximal) {
      primes.push_back(b);
    }
  }
  std::sort(primes.begin(), primes.end());
  return primes;
}

std::size_t weight(const CubeSpace& s, const std::vector<Cube>& cover) {
  std::size_t w = 0;
  for (const Cube& c : cover) {
    w += cube_cost(s, c) * 1024 + 1;  // cost first, then cube count
  }
  return w;
}

// Minimum weight over every subset of primes that covers ON.
std::size_t brute_min_weight(const CubeSpace& s, const Problem& p,
                             const std::vector<Cube>& primes) {
  std::size_t best = static_cast<std::size_t>(-1);
  for (std::uint32_t mask = 0; mask < (1U << primes.size()); ++mask) {
    std::vector<Cube> pick;
    for (std::size_t i = 0; i < primes.size(); ++i) {
      if (mask >> i & 1U) {
        pick.push_back(primes[i]);
      }
    }
    bool covers = true;
    for (std::size_t i = 0; i < p.cells.size() && covers; ++i) {
      if (p.value[i] != Val::On) {
        continue;
      }
      covers = std::any_of(pick.begin(), pick.end(),
                           [&](const Cube& c) { return in_box(c, p.cells[i]); });
    }
    if (covers) {
      best = std::min(best, weight(s, pick));
    }
  }
  return best;
}

void check_cover(const Problem& p, const std::vector<Cube>& cover) {
  for (std::size_t i = 0; i < p.cells.size(); ++i) {
    const bool in = std::any_of(cover.begin(), cover.end(),
                                [&](const Cube& c) { return in_box(c, p.cells[i]); });
    if (p.value[i] == Val::On) {
      REQUIRE(in);
    }
    if (p.value[i] == Val::Off) {
      REQUIRE_FALSE(in);
    }
  }
}

void compare_with_brute_force(const CubeSpace& s, unsigned seed, int cases) {
  std::mt19937 rng(seed);
  int compared = 0;
  for (int k = 0; k < cases; ++k) {
    const Problem p = random_problem(s, rng);
    std::vector<Cube> all = p.on;
    all.insert(all.end(), p.dc.begin(), p.dc.end());
    const std::vector<Cube> primes = brute_primes(s, p);
    std::vector<Cube> ours = prime_implicants(s, all);
    std::sort(ours.begin(), ours.end());
    INFO("case " << k);
    REQUIRE(ours == primes);
    MinimizeStats st;
    const std::vector<Cube> cover = minimize(s, p.on, p.dc, {}, &st);
    check_cover(p, cover);
    if (primes.size() <= 16) {
      CHECK(weight(s, cover) == brute_min_weight(s, p, primes));
      CHECK(st.exact);
      ++compared;
    }
  }
  CHECK(compared >= cases / 2);
}

}  // namespace

TEST_CASE("consensus finds the redundant prime of ab + !a c, the cover drops it", "[minimize]") {
  const CubeSpace s = booleans(3);
  const std::vector<Cube> on = cubes_of(s, {{pos(0), pos(1)}, {neg(0), pos(2)}});
  std::vector<Cube> primes = prime_implicants(s, on);
  std::vector<Cube> expected = cubes_of(s, {{pos(0), pos(1)}, {neg(0), pos(2)}, {pos(1), pos(2)}});
  std::sort(primes.begin(), primes.end());
  std::sort(expected.begin(), expected.end());
  CHECK(primes == expected);
  const Sop m = minimize(s, Sop{"f", {{pos(0), pos(1)}, {neg(0), pos(2)}}});
  CHECK(s.to_string(m) == "(!a & c) | (a & b)");  // primes in cell order
}

TEST_CASE("cyclic cover m(0,1,2,5,6,7) needs three 2-literal products", "[minimize]") {
  // Minterm bits: a = bit 2, b = bit 1, c = bit 0. Six primes (!a!b, !a!c, b!c, !bc, ac, ab),
  // no essential one; the minimum takes three (e.g. !a!b + b!c + ac).
  const CubeSpace s = booleans(3);
  std::vector<Term> minterms;
  for (int m : {0, 1, 2, 5, 6, 7}) {
    minterms.push_back({m & 4 ? pos(0) : neg(0), m & 2 ? pos(1) : neg(1), m & 1 ? pos(2) : neg(2)});
  }
  MinimizeStats st;
  const Sop r = minimize(s, Sop{"f", minterms}, {}, {}, &st);
  CHECK(st.primes == 6);
  CHECK(st.exact);
  REQUIRE(r.terms.size() == 3);
  for (const Term& t : r.terms) {
    CHECK(t.size() == 2);
  }
}

TEST_CASE("don't cares: m(1,3,7,11,15) + d(0,2,5) = !a!b + cd", "[minimize]") {
  // Classic four-variable map (a = bit 3 ... d = bit 0).
  const CubeSpace s = booleans(4);
  auto minterm = [](int m) {
    return Term{m & 8 ? pos(0) : neg(0), m & 4 ? pos(1) : neg(1), m & 2 ? pos(2) : neg(2),
                m & 1 ? pos(3) : neg(3)};
  };
  Sop on{"f", {}};
  for (int m : {1, 3, 7, 11, 15}) {
    on.terms.push_back(minterm(m));
  }
  Sop dc{"dc", {}};
  for (int m : {0, 2, 5}) {
    dc.terms.push_back(minterm(m));
  }
  const Sop r = minimize(s, on, {dc});
  CHECK(s.to_string(r) == "(!a & !b) | (c & d)");
}

TEST_CASE("threshold literals: adjacent bands merge, impossible products vanish", "[minimize]") {
  const CubeSpace s({"x", "y"}, {{1, 3}, {5}}, {false, false});
  const Literal x_le1{0, CompareOp::LessEq, 1};
  const Literal x_gt1{0, CompareOp::Greater, 1};
  const Literal x_le3{0, CompareOp::LessEq, 3};
  const Literal x_gt3{0, CompareOp::Greater, 3};
  const Literal y_gt5{1, CompareOp::Greater, 5};
  CHECK(s.to_string(minimize(s, Sop{"f", {{x_le1}, {x_gt1, x_le3}}})) == "x <= 3");
  // x <= 1 & x > 3 is no state at all: dropped, whatever else it says.
  CHECK(s.to_string(minimize(s, Sop{"f", {{x_le1, x_gt3, y_gt5}, {x_gt3}}})) == "x > 3");
  CHECK(s.to_string(minimize(s, Sop{"f", {{x_le1, y_gt5}, {x_gt1, y_gt5}}})) == "y > 5");
  // The band (1, 3] with y > 5 and its neighbours as don't cares: one bound is enough.
  CHECK(s.to_string(minimize(s, Sop{"f", {{x_gt1, x_le3, y_gt5}}}, {Sop{"dc", {{x_le1}}}})) ==
        "x <= 3 & y > 5");
}

TEST_CASE("edge cases: empty ON, full ON, greedy when asked", "[minimize]") {
  const CubeSpace s = booleans(3);
  CHECK(minimize(s, std::vector<Cube>{}, {}).empty());
  const std::vector<Cube> all = minimize(s, {s.universe()}, {});
  REQUIRE(all.size() == 1);
  CHECK(s.literals(all[0]) == 0);

  MinimizeOptions greedy;
  greedy.exact_max_primes = 0;
  std::vector<Term> minterms;
  for (int m : {0, 1, 2, 5, 6, 7}) {
    minterms.push_back({m & 4 ? pos(0) : neg(0), m & 2 ? pos(1) : neg(1), m & 1 ? pos(2) : neg(2)});
  }
  MinimizeStats st;
  const Sop r = minimize(s, Sop{"f", minterms}, {}, greedy, &st);
  CHECK_FALSE(st.exact);
  for (int m = 0; m < 8; ++m) {
    const double x[3] = {m & 4 ? 1.0 : 0.0, m & 2 ? 1.0 : 0.0, m & 1 ? 1.0 : 0.0};
    const bool want = m == 0 || m == 1 || m == 2 || m == 5 || m == 6 || m == 7;
    CHECK(r.holds(x) == want);
  }
}

TEST_CASE("random boolean functions: primes and minimum cost match brute force", "[minimize]") {
  compare_with_brute_force(booleans(3), 11, 150);
  compare_with_brute_force(booleans(4), 12, 60);
}

TEST_CASE("random interval functions: primes and minimum cost match brute force", "[minimize]") {
  // x has 4 cells, y 3, z 2: every maximal box must come out of interval consensus.
  compare_with_brute_force(CubeSpace({"x", "y"}, {{1, 2, 3}, {10, 20}}, {false, false}), 21, 150);
  compare_with_brute_force(
      CubeSpace({"x", "y", "z"}, {{1, 2, 3}, {10, 20}, {0.5}}, {false, false, true}), 22, 40);
}
