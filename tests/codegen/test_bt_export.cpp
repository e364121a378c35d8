// Renderings: terminal text (exact), BehaviorTree.CPP v4 XML (parsed back independently) and DOT.
#include <string>

#include <tinyxml2.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "../offline/support_bt_nodes.hpp"
#include "btdmp/gen/bt_export.hpp"

using namespace btdmp::learn;
using namespace btdmp::learn::test;

namespace {

BtNode sample() {
  return with(
      BtKind::ReactiveFallback,
      {with(BtKind::Sequence, {cond("S1"), cond("x", CompareOp::LessEq, 0.1 + 0.2)}),
       with(BtKind::ReactiveSequence, {cond("y", CompareOp::Greater, -2.5), act("a")}), act("b")});
}

// XML -> BtNode, written for this test from the dialect in bt_export.hpp: leaves only in the
// compact form (<IsTrue feature=.../>, <DMP dmp=.../>), the one BehaviorTree.CPP 4.10 loads.
BtNode from_xml(const tinyxml2::XMLElement& e) {
  BtNode n;
  const std::string name = e.Name();
  REQUIRE(name != "Condition");
  REQUIRE(name != "Action");
  if (name == "IsTrue" || name == "LessEq" || name == "Greater") {
    n.kind = BtKind::Condition;
    n.op = name == "IsTrue"   ? CompareOp::IsTrue
           : name == "LessEq" ? CompareOp::LessEq
                              : CompareOp::Greater;
    REQUIRE(e.Attribute("ID") == nullptr);
    n.feature = e.Attribute("feature");
    if (n.op != CompareOp::IsTrue) {
      n.threshold = std::stod(e.Attribute("threshold"));
    }
    REQUIRE((n.op != CompareOp::IsTrue || e.Attribute("threshold") == nullptr));
  } else if (name == "DMP") {
    REQUIRE(e.Attribute("ID") == nullptr);
    n.kind = BtKind::Action;
    n.action = e.Attribute("dmp");
  } else {
    n.kind = bt_kind_from_string(name);
  }
  if (n.kind == BtKind::Parallel) {
    n.arg = e.UnsignedAttribute("success_count");
  }
  if (n.kind == BtKind::RetryUntilSuccessful) {
    n.arg = e.UnsignedAttribute("num_attempts");
  }
  if (n.kind == BtKind::Timeout) {
    n.arg = e.UnsignedAttribute("msec");
  }
  for (const auto* c = e.FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) {
    n.children.push_back(from_xml(*c));
  }
  return n;
}

nlohmann::json as_json(const BtNode& n) {
  nlohmann::json j;
  to_json(j, n);
  return j;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) {
    ++n;
  }
  return n;
}

}  // namespace

TEST_CASE("terminal rendering: box drawing, py_trees markers, DMP chains", "[bt_export]") {
  ActionTable table;
  table["a"] = {{"a_s0", 30, 5}, {"a_s1", 20, 2.5}};
  const std::string want =
      "[?] ReactiveFallback\n"
      "\u251c\u2500\u2500 [o] Sequence\n"
      "\u2502   \u251c\u2500\u2500 -? S1\n"
      "\u2502   \u2514\u2500\u2500 -? x <= 0.30000000000000004\n"
      "\u251c\u2500\u2500 [o] ReactiveSequence\n"
      "\u2502   \u251c\u2500\u2500 -? y > -2.5\n"
      "\u2502   \u2514\u2500\u2500 --> a  [a_s0 N=30 \u03b1=5, a_s1 N=20 \u03b1=2.5]\n"
      "\u2514\u2500\u2500 --> b\n";
  CHECK(render_text(sample(), table) == want);
  const BtNode par =
      with(BtKind::Parallel,
           {with(BtKind::Inverter, {cond("p")}), with(BtKind::Timeout, {act("c")}, 250)}, 1);
  CHECK(render_text(par) ==
        "[||] Parallel 1/2\n"
        "\u251c\u2500\u2500 -^- Inverter\n"
        "\u2502   \u2514\u2500\u2500 -? p\n"
        "\u2514\u2500\u2500 -^- Timeout 250 ms\n"
        "    \u2514\u2500\u2500 --> c\n");
}

TEST_CASE("BT.CPP v4 XML: root, tree, node model, read back to the same tree", "[bt_export]") {
  BtNode t = sample();
  t.children.push_back(with(BtKind::Parallel,
                            {with(BtKind::RetryUntilSuccessful, {act("r")}, 3),
                             with(BtKind::Timeout, {act("s")}, 900), act("u")},
                            2));
  t.children[0].children[0].feature = "odd <name> & \"quotes\"";
  const std::string xml = to_btcpp_xml(t);
  tinyxml2::XMLDocument doc;
  REQUIRE(doc.Parse(xml.c_str()) == tinyxml2::XML_SUCCESS);
  const auto* root = doc.FirstChildElement("root");
  REQUIRE(root != nullptr);
  CHECK(std::string(root->Attribute("BTCPP_format")) == "4");
  CHECK(std::string(root->Attribute("main_tree_to_execute")) == "MainTree");
  const auto* tree = root->FirstChildElement("BehaviorTree");
  REQUIRE(tree != nullptr);
  CHECK(std::string(tree->Attribute("ID")) == "MainTree");
  const auto* top = tree->FirstChildElement();
  REQUIRE(top != nullptr);
  CHECK(top->NextSiblingElement() == nullptr);
  CHECK(as_json(from_xml(*top)) == as_json(t));
  const auto* par = top->LastChildElement("Parallel");
  REQUIRE(par != nullptr);
  CHECK(par->UnsignedAttribute("failure_count") == 2);  // N - M + 1 = 3 - 2 + 1

  const auto* model = root->FirstChildElement("TreeNodesModel");
  REQUIRE(model != nullptr);
  std::map<std::string, std::vector<std::string>> ports;
  for (const auto* e = model->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    auto& p = ports[std::string(e->Name()) + "/" + e->Attribute("ID")];
    for (const auto* q = e->FirstChildElement("input_port"); q; q = q->NextSiblingElement()) {
      p.push_back(q->Attribute("name"));
    }
  }
  using V = std::vector<std::string>;
  CHECK(ports == std::map<std::string, V>{{"Action/DMP", V{"dmp"}},
                                          {"Condition/IsTrue", V{"feature"}},
                                          {"Condition/LessEq", V{"feature", "threshold"}},
                                          {"Condition/Greater", V{"feature", "threshold"}}});
}

// The exact text of a learned-tree shape, written by hand: the compact leaf form that
// BehaviorTree.CPP 4.10 and Groot2 load (BT.CPP itself is not packaged here), the node model.
TEST_CASE("BT.CPP v4 XML: the exported text of a learned tree, leaves in compact form",
          "[bt_export]") {
  const BtNode t = with(BtKind::ReactiveFallback,
                        {cond("S1"), with(BtKind::ReactiveSequence,
                                          {cond("S0", CompareOp::LessEq, 0.5),
                                           cond("x", CompareOp::Greater, -1.25), act("O2_t0")})});
  const std::string want =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<root BTCPP_format=\"4\" main_tree_to_execute=\"MainTree\">\n"
      "    <BehaviorTree ID=\"MainTree\">\n"
      "        <ReactiveFallback>\n"
      "            <IsTrue feature=\"S1\"/>\n"
      "            <ReactiveSequence>\n"
      "                <LessEq feature=\"S0\" threshold=\"0.5\"/>\n"
      "                <Greater feature=\"x\" threshold=\"-1.25\"/>\n"
      "                <DMP dmp=\"O2_t0\"/>\n"
      "            </ReactiveSequence>\n"
      "        </ReactiveFallback>\n"
      "    </BehaviorTree>\n"
      "    <TreeNodesModel>\n"
      "        <Action ID=\"DMP\">\n"
      "            <input_port name=\"dmp\" type=\"std::string\">action id (model.json "
      "\"actions\"): plays its DMP chain</input_port>\n"
      "        </Action>\n"
      "        <Condition ID=\"IsTrue\">\n"
      "            <input_port name=\"feature\" type=\"std::string\">feature name (model.json "
      "\"features\")</input_port>\n"
      "        </Condition>\n"
      "        <Condition ID=\"LessEq\">\n"
      "            <input_port name=\"feature\" type=\"std::string\">feature name (model.json "
      "\"features\")</input_port>\n"
      "            <input_port name=\"threshold\" type=\"double\">Success when feature &lt;= "
      "threshold</input_port>\n"
      "        </Condition>\n"
      "        <Condition ID=\"Greater\">\n"
      "            <input_port name=\"feature\" type=\"std::string\">feature name (model.json "
      "\"features\")</input_port>\n"
      "            <input_port name=\"threshold\" type=\"double\">Success when feature &gt; "
      "threshold</input_port>\n"
      "        </Condition>\n"
      "    </TreeNodesModel>\n"
      "</root>\n";
  CHECK(to_btcpp_xml(t) == want);
}

TEST_CASE("DOT: one node statement per node, one edge per child", "[bt_export]") {
  ActionTable table;
  table["a"] = {{"a_s0", 30, 5}};
  const std::string dot = to_dot(sample(), table);
  CHECK(dot.rfind("digraph bt {", 0) == 0);
  CHECK(dot.back() == '\n');
  CHECK(count(dot, " [shape=") == 8);
  CHECK(count(dot, " -> n") == 7);
  CHECK(count(dot, "shape=ellipse") == 3);
  CHECK(count(dot, "a_s0 N=30") == 1);
  CHECK(condition_text(cond("x", CompareOp::Greater, 1.25)) == "x > 1.25");
}

// The guards element as docs/bt-semantics.md shows it, between the tree and the node model;
// absent when every guard is off, so such an export is the text above.
TEST_CASE("BT.CPP v4 XML: the runtime guards as a BtdmpRuntime root child", "[bt_export]") {
  const BtNode t = with(BtKind::ReactiveSequence, {cond("S0"), act("O1_t0")});
  RuntimeGuards g;
  g.max_repeats = 5;
  g.debounce_us = {{"S1", 33000}, {"S0", 66000}};
  const std::string xml = to_btcpp_xml(t, "MainTree", g);
  const std::string want =
      "    </BehaviorTree>\n"
      "    <BtdmpRuntime max_repeats=\"5\">\n"
      "        <Debounce feature=\"S0\" us=\"66000\"/>\n"
      "        <Debounce feature=\"S1\" us=\"33000\"/>\n"
      "    </BtdmpRuntime>\n"
      "    <TreeNodesModel>\n";
  CHECK(xml.find(want) != std::string::npos);
  CHECK(to_btcpp_xml(t, "MainTree", {}) == to_btcpp_xml(t));
  CHECK(to_btcpp_xml(t).find("BtdmpRuntime") == std::string::npos);
  RuntimeGuards only_repeats;
  only_repeats.max_repeats = 3;
  CHECK(to_btcpp_xml(t, "MainTree", only_repeats).find("<BtdmpRuntime max_repeats=\"3\"/>") !=
        std::string::npos);
}
