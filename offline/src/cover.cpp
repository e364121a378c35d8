// The covering step of the minimisation (cover.hpp): essential primes, then branch and bound or
// greedy over what is left.
#include "cover.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace btdmp::learn {
namespace {

// The covering problem over atoms: choose primes so that every atom is in one of them.
class CoverProblem {
 public:
  CoverProblem(const CubeSpace& space, const std::vector<Cube>& primes,
               const std::vector<Cube>& atoms) {
    weight_.reserve(primes.size());
    for (const Cube& p : primes) {
      weight_.push_back(cube_cost(space, p) * 1024 + 1);
    }
    for (const Cube& a : atoms) {
      std::vector<std::size_t> by;
      for (std::size_t p = 0; p < primes.size(); ++p) {
        if (contains(primes[p], a)) {
          by.push_back(p);
        }
      }
      if (by.empty()) {
        throw std::logic_error("minimize: an ON region lies in no prime");
      }
      covered_by_.push_back(std::move(by));
      volume_.push_back(space.volume(a));
    }
  }

  std::vector<std::size_t> solve(const MinimizeOptions& options, bool& exact) {
    std::vector<bool> chosen(weight_.size(), false);
    std::vector<bool> done(covered_by_.size(), false);
    // Essential primes: the only cover of some atom.
    for (std::size_t e = 0; e < covered_by_.size(); ++e) {
      if (covered_by_[e].size() == 1) {
        chosen[covered_by_[e][0]] = true;
      }
    }
    mark_covered(chosen, done);
    std::vector<std::size_t> rest_atoms;
    std::vector<std::size_t> rest_primes;
    reduce(done, rest_atoms, rest_primes);

    std::vector<std::size_t> pick;
    exact = true;
    if (!rest_atoms.empty()) {
      if (rest_primes.size() <= std::min<std::size_t>(options.exact_max_primes, 64)) {
        pick = branch_and_bound(rest_atoms, rest_primes, options.exact_max_nodes, exact);
      } else {
        pick = greedy(rest_atoms, rest_primes);
        exact = false;
      }
    }
    for (std::size_t p : pick) {
      chosen[p] = true;
    }
    std::vector<std::size_t> out;
    for (std::size_t p = 0; p < chosen.size(); ++p) {
      if (chosen[p]) {
        out.push_back(p);
      }
    }
    return out;
  }

 private:
  void mark_covered(const std::vector<bool>& chosen, std::vector<bool>& done) const {
    for (std::size_t e = 0; e < covered_by_.size(); ++e) {
      for (std::size_t p : covered_by_[e]) {
        done[e] = done[e] || chosen[p];
      }
    }
  }

  // Atoms still to cover (one per distinct set of covering primes, dropping atoms whose set
  // contains another's: covering the smaller set covers them too) and the primes that matter.
  void reduce(const std::vector<bool>& done, std::vector<std::size_t>& atoms,
              std::vector<std::size_t>& primes) const {
    std::vector<std::size_t> open;
    for (std::size_t e = 0; e < covered_by_.size(); ++e) {
      if (!done[e]) {
        open.push_back(e);
      }
    }
    std::sort(open.begin(), open.end(), [&](std::size_t a, std::size_t b) {
      return covered_by_[a].size() != covered_by_[b].size()
                 ? covered_by_[a].size() < covered_by_[b].size()
                 : a < b;
    });
    for (std::size_t e : open) {
      const bool implied = std::any_of(atoms.begin(), atoms.end(), [&](std::size_t k) {
        return std::includes(covered_by_[e].begin(), covered_by_[e].end(), covered_by_[k].begin(),
                             covered_by_[k].end());
      });
      if (!implied) {
        atoms.push_back(e);
      }
    }
    std::vector<bool> used(weight_.size(), false);
    for (std::size_t e : atoms) {
      for (std::size_t p : covered_by_[e]) {
        used[p] = true;
      }
    }
    for (std::size_t p = 0; p < used.size(); ++p) {
      if (used[p]) {
        primes.push_back(p);
      }
    }
  }

  std::vector<std::size_t> greedy(const std::vector<std::size_t>& atoms,
                                  const std::vector<std::size_t>& primes) const {
    std::vector<bool> done(covered_by_.size(), true);
    for (std::size_t e : atoms) {
      done[e] = false;
    }
    std::vector<std::size_t> pick;
    for (;;) {
      double best_score = 0.0;
      std::size_t best = primes.size();
      for (std::size_t i = 0; i < primes.size(); ++i) {
        double gain = 0.0;
        for (std::size_t e : atoms) {
          if (!done[e] && covers(primes[i], e)) {
            gain += volume_[e];
          }
        }
        const double score = gain / static_cast<double>(weight_[primes[i]]);
        if (score > best_score) {
          best_score = score;
          best = i;
        }
      }
      if (best == primes.size()) {
        break;
      }
      pick.push_back(primes[best]);
      for (std::size_t e : atoms) {
        done[e] = done[e] || covers(primes[best], e);
      }
    }
    // Drop picks that the others make redundant, most expensive first.
    std::vector<std::size_t> order = pick;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return weight_[a] > weight_[b]; });
    for (std::size_t p : order) {
      const bool needed = std::any_of(atoms.begin(), atoms.end(), [&](std::size_t e) {
        if (!covers(p, e)) {
          return false;
        }
        return std::none_of(pick.begin(), pick.end(),
                            [&](std::size_t q) { return q != p && covers(q, e); });
      });
      if (!needed) {
        pick.erase(std::find(pick.begin(), pick.end(), p));
      }
    }
    return pick;
  }

  bool covers(std::size_t prime, std::size_t atom) const {
    return std::binary_search(covered_by_[atom].begin(), covered_by_[atom].end(), prime);
  }

  // Exact minimum-weight cover; primes are bit positions of 64-bit masks.
  std::vector<std::size_t> branch_and_bound(const std::vector<std::size_t>& atoms,
                                            const std::vector<std::size_t>& primes,
                                            std::size_t max_nodes, bool& exact) const {
    Search s;
    s.w.reserve(primes.size());
    for (std::size_t p : primes) {
      s.w.push_back(weight_[p]);
    }
    for (std::size_t e : atoms) {
      std::uint64_t m = 0;
      for (std::size_t i = 0; i < primes.size(); ++i) {
        if (covers(primes[i], e)) {
          m |= std::uint64_t{1} << i;
        }
      }
      s.masks.push_back(m);
    }
    s.max_nodes = max_nodes;
    // The greedy cover is the first incumbent.
    for (std::size_t p : greedy(atoms, primes)) {
      const auto i =
          static_cast<std::size_t>(std::find(primes.begin(), primes.end(), p) - primes.begin());
      s.best_mask |= std::uint64_t{1} << i;
      s.best_cost += s.w[i];
    }
    s.dfs(0, 0);
    exact = !s.aborted;
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < primes.size(); ++i) {
      if (s.best_mask >> i & 1U) {
        out.push_back(primes[i]);
      }
    }
    return out;
  }

  struct Search {
    std::vector<std::uint64_t> masks;  // per atom: the primes covering it
    std::vector<std::size_t> w;
    std::uint64_t best_mask = 0;
    std::size_t best_cost = 0;
    std::size_t nodes = 0;
    std::size_t max_nodes = 0;
    bool aborted = false;

    std::size_t min_weight(std::uint64_t m) const {
      std::size_t best = std::numeric_limits<std::size_t>::max();
      for (; m != 0; m &= m - 1) {
        best = std::min(best, w[static_cast<std::size_t>(std::countr_zero(m))]);
      }
      return best;
    }

    void dfs(std::uint64_t chosen, std::size_t cost) {
      if (++nodes > max_nodes) {
        aborted = true;
        return;
      }
      // Lower bound: atoms whose covering sets are pairwise disjoint each need their own prime.
      std::uint64_t used = 0;
      std::size_t bound = 0;
      std::size_t branch_atom = masks.size();
      int fewest = 65;
      for (std::size_t e = 0; e < masks.size(); ++e) {
        if (masks[e] & chosen) {
          continue;
        }
        const int k = std::popcount(masks[e]);
        if (k < fewest) {
          fewest = k;
          branch_atom = e;
        }
        if ((masks[e] & used) == 0) {
          used |= masks[e];
          bound += min_weight(masks[e]);
        }
      }
      if (branch_atom == masks.size()) {
        if (cost < best_cost) {
          best_cost = cost;
          best_mask = chosen;
        }
        return;
      }
      if (cost + bound >= best_cost) {
        return;
      }
      std::vector<std::size_t> options;
      for (std::uint64_t m = masks[branch_atom]; m != 0; m &= m - 1) {
        options.push_back(static_cast<std::size_t>(std::countr_zero(m)));
      }
      std::stable_sort(options.begin(), options.end(),
                       [&](std::size_t a, std::size_t b) { return w[a] < w[b]; });
      for (std::size_t i : options) {
        dfs(chosen | std::uint64_t{1} << i, cost + w[i]);
        if (aborted) {
          return;
        }
      }
    }
  };

  std::vector<std::size_t> weight_;
  std::vector<std::vector<std::size_t>> covered_by_;  // per atom, ascending prime indices
  std::vector<double> volume_;
};

}  // namespace

std::vector<std::size_t> choose_cover(const CubeSpace& space, const std::vector<Cube>& primes,
                                      const std::vector<Cube>& atoms,
                                      const MinimizeOptions& options, bool& exact) {
  CoverProblem problem(space, primes, atoms);
  return problem.solve(options, exact);
}

}  // namespace btdmp::learn
