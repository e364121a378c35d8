// The runtime guards (per-feature debounce, repeat limit) through model.json, flatten, the
// model hash and the generated source (docs/controller.md, "Debounce and the no-progress fault").
#include <cstring>

#include <catch2/catch.hpp>

#include "btdmp/gen/tables.hpp"
#include "codegen_fixtures.hpp"

using namespace btdmp;

namespace {

learn::LearnedModel guarded_model() {
  learn::LearnedModel m = test::hand_model();  // features a, b, x
  m.runtime.debounce_us = {{"x", 40'000}, {"a", 2'500}};
  m.runtime.max_repeats = 3;
  return m;
}

std::string error_of(const nlohmann::json& j) {
  try {
    learn::model_from_json(j, "m.json");
  } catch (const learn::ModelFileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("guards: model.json round trip, and a file without them loads with them off") {
  const learn::LearnedModel m = guarded_model();
  const nlohmann::json j = learn::model_to_json(m);
  CHECK(j["runtime"]["debounce_us"]["x"] == 40'000);
  CHECK(j["runtime"]["debounce_us"]["a"] == 2'500);
  CHECK(j["runtime"]["max_repeats"] == 3);
  const learn::LearnedModel back = learn::model_from_json(j);
  CHECK(back.runtime == m.runtime);

  // Old files have no "runtime": they load, guards off, and are written back without one.
  nlohmann::json old = j;
  old.erase("runtime");
  const learn::LearnedModel plain = learn::model_from_json(old);
  CHECK(plain.runtime.debounce_us.empty());
  CHECK(plain.runtime.max_repeats == 0);
  CHECK_FALSE(learn::model_to_json(plain).contains("runtime"));
  // Each key is optional on its own.
  nlohmann::json only_repeats = old;
  only_repeats["runtime"] = {{"max_repeats", 7}};
  CHECK(learn::model_from_json(only_repeats).runtime.max_repeats == 7);
}

TEST_CASE("guards: bad values are refused with the JSON path") {
  nlohmann::json j = learn::model_to_json(guarded_model());
  nlohmann::json bad = j;
  bad["runtime"]["debounce_us"]["nope"] = 10;
  CHECK(error_of(bad) == "m.json: runtime.debounce_us: unknown feature 'nope'");
  bad = j;
  bad["runtime"]["debounce_us"]["x"] = rt::kMaxDebounceUs + 1;
  CHECK(error_of(bad) ==
        "m.json: runtime.debounce_us.x: debounce 10000001 us above the limit "
        "10000000 us");
  bad = j;
  bad["runtime"]["debounce_us"]["x"] = -1;
  CHECK(error_of(bad) == "m.json: runtime.debounce_us.x: expected a non-negative integer");
  bad = j;
  bad["runtime"]["max_repeats"] = 70000;
  CHECK(error_of(bad) == "m.json: runtime.max_repeats: above 65535");
  bad = j;
  bad["runtime"] = 3;
  CHECK(error_of(bad) == "m.json: runtime: expected an object");
}

TEST_CASE("guards: flatten puts the debounce at each feature's index, the runtime reads it") {
  const gen::Tables t = gen::flatten(guarded_model());
  CHECK(t.debounce_us == std::vector<std::uint32_t>{2'500, 0, 40'000});  // a, b, x
  CHECK(t.max_repeats == 3);
  const gen::RuntimeTables rt_tables(t);
  const rt::Model& m = rt_tables.model();
  REQUIRE(m.debounce_us != nullptr);
  CHECK(m.debounce_us[0] == 2'500);
  CHECK(m.debounce_us[1] == 0);
  CHECK(m.debounce_us[2] == 40'000);
  CHECK(m.max_repeats == 3);
  // Without guards: no table, no limit.
  const gen::Tables plain = gen::flatten(test::hand_model());
  CHECK(plain.debounce_us.empty());
  CHECK(gen::RuntimeTables(plain).model().debounce_us == nullptr);
  CHECK(gen::RuntimeTables(plain).model().max_repeats == 0);
  // A repeat limit alone needs no table.
  learn::LearnedModel repeats_only = test::hand_model();
  repeats_only.runtime.max_repeats = 2;
  CHECK(gen::flatten(repeats_only).debounce_us.empty());
}

TEST_CASE("guards: the model hash covers them, a model without them keeps its old hash") {
  const gen::Tables plain = gen::flatten(test::hand_model());
  const gen::Tables guarded = gen::flatten(guarded_model());
  CHECK(guarded.hash != plain.hash);
  learn::LearnedModel other = guarded_model();
  other.runtime.debounce_us["x"] = 40'001;
  CHECK(gen::flatten(other).hash != guarded.hash);
  other = guarded_model();
  other.runtime.max_repeats = 4;
  CHECK(gen::flatten(other).hash != guarded.hash);
  // An explicit 0 for every feature still names a table, which the runtime filters through.
  other = test::hand_model();
  other.runtime.debounce_us = {{"a", 0}};
  CHECK(gen::flatten(other).hash != plain.hash);

  // Byte by byte: the guards follow the feature names as a tagged block (docs/codegen.md).
  gen::Tables t = plain;
  t.debounce_us = {1, 2, 0x01020304};
  t.max_repeats = 0x0506;
  std::string tail;
  const auto le = [&tail](std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) tail.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  };
  const std::string tag = "runtime-guards";
  le(tag.size(), 4);
  tail += tag;
  le(3, 2);
  le(1, 4);
  le(2, 4);
  le(0x01020304, 4);
  le(0x0506, 2);
  // FNV-1a is a running fold: the hash of plain's bytes, continued over the tail.
  CHECK(gen::model_hash(t) == gen::fnv1a64(tail.data(), tail.size(), plain.hash));
}

TEST_CASE("guards: the generated source carries the table and the limit") {
  const gen::Tables t = gen::flatten(guarded_model());
  const gen::GeneratedFiles f = gen::write_tables(t, "guarded");
  CHECK(f.source.find("constexpr std::uint32_t kDebounceUs[3] = {\n    2500,  // 0 a\n    0,  // "
                      "1 b\n    40000,  // 2 x\n};") != std::string::npos);
  CHECK(f.source.find(".debounce_us = kDebounceUs,") != std::string::npos);
  CHECK(f.source.find(".max_repeats = 3,\n") != std::string::npos);
  CHECK(f.source.find("static_assert(sizeof(kDebounceUs) / sizeof(kDebounceUs[0]) == "
                      "guarded_feature_count") != std::string::npos);
  const gen::GeneratedFiles p = gen::write_tables(gen::flatten(test::hand_model()), "plain");
  CHECK(p.source.find("kDebounceUs") == std::string::npos);
  CHECK(p.source.find(".debounce_us = nullptr,") != std::string::npos);
  CHECK(p.source.find(".max_repeats = 0,\n") != std::string::npos);
}
