// Tree -> equations and the cell/box view of threshold products.
#include <catch2/catch.hpp>

#include "btdmp/learn/sop.hpp"

using namespace btdmp::learn;

namespace {

// x <= 2.5 ? A : (y <= 0.5 ? B : A), built by hand.
DecisionTree hand_tree() {
  DecisionTree t;
  t.features = {"x", "y"};
  t.classes = {"A", "B"};
  CartNode root;
  root.feature = 0;
  root.threshold = 2.5;
  root.left = 1;
  root.right = 2;
  CartNode a_leaf;
  a_leaf.counts = {3, 0};
  CartNode inner;
  inner.feature = 1;
  inner.threshold = 0.5;
  inner.left = 3;
  inner.right = 4;
  CartNode b_leaf;
  b_leaf.counts = {0, 2};
  CartNode a2_leaf;
  a2_leaf.counts = {1, 0};
  t.nodes = {root, a_leaf, inner, b_leaf, a2_leaf};
  return t;
}

Literal le(std::size_t f, double t) {
  return {f, CompareOp::LessEq, t};
}
Literal gt(std::size_t f, double t) {
  return {f, CompareOp::Greater, t};
}

}  // namespace

TEST_CASE("one SOP per class: left = x <= t, path = AND, leaves = OR", "[sop]") {
  const std::vector<Sop> sops = tree_to_sop(hand_tree());
  REQUIRE(sops.size() == 2);
  CHECK(sops[0].label == "A");
  REQUIRE(sops[0].terms.size() == 2);
  CHECK(sops[0].terms[0] == Term{le(0, 2.5)});
  CHECK(sops[0].terms[1] == (Term{gt(0, 2.5), gt(1, 0.5)}));
  CHECK(sops[1].label == "B");
  REQUIRE(sops[1].terms.size() == 1);
  CHECK(sops[1].terms[0] == (Term{gt(0, 2.5), le(1, 0.5)}));
  const double p[2] = {3, 1};
  const double q[2] = {3, 0};
  CHECK(sops[0].holds(p));
  CHECK_FALSE(sops[0].holds(q));
  CHECK(sops[1].holds(q));
  CHECK(sops[0].literal_count() == 3);
}

TEST_CASE("contradictory products are empty boxes, implied literals collapse", "[sop]") {
  const CubeSpace s({"x", "b"}, {{3, 1}, {0.5}}, {false, true});
  REQUIRE(s.vars() == 2);
  CHECK(s.cuts(0) == std::vector<double>{1, 3});
  CHECK(s.cells(0) == 3);
  CHECK(s.literal_count() == 3);
  CHECK_FALSE(s.cube({le(0, 1), gt(0, 3)}).has_value());  // x <= 1 and x > 3
  const auto implied = s.cube({le(0, 1), le(0, 3)});
  REQUIRE(implied.has_value());
  CHECK(*implied == *s.cube({le(0, 1)}));
  CHECK(s.term(*implied) == Term{le(0, 1)});
  const auto band = s.cube({gt(0, 1), le(0, 3), gt(1, 0.5)});
  REQUIRE(band.has_value());
  CHECK(band->r[0] == CellRange{1, 1});
  CHECK(s.literals(*band) == 3);
  CHECK(s.to_string(s.term(*band)) == "x > 1 & x <= 3 & b");
  CHECK(s.to_string(Term{le(1, 0.5)}) == "!b");
  CHECK(s.to_string(Term{}) == "true");
  CHECK(s.to_string(Sop{"k", {}}) == "false");
  CHECK(s.to_string(Sop{"k", {{le(0, 1), gt(1, 0.5)}, {gt(0, 3)}}}) == "(x <= 1 & b) | x > 3");
  CHECK_THROWS_AS(s.cube({le(0, 2)}), std::invalid_argument);  // 2 is not a cut
}

TEST_CASE("cells and their representatives", "[sop]") {
  const CubeSpace s({"x", "b"}, {{1, 3}, {0.5}}, {false, true});
  CHECK(s.cell_of(0, 0.5) == 0);
  CHECK(s.cell_of(0, 1.0) == 0);  // x <= 1 is cell 0
  CHECK(s.cell_of(0, 1.5) == 1);
  CHECK(s.cell_of(0, 3.0) == 1);
  CHECK(s.cell_of(0, 7.0) == 2);
  for (std::size_t c = 0; c < 3; ++c) {
    CHECK(s.cell_of(0, s.representative(0, c)) == c);
  }
  CHECK(s.representative(1, 0) == 0.0);  // binary features: 0 and 1
  CHECK(s.representative(1, 1) == 1.0);
}

TEST_CASE("sharp: a minus b as disjoint boxes", "[sop]") {
  const CubeSpace s({"x", "y"}, {{1, 2}, {1, 2}}, {false, false});
  const Cube all = s.universe();
  const Cube centre{{{1, 1}, {1, 1}}};
  const std::vector<Cube> ring = sharp(all, centre);
  // Check cell by cell: every cell but the centre is in exactly one piece.
  for (std::uint16_t i = 0; i < 3; ++i) {
    for (std::uint16_t j = 0; j < 3; ++j) {
      const Cube cell{{{i, i}, {j, j}}};
      int in = 0;
      for (const Cube& p : ring) {
        in += contains(p, cell) ? 1 : 0;
      }
      CHECK(in == (i == 1 && j == 1 ? 0 : 1));
    }
  }
  CHECK(sharp(centre, all).empty());
  const Cube corner{{{0, 0}, {0, 0}}};
  CHECK(sharp(corner, centre) == std::vector<Cube>{corner});  // disjoint: unchanged
  CHECK(intersection(all, centre) == centre);
  CHECK_FALSE(intersects(corner, centre));
}
