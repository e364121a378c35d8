// Behaviour trees for people: a terminal rendering (unicode box drawing, py_trees-style markers),
// BehaviorTree.CPP v4 XML (for Groot2 and hand edits; codegen's bt_import reads it back) and
// Graphviz DOT.
#pragma once

#include <string>

#include "btdmp/learn/bt_tree.hpp"
#include "btdmp/learn/model_bt.hpp"  // ActionTable

namespace btdmp::learn {

// One line per node:
//   [?] ReactiveFallback
//   ├── -? S1
//   ├── [o] ReactiveSequence
//   │   ├── -? S0 <= 0.5
//   │   └── --> place_s2  [place_s2_s0 N=30 α=5]
//   └── --> scoop
// Markers: [o] sequences, [?] fallbacks, [||] parallel (with M/N), -^- decorators, -? condition,
// --> action.
std::string render_text(const BtNode& root, const ActionTable& actions = {});

// <root BTCPP_format="4" main_tree_to_execute="MainTree"> with one BehaviorTree and a
// TreeNodesModel declaring the custom nodes and their ports (<Action ID="DMP">, <Condition
// ID="IsTrue">, ...). Leaves are written in the compact form, the one BT.CPP 4.10 loads:
//   <DMP dmp="ACTION_ID"/>                        dmp = an action id of model.json "actions"
//   <IsTrue feature="F"/>                         F > 0.5
//   <LessEq feature="F" threshold="T"/>, <Greater feature="F" threshold="T"/>
// Parallel gets success_count and failure_count (= N - M + 1), RetryUntilSuccessful
// num_attempts, Timeout msec. Thresholds are written in shortest round-trip form.
// With guards that are not all off (a debounce entry or max_repeats != 0), the runtime's guards
// follow the BehaviorTree as a root child of their own, which BT.CPP 4 ignores (it reads only
// the root's include, BehaviorTree and TreeNodesModel children) and bt_import reads back:
//   <BtdmpRuntime max_repeats="5"><Debounce feature="S1" us="66000"/></BtdmpRuntime>
std::string to_btcpp_xml(const BtNode& root, const std::string& tree_id = "MainTree",
                         const RuntimeGuards& guards = {});

// A top-down digraph: composites as boxes with their marker, conditions as ellipses, actions as
// filled boxes (with their DMP chain when known).
std::string to_dot(const BtNode& root, const ActionTable& actions = {});

// "S0", "S0 <= 0.5", "x > 1.25" - a Condition as the renderings write it.
std::string condition_text(const BtNode& condition);

}  // namespace btdmp::learn
