// btdmp-codegen's arguments and run (see codegen_command.hpp).
#include "btdmp/gen/codegen_command.hpp"

#include "btdmp/rt/controller.hpp"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace btdmp::gen {
namespace {

// An integer lo..hi, or GenError naming the option and the range.
unsigned long parse_integer(const std::string& option, const std::string& text, unsigned long lo,
                            unsigned long hi) {
  unsigned long v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || v < lo || v > hi) {
    throw GenError("bad " + option + " '" + text + "': expected an integer " + std::to_string(lo) +
                   ".." + std::to_string(hi));
  }
  return v;
}

// The value after option args[i]; i moves onto it.
const std::string& value_of(const std::vector<std::string>& args, std::size_t& i) {
  if (i + 1 >= args.size()) throw GenError(args[i] + " needs a value");
  return args[++i];
}

void check(const CodegenArgs& a) {
  if (a.model.empty()) throw GenError("the model.json argument is required");
  if (!std::filesystem::is_regular_file(a.model)) {
    throw GenError("model '" + a.model + "': no such file");
  }
  if (a.name.empty()) throw GenError("--name is required");
  if (a.out_dir.empty()) throw GenError("--out-dir is required");
  if (a.real != "both" && a.real != "double" && a.real != "float") {
    throw GenError("bad --real '" + a.real + "': expected both, double or float");
  }
}

RealVariants reals_of(const std::string& s) {
  if (s == "double") return RealVariants::Double;
  if (s == "float") return RealVariants::Float;
  return RealVariants::Both;
}

}  // namespace

CodegenArgs parse_codegen_args(const std::vector<std::string>& args, bool& help) {
  CodegenArgs a;
  help = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& s = args[i];
    if (s == "-h" || s == "--help") {
      help = true;
      return a;
    }
    if (s == "--name") {
      a.name = value_of(args, i);
    } else if (s == "--out-dir") {
      a.out_dir = value_of(args, i);
    } else if (s == "--real") {
      a.real = value_of(args, i);
    } else if (s == "--trace") {
      a.trace = static_cast<std::uint16_t>(parse_integer(s, value_of(args, i), 0, 65535));
    } else if (s == "--period-us") {
      a.period_us =
          static_cast<std::uint32_t>(parse_integer(s, value_of(args, i), 1, rt::kMaxPeriodUs));
    } else if (s == "--quiet") {
      a.quiet = true;
    } else if (s.starts_with("-")) {
      throw GenError("unknown option '" + s + "'");
    } else if (a.model.empty()) {
      a.model = s;
    } else {
      throw GenError("unexpected argument '" + s + "' (one model.json only)");
    }
  }
  check(a);
  return a;
}

std::string codegen_usage() {
  return "usage: btdmp-codegen MODEL.json --name NAME --out-dir DIR [--real both|double|float]\n"
         "                     [--trace N] [--period-us N] [--quiet]\n"
         "Writes DIR/NAME_model.hpp and DIR/NAME_model.cpp, the model's constant runtime tables;\n"
         "a file whose text did not change is left as it is (docs/codegen.md).\n"
         "  --real   scalar variants in the .cpp, picked by BTDMP_REAL_FLOAT (default both)\n"
         "  --trace  trace ring-buffer events in the capacity (default " +
         std::to_string(kDefaultTrace) +
         ")\n"
         "  --period-us  control period the DMP start constants are for (default 1000)\n"
         "  --quiet  print nothing on success\n";
}

std::string run_codegen(const CodegenArgs& a) {
  FlattenOptions f;
  f.trace = a.trace;
  WriteOptions w;
  w.reals = reals_of(a.real);
  w.period_us = a.period_us;
  const Tables t = generate_files(a.model, a.name, a.out_dir, f, w);
  if (a.quiet) return "";
  const rt::Capacity& c = t.capacity;
  char hash[24];
  std::snprintf(hash, sizeof hash, "0x%016llx", static_cast<unsigned long long>(t.hash));
  std::ostringstream o;
  o << "codegen: " << a.out_dir << "/" << a.name << "_model.{hpp,cpp}: " << t.nodes.size()
    << " nodes, " << t.conditions.size() << " conditions, " << t.actions.size() << " actions, "
    << t.dmps.size() << " DMPs, " << t.params.size() << " parameters; capacity {nodes " << c.nodes
    << ", basis " << c.basis << ", pos_dims " << int(c.pos_dims) << ", features " << c.features
    << ", trace " << c.trace << ", depth " << int(c.depth) << "}; hash " << hash << "\n";
  return o.str();
}

}  // namespace btdmp::gen
