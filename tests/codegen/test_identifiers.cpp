// The index names the generated header declares (NAME_feature::..., NAME_action::...,
// NAME_dmp::...) are C++ identifiers for any model name: keywords, alternative tokens, reserved
// spellings and names whose collision suffix is itself an earlier name. The header is compiled
// here with the build's compiler (-Werror); a string check alone would not show that it builds.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "btdmp/gen/tables.hpp"
#include "codegen_fixtures.hpp"

namespace {

using namespace btdmp;

void rename_in_tree(learn::BtNode& n, const std::string& from, const std::string& to) {
  if (n.kind == learn::BtKind::Condition && n.feature == from) n.feature = to;
  if (n.kind == learn::BtKind::Action && n.action == from) n.action = to;
  for (learn::BtNode& c : n.children) rename_in_tree(c, from, to);
}

// hand_model() with hostile names: features a, b, x become template, b__3, private and six more
// follow; actions A0, A1 become or, not; DMPs d0, d1 become bitand, "--".
learn::LearnedModel hostile_model() {
  learn::LearnedModel m = test::hand_model();
  rename_in_tree(*m.bt, "a", "template");
  rename_in_tree(*m.bt, "b", "b__3");
  rename_in_tree(*m.bt, "x", "private");
  m.features = {"template", "b__3", "b_", "b-", "private", "__", "_Upper", "and", "xor_eq", "3d"};
  rename_in_tree(*m.bt, "A0", "or");
  rename_in_tree(*m.bt, "A1", "not");
  m.actions[0].id = "or";
  m.actions[1].id = "not";
  m.dmps[0].id = "bitand";
  m.dmps[1].id = "--";
  m.actions[0].dmps = {"bitand"};
  m.actions[1].dmps = {"--", "bitand"};
  return m;
}

// The compiler's exit status and output for one translation unit.
int compile(const std::string& source, const std::string& dir, std::string& output) {
  const std::string cmd = std::string(BTDMP_CODEGEN_CXX) +
                          " -std=c++20 -Wall -Wextra -Werror -fsyntax-only -I" +
                          BTDMP_CODEGEN_RUNTIME_INCLUDE + " -I" + dir + " " + source + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  for (std::size_t n = 0; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) output.append(buf, n);
  return pclose(p);
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

}  // namespace

TEST_CASE("generated: index names are distinct, unreserved C++ identifiers that compile") {
  const gen::GeneratedFiles f = gen::write_tables(gen::flatten(hostile_model()), "hostile");

  // No identifier holds "__" or starts with '_' (reserved before an uppercase letter, and at
  // global scope before anything).
  const std::regex decl("inline constexpr std::uint16_t ([^ ]+) = ");
  int declared = 0;
  for (std::sregex_iterator it(f.header.begin(), f.header.end(), decl), end; it != end; ++it) {
    const std::string id = (*it)[1];
    INFO(id);
    CHECK(id.find("__") == std::string::npos);
    CHECK(id[0] != '_');
    ++declared;
  }
  CHECK(declared >= 10 + 2 + 2);

  const std::string dir = std::string(BTDMP_CODEGEN_SCRATCH) + "/identifiers";
  std::filesystem::create_directories(dir);
  write_file(dir + "/hostile_model.hpp", f.header);
  write_file(dir + "/hostile_model.cpp", f.source);
  // The names worked out by hand from the rules (docs/codegen.md): '_' runs collapse, a leading
  // '_' or digit gets an 'n', a keyword a '_', a taken name "_<index>" until it is free.
  write_file(dir + "/use.cpp", R"(#include "hostile_model.hpp"
static_assert(hostile_feature::template_ == 0);
static_assert(hostile_feature::b_3 == 1);     // "b__3"
static_assert(hostile_feature::b_ == 2);      // "b_"
static_assert(hostile_feature::b_3_3 == 3);   // "b-": b_ and b_3 are taken
static_assert(hostile_feature::private_ == 4);
static_assert(hostile_feature::n_ == 5);      // "__"
static_assert(hostile_feature::n_Upper == 6);
static_assert(hostile_feature::and_ == 7);
static_assert(hostile_feature::xor_eq_ == 8);
static_assert(hostile_feature::n3d == 9);
static_assert(hostile_action::or_ == 0);
static_assert(hostile_action::not_ == 1);
static_assert(hostile_dmp::bitand_ == 0);
static_assert(hostile_dmp::n_ == 1);          // "--"
int main() { return 0; }
)");
  for (const char* tu : {"/use.cpp", "/hostile_model.cpp"}) {
    std::string output;
    const int status = compile(dir + tu, dir, output);
    INFO(tu << ":\n" << output);
    CHECK(status == 0);
  }
}
