// BT.CPP v4 XML import: export -> import gives the same tree; hand edits (added branch, moved and
// removed nodes, SubTrees, DMPs of another model) import into a model codegen accepts; and every
// malformed case of the regression corpus (bad_xml/, bad_model/) fails with its one-line message.
#include <algorithm>
#include <filesystem>
#include <random>

#include <catch2/catch.hpp>

#include "btdmp/gen/bt_export.hpp"
#include "btdmp/gen/bt_import.hpp"
#include "btdmp/gen/tables.hpp"
#include "btdmp/rt/model.hpp"
#include "codegen_fixtures.hpp"

namespace {

using namespace btdmp;
using learn::BtKind;
using learn::CompareOp;
namespace fs = std::filesystem;

learn::LearnedModel base() {
  return learn::load_model(test::data_path("data/base_model.json"));
}

std::vector<gen::DmpSource> others() {
  return {gen::DmpSource{"other_model.json",
                         learn::load_model(test::data_path("data/other_model.json"))}};
}

void check_round_trip(const learn::LearnedModel& m) {
  const std::string xml = learn::to_btcpp_xml(*m.bt);
  const learn::BtNode back = gen::parse_bt(xml, "exported.xml", m);
  std::string where;
  CHECK(test::same_tree(*m.bt, back, where));
  INFO(where);
}

const char* kHead =
    "<?xml version=\"1.0\"?>\n<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n"
    " <BehaviorTree ID=\"Main\">\n";
const char* kTail = " </BehaviorTree>\n</root>\n";

std::string doc(const std::string& body) {
  return kHead + body + kTail;
}

}  // namespace

TEST_CASE("import: export -> import gives the same tree") {
  check_round_trip(test::hand_model());
  check_round_trip(base());
  check_round_trip(learn::load_model(BTDMP_CODEGEN_TEST_MODEL));

  learn::LearnedModel odd =
      test::hand_model();  // names that need XML escaping, a fractional threshold
  odd.bt->name = "a<b & \"c\" 'd'";
  odd.bt->children[1].children[0].threshold = 0.1 + 0.2;
  odd.bt->children[2].children[1].name = "\xc3\xa9tape";
  check_round_trip(odd);
}

TEST_CASE("import: the runtime guards round-trip through the XML, for random values") {
  const learn::LearnedModel m = base();  // features carrying, shovel_empty
  std::mt19937 rng(14);
  std::uniform_int_distribution<std::uint32_t> us(0, rt::kMaxDebounceUs);
  std::uniform_int_distribution<unsigned> repeats(0, 65535);
  std::bernoulli_distribution has(0.5);
  for (int trial = 0; trial < 200; ++trial) {
    learn::RuntimeGuards g;
    g.max_repeats = static_cast<std::uint16_t>(trial % 10 == 0 ? 0 : repeats(rng));
    for (const std::string& f : m.features) {
      if (has(rng)) g.debounce_us[f] = trial % 7 == 0 ? rt::kMaxDebounceUs : us(rng);
    }
    const std::string xml = learn::to_btcpp_xml(*m.bt, "MainTree", g);
    // Onto a model without guards: what comes back is the XML's alone.
    learn::LearnedModel cleared = m;
    cleared.runtime = {};
    const gen::ImportResult r = gen::import_bt(cleared, xml, "exported.xml");
    INFO(xml);
    CHECK(r.model.runtime.max_repeats == g.max_repeats);
    CHECK(r.model.runtime.debounce_us == g.debounce_us);
    std::string where;
    CHECK(test::same_tree(*m.bt, *r.model.bt, where));
  }
}

TEST_CASE("import: a hand-written BtdmpRuntime element, and a document without one") {
  // Written by hand, not by the exporter: the form docs/bt-semantics.md shows.
  const std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n"
      " <BehaviorTree ID=\"Main\">\n"
      "  <ReactiveSequence>\n"
      "   <IsTrue feature=\"carrying\"/>\n"
      "   <DMP dmp=\"scoop\"/>\n"
      "  </ReactiveSequence>\n"
      " </BehaviorTree>\n"
      " <BtdmpRuntime max_repeats=\"5\">\n"
      "  <Debounce feature=\"shovel_empty\" us=\"66000\"/>\n"
      "  <Debounce feature=\"carrying\" us=\"0\"/>\n"
      " </BtdmpRuntime>\n"
      "</root>\n";
  learn::LearnedModel b = base();
  b.runtime.debounce_us = {{"carrying", 123}};  // replaced, not merged
  b.runtime.max_repeats = 9;
  const gen::ImportResult r = gen::import_bt(b, xml, "hand.xml");
  const std::map<std::string, std::uint32_t> want{{"carrying", 0}, {"shovel_empty", 66000}};
  CHECK(r.model.runtime.debounce_us == want);
  CHECK(r.model.runtime.max_repeats == 5);
  // The codegen tables get them: one debounce per feature index, in the model's feature order.
  const gen::Tables t = gen::flatten(r.model);
  CHECK(t.debounce_us == std::vector<std::uint32_t>{0, 66000});
  CHECK(t.max_repeats == 5);

  // Without the element the base model's guards stay (hand-written trees predate it).
  std::string bare = xml;
  const std::size_t from = bare.find(" <BtdmpRuntime");
  bare.erase(from, bare.find("</root>") - from);
  const gen::ImportResult kept = gen::import_bt(b, bare, "bare.xml");
  CHECK(kept.model.runtime == b.runtime);

  // max_repeats absent means 0 (no limit); an empty element turns every guard off.
  std::string off = bare;
  off.insert(off.find("</root>"), " <BtdmpRuntime/>\n");
  CHECK(gen::import_bt(b, off, "off.xml").model.runtime == learn::RuntimeGuards{});
}

TEST_CASE("import: the recovery branch of the editing example, with a DMP of another model") {
  // docs/editing.md: shovel empty while carrying -> sweep (learned from a separate demo).
  const std::string xml =
      doc("  <ReactiveFallback>\n"
          "   <ReactiveSequence name=\"recover\">\n"
          "    <Condition ID=\"IsTrue\" feature=\"carrying\"/>\n"
          "    <Condition ID=\"IsTrue\" feature=\"shovel_empty\"/>\n"
          "    <Action ID=\"DMP\" dmp=\"sweep\"/>\n"
          "   </ReactiveSequence>\n"
          "   <ReactiveSequence>\n"
          "    <Condition ID=\"IsTrue\" feature=\"carrying\"/>\n"
          "    <Action ID=\"DMP\" dmp=\"place\"/>\n"
          "   </ReactiveSequence>\n"
          "   <Action ID=\"DMP\" dmp=\"scoop\"/>\n"
          "  </ReactiveFallback>\n");
  const gen::ImportResult r = gen::import_bt(base(), xml, "edited.xml", others());
  CHECK(r.copied_actions == std::vector<std::string>{"sweep"});
  CHECK(r.copied_dmps == std::vector<std::string>{"sweep_s0"});
  CHECK(r.created_actions.empty());
  CHECK(r.added_features.empty());
  const learn::LearnedModel& m = r.model;
  CHECK(m.features == base().features);
  REQUIRE(m.actions.size() == 3);
  CHECK(m.actions[2].id == "sweep");
  CHECK(m.actions[2].dmps == std::vector<std::string>{"sweep_s0"});
  // Its provenance keeps the features this model has; ball_seen (only the other's) is dropped.
  CHECK(m.actions[2].conditions ==
        std::map<std::string, double>{{"carrying", 1}, {"shovel_empty", 1}});
  REQUIRE(m.dmps.size() == 4);
  CHECK(m.dmps[3].params.goal == others()[0].model.dmps[0].params.goal);

  const learn::BtNode want =
      test::inner(BtKind::ReactiveFallback,
                  {test::inner(BtKind::ReactiveSequence,
                               {test::cond("carrying", CompareOp::IsTrue),
                                test::cond("shovel_empty", CompareOp::IsTrue), test::act("sweep")},
                               0, "recover"),
                   base().bt->children[0], test::act("scoop")});
  std::string where;
  CHECK(test::same_tree(*m.bt, want, where));
  INFO(where);

  const gen::Tables t = gen::flatten(m);
  const gen::RuntimeTables rt_tables(t);
  CHECK(rt::validate(rt_tables.model(), t.capacity) == rt::ModelError::Ok);
  CHECK(t.capacity.nodes == 9);
}

TEST_CASE("import: nodes moved and removed, element-name forms, SubTrees, bare DMP ids") {
  // Scoop first, the place branch's condition removed, numeric conditions, a SubTree.
  const std::string xml =
      "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n"
      " <BehaviorTree ID=\"Main\">\n"
      "  <Fallback>\n"
      "   <DMP dmp=\"scoop\"/>\n"
      "   <SubTree ID=\"Place\" _autoremap=\"false\"/>\n"
      "   <Timeout msec=\"1500\"><DMP name=\"tail\" dmp=\"place_s1\"/></Timeout>\n"
      "  </Fallback>\n"
      " </BehaviorTree>\n"
      " <BehaviorTree ID=\"Place\">\n"
      "  <Sequence>\n"
      "   <LessEq feature=\"shovel_empty\" threshold=\"0.25\"/>\n"
      "   <Greater feature=\"speed\" threshold=\"-1e-3\"/>\n"
      "   <Action ID=\"DMP\" dmp=\"place\"/>\n"
      "  </Sequence>\n"
      " </BehaviorTree>\n"
      " <TreeNodesModel><Action ID=\"DMP\"><input_port name=\"dmp\"/></Action></TreeNodesModel>\n"
      "</root>\n";
  gen::ImportOptions o;
  o.add_features = {"speed"};
  const gen::ImportResult r = gen::import_bt(base(), xml, "moved.xml", {}, o);
  CHECK(r.added_features == std::vector<std::string>{"speed"});
  CHECK(r.created_actions == std::vector<std::string>{"place_s1"});
  CHECK(r.model.features.back() == "speed");
  CHECK(r.model.actions.back().dmps == std::vector<std::string>{"place_s1"});
  learn::BtNode tail = test::act("place_s1");
  tail.name = "tail";
  const learn::BtNode want = test::inner(
      BtKind::Fallback,
      {test::act("scoop"),
       test::inner(BtKind::Sequence,
                   {test::cond("shovel_empty", CompareOp::LessEq, 0.25),
                    test::cond("speed", CompareOp::Greater, -1e-3), test::act("place")}),
       test::inner(BtKind::Timeout, {tail}, 1500)});
  std::string where;
  CHECK(test::same_tree(*r.model.bt, want, where));
  INFO(where);
}

TEST_CASE("import: files in, a loadable model out") {
  const std::string scratch = std::string(BTDMP_CODEGEN_SCRATCH) + "/import";
  fs::create_directories(scratch);
  const learn::LearnedModel b = base();
  std::string xml = learn::to_btcpp_xml(*b.bt);
  xml.replace(xml.find("dmp=\"scoop\""), 11, "dmp=\"sweep\"");  // a hand edit
  { std::ofstream(scratch + "/edited.xml") << xml; }
  const gen::ImportResult r =
      gen::import_files(test::data_path("data/base_model.json"), scratch + "/edited.xml",
                        {test::data_path("data/other_model.json")}, scratch + "/edited.json");
  const learn::LearnedModel back = learn::load_model(scratch + "/edited.json");
  std::string where;
  CHECK(test::same_tree(*back.bt, *r.model.bt, where));
  CHECK(back.find_dmp("sweep_s0") != nullptr);
  CHECK(gen::flatten(back).hash == gen::flatten(r.model).hash);
}

TEST_CASE("import: every malformed tree of the corpus fails with its one-line message") {
  const fs::path dir = test::data_path("bad_xml");
  std::vector<fs::path> cases;
  for (const auto& f : fs::directory_iterator(dir)) {
    if (f.path().extension() == ".xml") cases.push_back(f.path());
  }
  std::sort(cases.begin(), cases.end());
  REQUIRE(cases.size() >= 30);
  const learn::LearnedModel b = base();
  const std::vector<gen::DmpSource> o = others();
  for (const fs::path& p : cases) {
    std::string want = test::read_text(fs::path(p).replace_extension(".expected").string());
    REQUIRE(!want.empty());
    REQUIRE(want.back() == '\n');
    want.pop_back();
    REQUIRE(want.find('\n') == std::string::npos);
    std::string got = "no error";
    try {
      (void)gen::import_bt(b, test::read_text(p.string()), p.filename().string(), o);
    } catch (const gen::ImportError& e) {
      got = e.what();
    }
    INFO(p.filename().string());
    CHECK(got == want);
  }
}

TEST_CASE("codegen: every malformed model of the corpus fails with its one-line message") {
  const fs::path dir = test::data_path("bad_model");
  std::vector<fs::path> cases;
  for (const auto& f : fs::directory_iterator(dir)) {
    if (f.path().extension() == ".json") cases.push_back(f.path());
  }
  std::sort(cases.begin(), cases.end());
  REQUIRE(cases.size() >= 15);
  const std::string prefix = test::data_path("");
  const std::string scratch = std::string(BTDMP_CODEGEN_SCRATCH) + "/bad_model";
  for (const fs::path& p : cases) {
    std::string want = test::read_text(fs::path(p).replace_extension(".expected").string());
    REQUIRE(!want.empty());
    want.pop_back();
    REQUIRE(want.find('\n') == std::string::npos);
    std::string got = "no error";
    try {
      (void)gen::generate_files(p.string(), "bad", scratch);
    } catch (const std::exception& e) {
      got = e.what();
    }
    if (got.rfind(prefix, 0) == 0) got.erase(0, prefix.size());  // paths relative to the corpus
    INFO(p.filename().string());
    CHECK(got == want);
  }
}
