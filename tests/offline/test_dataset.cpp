// Dataset D: the CSV reader, the checks on bad input, conflicts, and how learning treats them.
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "btdmp/learn/bt_eval.hpp"
#include "btdmp/learn/bt_learn.hpp"
#include "btdmp/learn/dataset.hpp"

using namespace btdmp::learn;

namespace {

Dataset parse(const std::string& csv, const std::string& label = "action",
              std::vector<std::string> features = {}) {
  std::istringstream in(csv);
  CsvOptions o;
  o.label = label;
  o.features = std::move(features);
  return read_dataset_csv(in, o, "test.csv");
}

std::string numbered(const char* prefix, int i) {  // (GCC 12 -Wrestrict misfires on "f" + s)
  std::string s = prefix;
  s += std::to_string(i);
  return s;
}

// The message of the DatasetError `f` throws (fails the test when it does not throw one).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const DatasetError& e) {
    return e.what();
  }
  FAIL("no DatasetError thrown");
  return {};
}

}  // namespace

TEST_CASE("CSV: header, numeric and binary columns, label column anywhere", "[dataset]") {
  const Dataset d = parse("S0,action,x\n1,scoop,0.25\n0,place,3\n\n0,GOAL,-1e-3\n");
  REQUIRE(d.features == std::vector<std::string>{"S0", "x"});
  REQUIRE(d.size() == 3);
  CHECK(d.rows[0] == std::vector<double>{1, 0.25});
  CHECK(d.rows[1] == std::vector<double>{0, 3});
  CHECK(d.rows[2] == std::vector<double>{0, -0.001});
  CHECK(d.labels == std::vector<std::string>{"scoop", "place", "GOAL"});
  CHECK(is_binary_feature(d, 0));
  CHECK_FALSE(is_binary_feature(d, 1));
  CHECK(class_labels(d) == std::vector<std::string>{"GOAL", "place", "scoop"});
}

TEST_CASE("CSV: --features picks and orders columns", "[dataset]") {
  const Dataset d = parse("a,b,c,action\n1,2,3,x\n4,5,6,y\n", "action", {"c", "a"});
  REQUIRE(d.features == std::vector<std::string>{"c", "a"});
  CHECK(d.rows[0] == std::vector<double>{3, 1});
  CHECK(d.rows[1] == std::vector<double>{6, 4});
}

TEST_CASE("CSV: a non-numeric column is one-hot encoded, values sorted", "[dataset]") {
  const Dataset d = parse("colour,n,action\nred,1,x\nblue,2,y\n\"red\",3,x\n");
  REQUIRE(d.features == std::vector<std::string>{"colour=blue", "colour=red", "n"});
  CHECK(d.rows[0] == std::vector<double>{0, 1, 1});
  CHECK(d.rows[1] == std::vector<double>{1, 0, 2});
  CHECK(d.rows[2] == std::vector<double>{0, 1, 3});
}

TEST_CASE("CSV: quoted fields keep commas and doubled quotes", "[dataset]") {
  const Dataset d = parse("a,action\n1,\"pick, then \"\"place\"\"\"\n0,x\n");
  CHECK(d.labels[0] == "pick, then \"place\"");
}

TEST_CASE("bad input: each is a clear error", "[dataset][bad-input]") {
  CHECK_THAT(error_of([] { parse(""); }), Catch::Contains("no header"));
  CHECK_THAT(error_of([] { parse("a,action\n"); }), Catch::Contains("dataset is empty"));
  CHECK_THAT(error_of([] { parse("a,b\n1,2\n", "action"); }),
             Catch::Contains("label column 'action' not in the header (columns: a, b)"));
  CHECK_THAT(error_of([] {
               parse("a,action\n1,x\n", "action", {"a", "zz"});
             }),
             Catch::Contains("feature column 'zz' not in the header"));
  CHECK_THAT(error_of([] { parse("a,action\n1,x\n", "action", {"action"}); }),
             Catch::Contains("feature 'action' is the label column"));
  CHECK_THAT(error_of([] { parse("a,action\n1,x\n1,2,y\n"); }),
             Catch::Contains("test.csv:3: 3 fields, the header has 2"));
  CHECK_THAT(error_of([] { parse("a,action\n,x\n"); }), Catch::Contains("column 'a' is empty"));
  CHECK_THAT(error_of([] { parse("a,action\n1,\n"); }), Catch::Contains("empty label"));
  CHECK_THAT(error_of([] { parse("a,action\nnan,x\n"); }), Catch::Contains("not finite"));
  CHECK_THAT(error_of([] { parse("a,action\ninf,x\n"); }), Catch::Contains("not finite"));
  CHECK_THAT(error_of([] { parse("a,action\n1,\"x\n"); }), Catch::Contains("unterminated"));
  CHECK_THAT(error_of([] { parse("a,action\n1,GOAL\n0,GOAL\n"); }),
             Catch::Contains("no action to learn"));
  CHECK_THAT(error_of([] {
               load_dataset_csv("/nonexistent/d.csv", {"action", {}, "GOAL"});
             }),
             Catch::Contains("cannot open dataset '/nonexistent/d.csv'"));
}

TEST_CASE("bad input: more than 64 features is an error naming the limit", "[dataset][bad-input]") {
  std::string header;
  std::string row;
  for (int i = 0; i < 65; ++i) {
    header += numbered("f", i) + ",";
    row += "1,";
  }
  const std::string csv = header + "action\n" + row + "x\n";
  CHECK_THAT(error_of([&] { parse(csv); }), Catch::Contains("65 features; at most 64"));
  // 64 are fine: choose 64 of the 65 with --features.
  std::vector<std::string> pick;
  pick.reserve(64);
  for (int i = 0; i < 64; ++i) {
    pick.push_back(numbered("f", i));
  }
  CHECK(parse(csv, "action", pick).features.size() == 64);
}

TEST_CASE("bad input: a Dataset built in code is checked too", "[dataset][bad-input]") {
  Dataset d;
  CHECK_THAT(error_of([&] { validate(d); }), Catch::Contains("dataset is empty"));
  CHECK_THAT(error_of([&] { learn_bt(d); }), Catch::Contains("dataset is empty"));
  d.features = {"a", "a"};
  d.add_row({1, 0}, "x");
  CHECK_THAT(error_of([&] { validate(d); }), Catch::Contains("feature 'a' appears twice"));
  d.features = {"a"};
  CHECK_THAT(error_of([&] { validate(d); }), Catch::Contains("row 0 has 2 values for 1 features"));
  CHECK_THAT(error_of([&] { d.feature_index("nope"); }), Catch::Contains("unknown feature 'nope'"));
}

TEST_CASE("a single class is learned as one unconditional action", "[dataset][bad-input]") {
  const Dataset d = parse("a,b,action\n0,0,wave\n1,0,wave\n1,1,wave\n");
  const BtLearnResult r = learn_bt(d);
  REQUIRE(r.tree.kind == BtKind::ReactiveFallback);
  REQUIRE(r.tree.children.size() == 1);
  CHECK(r.tree.children[0].kind == BtKind::Action);
  CHECK(r.tree.children[0].action == "wave");
  CHECK(r.report.accuracy == 1.0);
  CHECK(r.report.bt_nodes == 2);
}

TEST_CASE("conflicting rows are reported and resolved by majority", "[dataset][bad-input]") {
  // Rows 1, 2, 4 share a state with labels b, b, a; rows 3, 5 share one with a tie (a, c).
  const Dataset d = parse(
      "p,q,action\n"
      "0,0,a\n"
      "1,0,b\n"
      "1,0,b\n"
      "0,1,a\n"
      "1,0,a\n"
      "0,1,c\n");
  const std::vector<Conflict> conflicts = find_conflicts(d);
  REQUIRE(conflicts.size() == 2);
  CHECK(conflicts[0].rows == std::vector<std::size_t>{1, 2, 4});
  CHECK(conflicts[0].counts == std::map<std::string, std::size_t>{{"a", 1}, {"b", 2}});
  CHECK(conflicts[0].resolved == "b");
  CHECK(conflicts[1].rows == std::vector<std::size_t>{3, 5});
  CHECK(conflicts[1].resolved == "a");  // tie: the first label in class order

  const BtLearnResult r = learn_bt(d);
  CHECK(r.report.conflicts.size() == 2);
  // The tree follows the majorities: rows 4 (a, outvoted by b) and 5 (c, tie lost to a) differ.
  const BtEvaluator eval(r.tree, d.features);
  CHECK(eval.label(d.rows[0].data(), d.goal_label) == "a");
  CHECK(eval.label(d.rows[1].data(), d.goal_label) == "b");
  CHECK(eval.label(d.rows[3].data(), d.goal_label) == "a");
  CHECK(r.report.accuracy == Approx(4.0 / 6.0));
}

TEST_CASE("write_dataset_csv and read_dataset_csv round-trip exactly", "[dataset]") {
  Dataset d;
  d.features = {"x", "b"};
  d.add_row({0.1 + 0.2, 1}, "go");
  d.add_row({-3.5e-7, 0}, "GOAL");
  std::ostringstream out;
  write_dataset_csv(out, d, "label");
  std::istringstream in(out.str());
  CsvOptions o;
  o.label = "label";
  const Dataset back = read_dataset_csv(in, o);
  CHECK(back.features == d.features);
  CHECK(back.rows == d.rows);
  CHECK(back.labels == d.labels);
}
