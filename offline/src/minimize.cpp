// Prime implicants by iterated consensus, the atoms of ON, then the covering step (cover.cpp).
#include "btdmp/learn/minimize.hpp"

#include <algorithm>
#include <cstddef>
#include <vector>

#include "cover.hpp"

namespace btdmp::learn {
namespace {

// Containment on the ranges directly (the hot loop of consensus; kept inline here).
inline bool inside(const Cube& inner, const Cube& outer) {
  const CellRange* a = inner.r.data();
  const CellRange* b = outer.r.data();
  for (std::size_t v = 0, n = inner.r.size(); v < n; ++v) {
    if (a[v].lo < b[v].lo || a[v].hi > b[v].hi) {
      return false;
    }
  }
  return true;
}

// A set of cubes where none contains another. Absorbed cubes are dropped lazily: compact()
// removes them keeping the order, which the consensus loop relies on.
class CubeList {
 public:
  // Adds c unless a cube contains it; drops the cubes c contains. True when added.
  bool insert(const Cube& c) {
    for (std::size_t i = 0; i < cubes_.size(); ++i) {
      if (live_[i] && inside(c, cubes_[i])) {
        return false;
      }
    }
    for (std::size_t i = 0; i < cubes_.size(); ++i) {
      if (live_[i] && inside(cubes_[i], c)) {
        live_[i] = false;
        --live_count_;
      }
    }
    cubes_.push_back(c);
    live_.push_back(true);
    ++live_count_;
    return true;
  }
  // Drops absorbed cubes once they are the majority; `i` (a position) is moved along with its
  // cube, or to where it would be.
  void compact(std::size_t& i) {
    if (cubes_.size() - live_count_ <= live_count_) {
      return;
    }
    std::size_t w = 0;
    std::size_t new_i = 0;
    for (std::size_t k = 0; k < cubes_.size(); ++k) {
      if (k == i) {
        new_i = w;
      }
      if (!live_[k]) {
        continue;
      }
      if (w != k) {
        cubes_[w] = std::move(cubes_[k]);
      }
      ++w;
    }
    if (i >= cubes_.size()) {
      new_i = w;
    }
    cubes_.resize(w);
    live_.assign(w, true);
    i = new_i;
  }
  std::size_t size() const { return cubes_.size(); }
  std::size_t live_count() const { return live_count_; }
  bool live(std::size_t i) const { return live_[i]; }
  const Cube& operator[](std::size_t i) const { return cubes_[i]; }
  std::vector<Cube> live_cubes() const {
    std::vector<Cube> out;
    for (std::size_t i = 0; i < cubes_.size(); ++i) {
      if (live_[i]) {
        out.push_back(cubes_[i]);
      }
    }
    return out;
  }

 private:
  std::vector<Cube> cubes_;
  std::vector<bool> live_;
  std::size_t live_count_ = 0;
};

// Every consensus of a and b that is contained in neither (see minimize.hpp).
std::vector<Cube> consensus(const Cube& a, const Cube& b) {
  const std::size_t n = a.r.size();
  std::size_t disjoint = 0;
  std::size_t dv = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (a.r[v].hi < b.r[v].lo || b.r[v].hi < a.r[v].lo) {
      ++disjoint;
      dv = v;
    }
  }
  std::vector<Cube> out;
  if (disjoint > 1) {
    return out;
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (disjoint == 1 && v != dv) {
      continue;
    }
    const auto lo = std::min(a.r[v].lo, b.r[v].lo);
    const auto hi = std::max(a.r[v].hi, b.r[v].hi);
    if (std::max(a.r[v].lo, b.r[v].lo) > std::min(a.r[v].hi, b.r[v].hi) + 1) {
      continue;  // gap
    }
    const CellRange u{lo, hi};
    if (u == a.r[v] || u == b.r[v]) {
      continue;  // the result would lie inside a or b
    }
    Cube c;
    c.r.resize(n);
    for (std::size_t w = 0; w < n; ++w) {
      c.r[w] =
          w == v ? u : CellRange{std::max(a.r[w].lo, b.r[w].lo), std::min(a.r[w].hi, b.r[w].hi)};
    }
    out.push_back(std::move(c));
  }
  return out;
}

// The cells of the disjoint cubes `pieces` outside every cube of `cubes`, as disjoint cubes.
std::vector<Cube> outside(std::vector<Cube> pieces, const std::vector<Cube>& cubes) {
  for (const Cube& c : cubes) {
    std::vector<Cube> next;
    for (const Cube& piece : pieces) {
      for (Cube& s : sharp(piece, c)) {
        next.push_back(std::move(s));
      }
    }
    pieces = std::move(next);
  }
  return pieces;
}

// Splits `on` into disjoint cubes, then refines them so that every piece ("atom") lies either
// inside or outside each prime: then "prime p covers atom e" is simply contains(p, e).
std::vector<Cube> atoms_of(const std::vector<Cube>& on, const std::vector<Cube>& primes,
                           std::size_t max_atoms) {
  std::vector<Cube> atoms;
  for (const Cube& c : on) {
    const std::vector<Cube> frag = outside(std::vector<Cube>{c}, atoms);
    atoms.insert(atoms.end(), frag.begin(), frag.end());
  }
  for (const Cube& p : primes) {
    if (atoms.size() > max_atoms) {
      break;  // coarser atoms: still coverable, maybe less minimal
    }
    std::vector<Cube> next;
    for (const Cube& e : atoms) {
      if (!intersects(e, p) || contains(p, e)) {
        next.push_back(e);
        continue;
      }
      next.push_back(intersection(e, p));
      for (Cube& s : sharp(e, p)) {
        next.push_back(std::move(s));
      }
    }
    atoms = std::move(next);
  }
  return atoms;
}

// Grows c one cell at a time, variable by variable (in `order`), as long as it meets no cube of
// `off`: the result is a prime (no single-cell growth is possible in any variable, and growing
// other variables only adds obstacles).
Cube expand(const Cube& c, const std::vector<Cube>& off, const std::vector<std::size_t>& order,
            const CubeSpace& space) {
  Cube x = c;
  // Does some OFF cube meet x with variable v narrowed to the single cell `cell`?
  auto blocked = [&](std::size_t v, std::uint16_t cell) {
    return std::any_of(off.begin(), off.end(), [&](const Cube& o) {
      if (cell < o.r[v].lo || cell > o.r[v].hi) {
        return false;
      }
      for (std::size_t w = 0; w < x.r.size(); ++w) {
        if (w != v && (o.r[w].hi < x.r[w].lo || x.r[w].hi < o.r[w].lo)) {
          return false;
        }
      }
      return true;
    });
  };
  for (std::size_t v : order) {
    while (x.r[v].lo > 0 && !blocked(v, static_cast<std::uint16_t>(x.r[v].lo - 1))) {
      --x.r[v].lo;
    }
    while (x.r[v].hi + 1U < space.cells(v) &&
           !blocked(v, static_cast<std::uint16_t>(x.r[v].hi + 1))) {
      ++x.r[v].hi;
    }
  }
  return x;
}

// The cells outside every cube of `cubes`, as disjoint cubes.
std::vector<Cube> complement(const CubeSpace& space, const std::vector<Cube>& cubes) {
  return outside(std::vector<Cube>{space.universe()}, cubes);
}

// When consensus stopped early: make every candidate prime by expansion against OFF, and add
// the expansions of every ON cube in two variable orders, so that the cover has good material.
std::vector<Cube> expanded_candidates(const CubeSpace& space, const std::vector<Cube>& partial,
                                      const std::vector<Cube>& on, const std::vector<Cube>& off) {
  std::vector<std::size_t> forward(space.vars());
  for (std::size_t v = 0; v < forward.size(); ++v) {
    forward[v] = v;
  }
  const std::vector<std::size_t> backward(forward.rbegin(), forward.rend());
  CubeList list;
  for (const Cube& c : on) {
    list.insert(expand(c, off, forward, space));
    list.insert(expand(c, off, backward, space));
  }
  for (const Cube& c : partial) {
    list.insert(expand(c, off, forward, space));
  }
  return list.live_cubes();
}

}  // namespace

std::size_t cube_cost(const CubeSpace& space, const Cube& c) {
  const std::size_t l = space.literals(c);
  return l + (l > 1 ? 1 : 0);
}

std::vector<Cube> cubes_of(const CubeSpace& space, const std::vector<Term>& terms) {
  std::vector<Cube> out;
  for (const Term& t : terms) {
    if (auto c = space.cube(t)) {
      out.push_back(std::move(*c));
    }
  }
  return out;
}

std::vector<Cube> prime_implicants(const CubeSpace& space, std::vector<Cube> cubes,
                                   std::size_t max_primes, bool* truncated) {
  // Big cubes first: they absorb small ones before any consensus is tried on them.
  std::stable_sort(cubes.begin(), cubes.end(),
                   [&](const Cube& a, const Cube& b) { return space.volume(a) > space.volume(b); });
  CubeList list;
  for (const Cube& c : cubes) {
    list.insert(c);
  }
  bool cut = false;
  // Invariant: every pair of cubes before position i has been combined.
  for (std::size_t i = 0; i < list.size() && !cut; ++i) {
    list.compact(i);
    if (i >= list.size()) {
      break;
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (!list.live(i)) {
        break;
      }
      if (!list.live(j)) {
        continue;
      }
      for (const Cube& c : consensus(list[i], list[j])) {
        list.insert(c);
      }
      if (list.live_count() > max_primes) {
        cut = true;
        break;
      }
    }
  }
  if (truncated != nullptr) {
    *truncated = cut;
  }
  std::vector<Cube> primes = list.live_cubes();
  std::sort(primes.begin(), primes.end(), [&](const Cube& a, const Cube& b) {
    const auto la = space.literals(a);
    const auto lb = space.literals(b);
    return la != lb ? la < lb : a < b;
  });
  return primes;
}

std::vector<Cube> minimize(const CubeSpace& space, const std::vector<Cube>& on,
                           const std::vector<Cube>& dc, const MinimizeOptions& options,
                           MinimizeStats* stats, const std::vector<Cube>* off) {
  MinimizeStats local;
  MinimizeStats& st = stats != nullptr ? *stats : local;
  st = {};
  if (on.empty()) {
    st.exact = true;
    return {};
  }
  std::vector<Cube> all = on;
  all.insert(all.end(), dc.begin(), dc.end());
  std::vector<Cube> primes =
      prime_implicants(space, std::move(all), options.max_primes, &st.primes_truncated);
  if (st.primes_truncated) {
    std::vector<Cube> computed_off;
    if (off == nullptr) {
      std::vector<Cube> both = on;
      both.insert(both.end(), dc.begin(), dc.end());
      computed_off = complement(space, both);
    }
    primes = expanded_candidates(space, primes, on, off != nullptr ? *off : computed_off);
    std::sort(primes.begin(), primes.end(), [&](const Cube& a, const Cube& b) {
      const auto la = space.literals(a);
      const auto lb = space.literals(b);
      return la != lb ? la < lb : a < b;
    });
  }
  st.primes = primes.size();
  const std::vector<Cube> atoms = atoms_of(on, primes, options.max_atoms);
  st.atoms = atoms.size();
  bool exact = false;
  const std::vector<std::size_t> pick = choose_cover(space, primes, atoms, options, exact);
  st.exact = exact && !st.primes_truncated;
  std::vector<Cube> cover;
  cover.reserve(pick.size());
  for (std::size_t p : pick) {
    cover.push_back(primes[p]);
  }
  return cover;
}

Sop minimize(const CubeSpace& space, const Sop& on, const std::vector<Sop>& dc,
             const MinimizeOptions& options, MinimizeStats* stats) {
  std::vector<Cube> dc_cubes;
  for (const Sop& s : dc) {
    for (Cube& c : cubes_of(space, s.terms)) {
      dc_cubes.push_back(std::move(c));
    }
  }
  Sop out;
  out.label = on.label;
  for (const Cube& c : minimize(space, cubes_of(space, on.terms), dc_cubes, options, stats)) {
    out.terms.push_back(space.term(c));
  }
  return out;
}

}  // namespace btdmp::learn
