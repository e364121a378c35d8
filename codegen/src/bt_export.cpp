// Terminal, BehaviorTree.CPP v4 XML and Graphviz renderings of a BtNode.
#include "btdmp/gen/bt_export.hpp"

#include <charconv>
#include <sstream>

#include <tinyxml2.h>

namespace btdmp::learn {
namespace {

bool is_sequence(BtKind k) {
  return k == BtKind::Sequence || k == BtKind::ReactiveSequence || k == BtKind::SequenceWithMemory;
}

bool is_fallback(BtKind k) {
  return k == BtKind::Fallback || k == BtKind::ReactiveFallback;
}

// Shortest text that reads back as the same double.
std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return {buf, r.ptr};
}

std::string marker(const BtNode& n) {
  if (is_sequence(n.kind)) {
    return "[o]";
  }
  if (is_fallback(n.kind)) {
    return "[?]";
  }
  if (n.kind == BtKind::Parallel) {
    return "[||]";
  }
  if (n.kind == BtKind::Condition) {
    return "-?";
  }
  if (n.kind == BtKind::Action) {
    return "-->";
  }
  return "-^-";
}

std::string chain_text(const std::string& action, const ActionTable& actions) {
  const auto it = actions.find(action);
  if (it == actions.end() || it->second.empty()) {
    return {};
  }
  std::string s = "[";
  for (std::size_t i = 0; i < it->second.size(); ++i) {
    const DmpSummary& d = it->second[i];
    if (i) {
      s += ", ";
    }
    s += d.id;
    if (d.n_basis > 0) {
      std::ostringstream t;
      t << " N=" << d.n_basis << " \u03b1=" << number(d.alpha);
      s += t.str();
    }
  }
  return s + "]";
}

std::string node_text(const BtNode& n, const ActionTable& actions) {
  std::string s = marker(n) + " ";
  switch (n.kind) {
    case BtKind::Condition:
      s += condition_text(n);
      break;
    case BtKind::Action: {
      s += n.action;
      const std::string chain = chain_text(n.action, actions);
      if (!chain.empty()) {
        s += "  " + chain;
      }
      break;
    }
    case BtKind::Parallel: {
      std::ostringstream t;
      t << to_string(n.kind) << ' ' << n.arg << '/' << n.children.size();
      s += t.str();
      break;
    }
    case BtKind::RetryUntilSuccessful: {
      std::ostringstream t;
      t << to_string(n.kind) << " x" << n.arg;
      s += t.str();
      break;
    }
    case BtKind::Timeout: {
      std::ostringstream t;
      t << to_string(n.kind) << ' ' << n.arg << " ms";
      s += t.str();
      break;
    }
    default:
      s += to_string(n.kind);
  }
  if (!n.name.empty()) {
    s += "  \"" + n.name + "\"";
  }
  return s;
}

void render(const BtNode& n, const std::string& prefix, const ActionTable& actions,
            std::string& out) {
  for (std::size_t i = 0; i < n.children.size(); ++i) {
    const bool last = i + 1 == n.children.size();
    out += prefix + (last ? "\u2514\u2500\u2500 " : "\u251c\u2500\u2500 ") +
           node_text(n.children[i], actions) + "\n";
    render(n.children[i], prefix + (last ? "    " : "\u2502   "), actions, out);
  }
}

// Leaves in the compact form (<IsTrue .../>, <DMP .../>): BT.CPP 4.10 checks the children of a
// ReactiveSequence by element name and rejects <Condition ID=...>, so only this form loads in
// every v4 release and in Groot2.
void add_xml(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement& parent, const BtNode& n) {
  tinyxml2::XMLElement* e = nullptr;
  if (n.kind == BtKind::Condition) {
    e = doc.NewElement(to_string(n.op));
  } else if (n.kind == BtKind::Action) {
    e = doc.NewElement("DMP");
  } else {
    e = doc.NewElement(to_string(n.kind));
  }
  if (!n.name.empty()) {
    e->SetAttribute("name", n.name.c_str());
  }
  switch (n.kind) {
    case BtKind::Condition:
      e->SetAttribute("feature", n.feature.c_str());
      if (n.op != CompareOp::IsTrue) {
        e->SetAttribute("threshold", number(n.threshold).c_str());
      }
      break;
    case BtKind::Action:
      e->SetAttribute("dmp", n.action.c_str());
      break;
    case BtKind::Parallel:
      e->SetAttribute("success_count", n.arg);
      e->SetAttribute("failure_count", static_cast<unsigned>(n.children.size()) - n.arg + 1);
      break;
    case BtKind::RetryUntilSuccessful:
      e->SetAttribute("num_attempts", n.arg);
      break;
    case BtKind::Timeout:
      e->SetAttribute("msec", n.arg);
      break;
    default:
      break;
  }
  parent.InsertEndChild(e);
  for (const BtNode& c : n.children) {
    add_xml(doc, *e, c);
  }
}

struct Port {
  const char* name;
  const char* type;
  const char* description;
};

void declare(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement& model, const char* kind,
             const char* id, const std::vector<Port>& ports) {
  tinyxml2::XMLElement* e = doc.NewElement(kind);
  e->SetAttribute("ID", id);
  for (const Port& port : ports) {
    tinyxml2::XMLElement* p = doc.NewElement("input_port");
    p->SetAttribute("name", port.name);
    p->SetAttribute("type", port.type);
    p->SetText(port.description);
    e->InsertEndChild(p);
  }
  model.InsertEndChild(e);
}

std::string dot_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
    }
    out += c;
  }
  return out;
}

void add_dot(const BtNode& n, const ActionTable& actions, std::size_t& next, std::ostream& out) {
  const std::size_t id = next++;
  out << "  n" << id << " [";
  if (n.kind == BtKind::Condition) {
    out << "shape=ellipse, label=\"" << dot_escape(condition_text(n)) << "\"";
  } else if (n.kind == BtKind::Action) {
    const std::string chain = chain_text(n.action, actions);
    out << "shape=box, style=filled, fillcolor=\"#cfe8cf\", label=\"" << dot_escape(n.action)
        << (chain.empty() ? "" : "\\n" + dot_escape(chain)) << "\"";
  } else {
    std::ostringstream label;
    label << marker(n) << ' ' << to_string(n.kind);
    if (n.kind == BtKind::Parallel) {
      label << ' ' << n.arg << '/' << n.children.size();
    }
    if (n.kind == BtKind::RetryUntilSuccessful) {
      label << " x" << n.arg;
    }
    if (n.kind == BtKind::Timeout) {
      label << ' ' << n.arg << " ms";
    }
    out << "shape=box, label=\"" << dot_escape(label.str()) << "\"";
  }
  out << "];\n";
  for (const BtNode& c : n.children) {
    const std::size_t child = next;
    add_dot(c, actions, next, out);
    out << "  n" << id << " -> n" << child << ";\n";
  }
}

// Written only when some guard is on, so that a model without guards exports as before.
void add_guards(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement& top, const RuntimeGuards& g) {
  if (g == RuntimeGuards{}) {
    return;
  }
  tinyxml2::XMLElement* e = doc.NewElement("BtdmpRuntime");
  e->SetAttribute("max_repeats", static_cast<unsigned>(g.max_repeats));
  for (const auto& [feature, us] : g.debounce_us) {
    tinyxml2::XMLElement* d = doc.NewElement("Debounce");
    d->SetAttribute("feature", feature.c_str());
    d->SetAttribute("us", static_cast<unsigned>(us));
    e->InsertEndChild(d);
  }
  top.InsertEndChild(e);
}

}  // namespace

std::string condition_text(const BtNode& c) {
  switch (c.op) {
    case CompareOp::IsTrue:
      return c.feature;
    case CompareOp::LessEq:
      return c.feature + " <= " + number(c.threshold);
    case CompareOp::Greater:
      return c.feature + " > " + number(c.threshold);
  }
  return c.feature;
}

std::string render_text(const BtNode& root, const ActionTable& actions) {
  std::string out = node_text(root, actions) + "\n";
  render(root, "", actions, out);
  return out;
}

std::string to_btcpp_xml(const BtNode& root, const std::string& tree_id,
                         const RuntimeGuards& guards) {
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration());
  tinyxml2::XMLElement* top = doc.NewElement("root");
  top->SetAttribute("BTCPP_format", "4");
  top->SetAttribute("main_tree_to_execute", tree_id.c_str());
  doc.InsertEndChild(top);
  tinyxml2::XMLElement* tree = doc.NewElement("BehaviorTree");
  tree->SetAttribute("ID", tree_id.c_str());
  top->InsertEndChild(tree);
  add_xml(doc, *tree, root);
  add_guards(doc, *top, guards);

  tinyxml2::XMLElement* model = doc.NewElement("TreeNodesModel");
  const Port feature{"feature", "std::string", "feature name (model.json \"features\")"};
  declare(doc, *model, "Action", "DMP",
          {{"dmp", "std::string", "action id (model.json \"actions\"): plays its DMP chain"}});
  declare(doc, *model, "Condition", to_string(CompareOp::IsTrue), {feature});
  declare(doc, *model, "Condition", to_string(CompareOp::LessEq),
          {feature, {"threshold", "double", "Success when feature <= threshold"}});
  declare(doc, *model, "Condition", to_string(CompareOp::Greater),
          {feature, {"threshold", "double", "Success when feature > threshold"}});
  top->InsertEndChild(model);

  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

std::string to_dot(const BtNode& root, const ActionTable& actions) {
  std::ostringstream out;
  out << "digraph bt {\n  rankdir=TB;\n  node [fontname=\"Helvetica\"];\n";
  std::size_t next = 0;
  add_dot(root, actions, next, out);
  out << "}\n";
  return out.str();
}

}  // namespace btdmp::learn
