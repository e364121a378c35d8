// BT.CPP v4 XML import: tinyxml2 parses; this file checks the vocabulary, the ports, SubTree
// references (inlined, cycles rejected), depth and size, resolves DMP references and feature
// names, and assembles the edited model.
#include "btdmp/gen/bt_import.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include <tinyxml2.h>

#include "btdmp/gen/tables.hpp"
#include "btdmp/rt/model.hpp"  // kMaxDebounceUs

namespace btdmp::gen {

ImportError::ImportError(const std::string& file, int line, const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " + message),
      file_(file),
      line_(line),
      message_(message) {}

namespace {

using learn::BtKind;
using learn::BtNode;
using tinyxml2::XMLElement;

constexpr const char* kDmpActionId = "DMP";

// tinyxml2 error ids in words (its ErrorStr() is multi-part and version dependent), with the
// element it names when it names one.
std::string xml_error_text(const tinyxml2::XMLDocument& doc) {
  const std::string detail = doc.ErrorStr();
  const std::string key = "XMLElement name=";
  const std::size_t at = detail.find(key);
  const std::string element = at == std::string::npos ? "" : detail.substr(at + key.size());
  const std::string in = element.empty() ? "" : " in <" + element + ">";
  switch (const tinyxml2::XMLError e = doc.ErrorID()) {
    case tinyxml2::XML_ERROR_EMPTY_DOCUMENT:
      return "empty document";
    case tinyxml2::XML_ERROR_MISMATCHED_ELEMENT:
      return element.empty() ? "mismatched closing tag"
                             : "<" + element + "> is closed by a different tag";
    case tinyxml2::XML_ERROR_PARSING_ELEMENT:
      return "malformed element" + in;
    case tinyxml2::XML_ERROR_PARSING_ATTRIBUTE:
      return "malformed or duplicate attribute" + in;
    case tinyxml2::XML_ERROR_PARSING_TEXT:
      return "malformed text";
    case tinyxml2::XML_ERROR_PARSING_CDATA:
      return "malformed CDATA section";
    case tinyxml2::XML_ERROR_PARSING_COMMENT:
      return "malformed comment";
    case tinyxml2::XML_ERROR_PARSING_DECLARATION:
      return "malformed declaration";
    case tinyxml2::XML_ERROR_PARSING_UNKNOWN:
      return "malformed markup";
    case tinyxml2::XML_ERROR_PARSING:
      return "malformed XML (an element not closed, or stray markup)";
    case tinyxml2::XML_ELEMENT_DEPTH_EXCEEDED:
      return "elements nested too deeply";
    default:
      return std::string("XML error ") + tinyxml2::XMLDocument::ErrorIDToName(e) + in;
  }
}

bool same_dmp(const learn::DmpParams& a, const learn::DmpParams& b) {
  return a.pos_dims == b.pos_dims && a.has_orientation == b.has_orientation &&
         a.n_basis == b.n_basis && a.alpha == b.alpha && a.k == b.k && a.tau == b.tau &&
         a.goal == b.goal && a.centres == b.centres && a.widths == b.widths &&
         a.weights == b.weights;
}

template <class T>
const T* find_id(const std::vector<T>& items, const std::string& id) {
  for (const T& x : items) {
    if (x.id == id) return &x;
  }
  return nullptr;
}

// What an element's name (and ID) make of it.
struct Role {
  enum Type { Inner, Dmp, Condition, SubTree } type = Inner;
  BtKind kind = BtKind::Sequence;
  learn::CompareOp op = learn::CompareOp::IsTrue;
  const char* label = "";  // for messages: "Sequence", "DMP action", "LessEq condition"
};

class Importer {
 public:
  Importer(const learn::LearnedModel& base, const std::string& file,
           const std::vector<DmpSource>& others, const ImportOptions& options)
      : file_(file), others_(others), options_(options) {
    result_.model = base;
  }

  ImportResult run(const std::string& xml) {
    tinyxml2::XMLDocument doc;
    if (const tinyxml2::XMLError e = doc.Parse(xml.data(), xml.size());
        e != tinyxml2::XML_SUCCESS) {
      fail(doc.ErrorLineNum(), xml_error_text(doc));
    }
    const XMLElement* main = read_root(doc);
    std::vector<std::string> stack{main_id_};
    result_.model.bt = read_tree(*main, 1, stack);
    // After the tree: a debounce may name a feature the tree's conditions added.
    if (runtime_ != nullptr) result_.model.runtime = read_runtime(*runtime_);
    check_with_codegen();
    return std::move(result_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw ImportError(file_, line, message);
  }
  [[noreturn]] void fail(const XMLElement& e, const std::string& message) const {
    fail(e.GetLineNum(), message);
  }

  // <root BTCPP_format="4" main_tree_to_execute="ID"> with BehaviorTree and TreeNodesModel
  // children; returns the single child element of the main BehaviorTree.
  const XMLElement* read_root(const tinyxml2::XMLDocument& doc) {
    const XMLElement* root = doc.RootElement();
    if (root == nullptr) fail(0, "no root element");
    if (std::strcmp(root->Name(), "root") != 0) {
      fail(*root, std::string("the root element is <") + root->Name() + ">, expected <root>");
    }
    if (const XMLElement* second = root->NextSiblingElement()) {
      fail(*second, std::string("a second top-level element <") + second->Name() + ">");
    }
    check_ports(*root, "root", {"BTCPP_format", "main_tree_to_execute"});
    const char* format = root->Attribute("BTCPP_format");
    if (format == nullptr) fail(*root, "missing port 'BTCPP_format' on root (expected \"4\")");
    if (std::strcmp(format, "4") != 0) {
      fail(*root, std::string("BTCPP_format \"") + format + "\" is not supported (expected \"4\")");
    }
    check_no_text(*root, "root");
    for (const XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string name = e->Name();
      if (name == "BehaviorTree") {
        read_behavior_tree(*e);
      } else if (name == "BtdmpRuntime") {
        if (runtime_ != nullptr) fail(*e, "a second <BtdmpRuntime> (at most one)");
        runtime_ = e;
      } else if (name != "TreeNodesModel") {
        fail(*e, "unexpected <" + name +
                     "> in root (expected BehaviorTree, TreeNodesModel or BtdmpRuntime)");
      }
    }
    if (trees_.empty()) fail(*root, "no BehaviorTree in the document");
    if (const char* main = root->Attribute("main_tree_to_execute")) {
      main_id_ = main;
      if (trees_.count(main_id_) == 0) {
        fail(*root, "main_tree_to_execute names an unknown BehaviorTree '" + main_id_ + "'");
      }
    } else if (trees_.size() == 1) {
      main_id_ = trees_.begin()->first;
    } else {
      fail(*root, "several BehaviorTrees and no main_tree_to_execute");
    }
    return trees_.at(main_id_);
  }

  void read_behavior_tree(const XMLElement& e) {
    check_ports(e, "BehaviorTree", {"ID", "_description"});
    const char* id = e.Attribute("ID");
    if (id == nullptr || *id == '\0') fail(e, "missing port 'ID' on BehaviorTree");
    check_no_text(e, "BehaviorTree");
    const XMLElement* child = e.FirstChildElement();
    if (child == nullptr) fail(e, std::string("BehaviorTree '") + id + "' is empty");
    if (child->NextSiblingElement() != nullptr) {
      fail(*child->NextSiblingElement(),
           std::string("BehaviorTree '") + id + "' has more than one root node");
    }
    if (!trees_.emplace(id, child).second) {
      fail(e, std::string("duplicate BehaviorTree ID '") + id + "'");
    }
  }

  Role role_of(const XMLElement& e) const {
    const std::string name = e.Name();
    // Control and decorator nodes by their BehaviorTree.CPP v4 element names (the vocabulary's).
    if (BtKind k{}; rt::kind_from_name(name.c_str(), k) && !rt::is_leaf(k)) {
      return Role{Role::Inner, k, {}, rt::to_string(k)};
    }
    if (name == "SubTree") return Role{Role::SubTree, {}, {}, "SubTree"};
    std::string id = name;
    if (name == "Action" || name == "Condition") {
      const char* a = e.Attribute("ID");
      if (a == nullptr) fail(e, "missing port 'ID' on " + name);
      id = a;
      if (name == "Action" && id != kDmpActionId) {
        fail(e, "unknown action '" + id + "' (actions are <Action ID=\"DMP\" dmp=\"...\"/>)");
      }
      if (name == "Condition" && id == kDmpActionId) {
        fail(e, "unknown condition 'DMP' (expected " + learn::compare_op_choices() + ")");
      }
    }
    if (id == kDmpActionId) return Role{Role::Dmp, BtKind::Action, {}, "DMP action"};
    if (learn::CompareOp op{}; rt::op_from_name(id.c_str(), op)) {
      return Role{Role::Condition, BtKind::Condition, op, rt::to_string(op)};
    }
    if (name == "Condition") {
      fail(e, "unknown condition '" + id + "' (expected " + learn::compare_op_choices() + ")");
    }
    fail(e, "unknown node kind '" + name + "'");
  }

  // Every attribute must be one this node kind reads: BehaviorTree.CPP would otherwise run
  // something (a script, a blackboard remap) that the runtime does not.
  void check_ports(const XMLElement& e, const std::string& label,
                   std::initializer_list<const char*> allowed) const {
    for (const tinyxml2::XMLAttribute* a = e.FirstAttribute(); a; a = a->Next()) {
      const bool ok = std::any_of(allowed.begin(), allowed.end(),
                                  [&](const char* p) { return std::strcmp(p, a->Name()) == 0; });
      if (!ok) fail(e, std::string("unknown port '") + a->Name() + "' on " + label);
    }
  }

  void check_no_text(const XMLElement& e, const std::string& label) const {
    for (const tinyxml2::XMLNode* n = e.FirstChild(); n; n = n->NextSibling()) {
      const tinyxml2::XMLText* t = n->ToText();
      if (t == nullptr) continue;
      const std::string_view v = t->Value();
      if (v.find_first_not_of(" \t\r\n") != std::string_view::npos) {
        fail(n->GetLineNum(), "unexpected text inside " + label);
      }
    }
  }

  const char* required(const XMLElement& e, const char* port, const std::string& label) const {
    const char* v = e.Attribute(port);
    if (v == nullptr) fail(e, std::string("missing port '") + port + "' on " + label);
    if (*v == '{') {
      fail(e, std::string("port '") + port + "' on " + label +
                  " reads the blackboard; the runtime takes literal values only");
    }
    return v;
  }

  std::uint32_t integer_port(const XMLElement& e, const char* port, const std::string& label,
                             std::uint32_t min, std::uint32_t max = 4294967295u) const {
    const std::string_view v = required(e, port, label);
    std::uint32_t x = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (ec != std::errc() || end != v.data() + v.size() || x < min || x > max) {
      fail(e, std::string("port '") + port + "' on " + label + " is \"" + std::string(v) +
                  "\", expected an integer in " + std::to_string(min) + ".." + std::to_string(max));
    }
    return x;
  }

  // <BtdmpRuntime max_repeats="N"> with <Debounce feature="F" us="T"/> children: the model's
  // runtime guards, all of them (a feature without a Debounce gets none; max_repeats absent is
  // 0, no limit). docs/bt-semantics.md, "The guards in the XML".
  learn::RuntimeGuards read_runtime(const XMLElement& e) const {
    const std::string label = "BtdmpRuntime";
    check_ports(e, label, {"max_repeats"});
    check_no_text(e, label);
    learn::RuntimeGuards g;
    if (e.Attribute("max_repeats") != nullptr) {
      g.max_repeats = static_cast<std::uint16_t>(integer_port(e, "max_repeats", label, 0, 65535));
    }
    for (const XMLElement* d = e.FirstChildElement(); d; d = d->NextSiblingElement()) {
      if (std::strcmp(d->Name(), "Debounce") != 0) {
        fail(*d, std::string("unexpected <") + d->Name() + "> in BtdmpRuntime (expected Debounce)");
      }
      check_ports(*d, "Debounce", {"feature", "us"});
      check_no_text(*d, "Debounce");
      if (d->FirstChildElement() != nullptr) fail(*d, "a Debounce has no children");
      const std::string feature = required(*d, "feature", "Debounce");
      const auto& features = result_.model.features;
      if (std::find(features.begin(), features.end(), feature) == features.end()) {
        fail(*d, "Debounce names unknown feature '" + feature + "'" + feature_hint());
      }
      const std::uint32_t us = integer_port(*d, "us", "Debounce", 0, rt::kMaxDebounceUs);
      if (!g.debounce_us.emplace(feature, us).second) {
        fail(*d, "a second Debounce for feature '" + feature + "'");
      }
    }
    return g;
  }

  double number_port(const XMLElement& e, const char* port, const std::string& label) const {
    const std::string_view v = required(e, port, label);
    double x = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (ec != std::errc() || end != v.data() + v.size() || !std::isfinite(x)) {
      fail(e, std::string("port '") + port + "' on " + label + " is \"" + std::string(v) +
                  "\", expected a finite number");
    }
    return x;
  }

  std::vector<const XMLElement*> children(const XMLElement& e, const Role& r) const {
    check_no_text(e, r.label);
    std::vector<const XMLElement*> out;
    for (const XMLElement* c = e.FirstChildElement(); c; c = c->NextSiblingElement()) {
      out.push_back(c);
    }
    return out;
  }

  BtNode read_tree(const XMLElement& e, std::size_t depth, std::vector<std::string>& stack) {
    if (depth > options_.max_depth) {
      fail(e, "the tree is deeper than " + std::to_string(options_.max_depth) +
                  " levels (--max-depth)");
    }
    const Role r = role_of(e);
    if (r.type == Role::SubTree) return read_subtree(e, depth, stack);
    if (++node_count_ > kMaxImportNodes) {
      fail(e, "the tree has more than " + std::to_string(kMaxImportNodes) + " nodes");
    }
    BtNode n;
    n.kind = r.kind;
    if (const char* name = e.Attribute("name")) n.name = name;
    const std::vector<const XMLElement*> kids = children(e, r);
    if (r.type == Role::Dmp) {
      read_dmp(e, kids, n);
    } else if (r.type == Role::Condition) {
      read_condition(e, kids, r, n);
    } else {
      read_inner(e, kids, r, n);
      for (const XMLElement* c : kids) n.children.push_back(read_tree(*c, depth + 1, stack));
    }
    return n;
  }

  void read_inner(const XMLElement& e, const std::vector<const XMLElement*>& kids, const Role& r,
                  BtNode& n) const {
    const std::string label = r.label;
    if (rt::is_composite(r.kind) && kids.empty())
      fail(e, "a " + label + " needs at least one child");
    if (!rt::arity_ok(r.kind, static_cast<std::uint32_t>(kids.size()))) {
      fail(e, "a " + label + " has exactly one child, not " + std::to_string(kids.size()));
    }
    switch (r.kind) {
      case BtKind::Parallel: {
        check_ports(e, label, {"name", "_description", "success_count", "failure_count"});
        n.arg = integer_port(e, "success_count", label, 1);
        const std::size_t children = kids.size();
        if (n.arg > children) {
          fail(e, "port 'success_count' on Parallel is " + std::to_string(n.arg) + ", above its " +
                      std::to_string(children) + " children");
        }
        // The runtime fails once success_count can no longer be reached.
        const std::uint32_t failures = static_cast<std::uint32_t>(children) - n.arg + 1;
        if (e.Attribute("failure_count") != nullptr &&
            integer_port(e, "failure_count", label, 1) != failures) {
          fail(e, "port 'failure_count' on Parallel must be children - success_count + 1 = " +
                      std::to_string(failures));
        }
        break;
      }
      case BtKind::RetryUntilSuccessful:
        check_ports(e, label, {"name", "_description", "num_attempts"});
        n.arg = integer_port(e, "num_attempts", label, 1);
        break;
      case BtKind::Timeout:
        check_ports(e, label, {"name", "_description", "msec"});
        n.arg = integer_port(e, "msec", label, 0);
        break;
      default:
        check_ports(e, label, {"name", "_description"});
        break;
    }
  }

  void read_condition(const XMLElement& e, const std::vector<const XMLElement*>& kids,
                      const Role& r, BtNode& n) {
    const std::string label = std::string(r.label) + " condition";
    if (!kids.empty()) fail(*kids.front(), "a " + label + " has no children");
    const bool generic = std::strcmp(e.Name(), "Condition") == 0;
    if (r.op == learn::CompareOp::IsTrue) {
      if (generic) {
        check_ports(e, label, {"ID", "name", "_description", "feature"});
      } else {
        check_ports(e, label, {"name", "_description", "feature"});
      }
    } else if (generic) {
      check_ports(e, label, {"ID", "name", "_description", "feature", "threshold"});
    } else {
      check_ports(e, label, {"name", "_description", "feature", "threshold"});
    }
    n.op = r.op;
    n.feature = required(e, "feature", label);
    if (n.feature.empty()) fail(e, "port 'feature' on " + label + " is empty");
    n.threshold = r.op == learn::CompareOp::IsTrue ? 0.5 : number_port(e, "threshold", label);
    resolve_feature(e, n.feature);
  }

  void read_dmp(const XMLElement& e, const std::vector<const XMLElement*>& kids, BtNode& n) {
    if (!kids.empty()) fail(*kids.front(), "a DMP action has no children");
    if (std::strcmp(e.Name(), "Action") == 0) {
      check_ports(e, "DMP action", {"ID", "name", "_description", "dmp"});
    } else {
      check_ports(e, "DMP action", {"name", "_description", "dmp"});
    }
    const std::string id = required(e, "dmp", "DMP action");
    if (id.empty()) fail(e, "port 'dmp' on DMP action is empty");
    n.action = resolve_action(e, id);
  }

  BtNode read_subtree(const XMLElement& e, std::size_t depth, std::vector<std::string>& stack) {
    check_ports(e, "SubTree", {"ID", "name", "_description", "_autoremap"});
    const std::string id = required(e, "ID", "SubTree");
    if (e.FirstChildElement() != nullptr) fail(e, "a SubTree reference has no children");
    const auto it = trees_.find(id);
    if (it == trees_.end()) fail(e, "SubTree references an unknown BehaviorTree '" + id + "'");
    if (std::find(stack.begin(), stack.end(), id) != stack.end()) {
      std::string cycle;
      for (const std::string& s : stack) cycle += s + " -> ";
      fail(e, "SubTree cycle: " + cycle + id);
    }
    stack.push_back(id);
    BtNode n = read_tree(*it->second, depth, stack);  // a SubTree is not a node of its own
    stack.pop_back();
    return n;
  }

  // A feature the conditions may read: base's, else (appended) another model's or a new one.
  void resolve_feature(const XMLElement& e, const std::string& feature) {
    std::vector<std::string>& features = result_.model.features;
    if (std::find(features.begin(), features.end(), feature) != features.end()) return;
    bool known = std::find(options_.add_features.begin(), options_.add_features.end(), feature) !=
                 options_.add_features.end();
    for (const DmpSource& s : others_) {
      const auto& f = s.model.features;
      known = known || std::find(f.begin(), f.end(), feature) != f.end();
    }
    if (!known) fail(e, "unknown condition feature '" + feature + "'" + feature_hint());
    features.push_back(feature);
    result_.added_features.push_back(feature);
  }

  std::string feature_hint() const {
    std::string s = " (features:";
    for (const std::string& f : result_.model.features) s += " " + f;
    return s + (result_.model.features.empty() ? " none)" : ")");
  }

  // The action id a DMP reference plays, copying what it needs from other models.
  std::string resolve_action(const XMLElement& e, const std::string& id) {
    learn::LearnedModel& m = result_.model;
    if (find_id(m.actions, id) != nullptr) return id;
    if (const learn::DmpEntry* d = find_id(m.dmps, id)) return single_dmp_action(e, *d);
    for (const DmpSource& s : others_) {
      if (const learn::ActionChain* a = find_id(s.model.actions, id)) {
        for (const std::string& dmp : a->dmps) copy_dmp(e, s, dmp);
        learn::ActionChain copy = *a;
        // Provenance conditions may only name features the edited model has.
        for (auto it = copy.conditions.begin(); it != copy.conditions.end();) {
          const bool have =
              std::find(m.features.begin(), m.features.end(), it->first) != m.features.end();
          it = have ? std::next(it) : copy.conditions.erase(it);
        }
        m.actions.push_back(std::move(copy));
        result_.copied_actions.push_back(id);
        return id;
      }
    }
    for (const DmpSource& s : others_) {
      if (find_id(s.model.dmps, id) != nullptr) {
        copy_dmp(e, s, id);
        return single_dmp_action(e, *find_id(m.dmps, id));
      }
    }
    std::string where = "model";
    if (!others_.empty()) where += " or --dmps models";
    fail(e, "unknown DMP id '" + id + "' (not an action or DMP of the " + where + ")");
  }

  void copy_dmp(const XMLElement& e, const DmpSource& s, const std::string& id) {
    learn::LearnedModel& m = result_.model;
    const learn::DmpEntry* src = find_id(s.model.dmps, id);
    if (src == nullptr) fail(e, "DMP '" + id + "' is missing from " + s.file);
    if (const learn::DmpEntry* have = find_id(m.dmps, id)) {
      if (!same_dmp(have->params, src->params)) {
        fail(e, "DMP id '" + id + "' of " + s.file + " differs from the model's DMP of that id");
      }
      return;
    }
    if (!m.dmps.empty() && (src->params.pos_dims != m.dmps.front().params.pos_dims ||
                            src->params.has_orientation != m.dmps.front().params.has_orientation)) {
      fail(e, "DMP '" + id + "' of " + s.file + " commands a different pose than the model's DMPs");
    }
    m.dmps.push_back(*src);
    result_.copied_dmps.push_back(id);
  }

  // A bare DMP reference becomes an action of that DMP alone (reused if the model has one).
  std::string single_dmp_action(const XMLElement& e, const learn::DmpEntry& d) {
    learn::LearnedModel& m = result_.model;
    for (const learn::ActionChain& a : m.actions) {
      if (a.dmps.size() == 1 && a.dmps.front() == d.id) return a.id;
    }
    if (find_id(m.actions, d.id) != nullptr) {
      fail(e, "cannot make an action for DMP '" + d.id + "': an action of that id plays others");
    }
    learn::ActionChain a;
    a.id = d.id;
    a.dmps = {d.id};
    a.demo = d.segment.demo;
    a.trajectory = d.segment.trajectory;
    m.actions.push_back(std::move(a));
    result_.created_actions.push_back(d.id);
    return d.id;
  }

  void check_with_codegen() const {
    try {
      (void)flatten(result_.model);
    } catch (const GenError& g) {
      fail(0, std::string("the edited model cannot be turned into tables: ") + g.what());
    }
  }

  std::string file_;
  const std::vector<DmpSource>& others_;
  ImportOptions options_;
  std::map<std::string, const XMLElement*> trees_;
  const XMLElement* runtime_ = nullptr;  // <BtdmpRuntime>, when the document has one
  std::string main_id_;
  std::size_t node_count_ = 0;
  ImportResult result_;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ImportError(path, 0, "cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

ImportResult import_bt(const learn::LearnedModel& base, const std::string& xml,
                       const std::string& file, const std::vector<DmpSource>& others,
                       const ImportOptions& options) {
  return Importer(base, file, others, options).run(xml);
}

learn::BtNode parse_bt(const std::string& xml, const std::string& file,
                       const learn::LearnedModel& model, const ImportOptions& options) {
  return *import_bt(model, xml, file, {}, options).model.bt;
}

ImportResult import_files(const std::string& model_path, const std::string& xml_path,
                          const std::vector<std::string>& other_paths, const std::string& out_path,
                          const ImportOptions& options) {
  const learn::LearnedModel base = learn::load_model(model_path);
  std::vector<DmpSource> others;
  others.reserve(other_paths.size());
  for (const std::string& p : other_paths) others.push_back(DmpSource{p, learn::load_model(p)});
  ImportResult r = import_bt(base, read_text(xml_path), xml_path, others, options);
  learn::save_model(r.model, out_path);
  return r;
}

}  // namespace btdmp::gen
