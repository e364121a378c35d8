// model.json reading and writing. Reading checks every field the runtime and codegen rely on, so
// that a model which loads is one that can be turned into tables.
#include "btdmp/learn/model.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "btdmp/rt/model.hpp"

namespace btdmp::learn {

using nlohmann::json;

const DmpEntry* LearnedModel::find_dmp(const std::string& id) const {
  for (const DmpEntry& d : dmps) {
    if (d.id == id) return &d;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Writing

namespace {

json start_to_json(const StartState& s, bool has_orientation) {
  json j = {{"position", s.position}, {"velocity", s.velocity}};
  if (has_orientation) {
    j["quaternion"] = s.quaternion;
    j["angular_velocity"] = s.angular_velocity;
  }
  return j;
}

json dmp_to_json(const DmpEntry& e) {
  const DmpParams& p = e.params;
  json weights = json::array();
  const auto nb = static_cast<std::size_t>(p.n_basis);
  for (int d = 0; d < p.dims(); ++d) {
    const auto first =
        p.weights.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(d) * nb);
    weights.push_back(std::vector<double>(first, first + static_cast<std::ptrdiff_t>(nb)));
  }
  return {{"id", e.id},
          {"pos_dims", p.pos_dims},
          {"has_orientation", p.has_orientation},
          {"n_basis", p.n_basis},
          {"alpha", p.alpha},
          {"K", p.k},
          {"tau", p.tau},
          {"goal", p.goal},
          {"centres", p.centres},
          {"widths", p.widths},
          {"weights", weights},
          {"start", start_to_json(e.start, p.has_orientation)},
          {"segment",
           {{"demo", e.segment.demo},
            {"trajectory", e.segment.trajectory},
            {"first", e.segment.first},
            {"last", e.segment.last},
            {"t_first", e.segment.t_first},
            {"t_last", e.segment.t_last}}},
          {"dtw", e.dtw},
          {"dtw_per_sample", e.dtw_per_sample}};
}

const char* dtw_kind_name(DtwKind k) {
  return k == DtwKind::Fast ? "fast" : "exact";
}

json settings_to_json(const LearnSettings& s) {
  return {{"epsilon", s.epsilon},
          {"min_split", s.min_split},
          {"basis", s.basis},
          {"alpha", s.alpha},
          {"dtw",
           {{"kind", dtw_kind_name(s.dtw.kind)}, {"band", s.dtw.band}, {"radius", s.dtw.radius}}},
          {"K", s.fit.k},
          {"ridge", s.fit.ridge},
          {"width_factor", s.fit.width_factor},
          {"derivative_half_window", s.fit.derivative_half_window},
          {"orientation_weight", s.orientation_weight},
          {"threads", s.threads},
          {"noise_factor", s.noise_factor},
          {"score_points", s.score_points},
          {"min_condition_samples", s.min_condition_samples},
          {"min_condition_seconds", s.min_condition_seconds},
          {"smooth", s.smooth}};
}

json report_to_json(const LearnReport& r) {
  json trajectories = json::array();
  for (const TrajectoryReport& t : r.trajectories) {
    json attempts = json::array();
    for (const Attempt& a : t.attempts) {
      attempts.push_back({{"first", a.first},
                          {"last", a.last},
                          {"n_basis", a.n_basis},
                          {"alpha", a.alpha},
                          {"dtw", a.dtw},
                          {"dtw_per_sample", a.dtw_per_sample},
                          {"accepted", a.accepted},
                          {"seconds", a.seconds}});
    }
    trajectories.push_back({{"demo", t.demo},
                            {"trajectory", t.trajectory},
                            {"first", t.first},
                            {"last", t.last},
                            {"segments", t.dmps.size()},
                            {"boundaries", t.boundaries},
                            {"dmps", t.dmps},
                            {"attempts", attempts},
                            {"resampled", t.resampled},
                            {"noise_floor", t.noise_floor},
                            {"threshold", t.threshold},
                            {"smoothing_half_window", t.smoothing_half_window},
                            {"smoothed_noise_floor", t.smoothed_noise_floor},
                            {"seconds", t.seconds}});
  }
  json j = {{"settings", settings_to_json(r.settings)},
            {"trajectories", trajectories},
            {"total_seconds", r.total_seconds}};
  if (!r.conditions.empty()) j["conditions"] = conditions_to_json(r.conditions);
  if (!r.bt.is_null()) j["bt"] = r.bt;
  return j;
}

// The first non-finite number under j, as a JSON path; empty when there is none.
std::string find_non_finite(const json& j, const std::string& path) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) return path;
  if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string p = find_non_finite(j[i], path + "[" + std::to_string(i) + "]");
      if (!p.empty()) return p;
    }
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      std::string child = path;
      if (!child.empty()) child += '.';
      child += k;
      std::string p = find_non_finite(v, child);
      if (!p.empty()) return p;
    }
  }
  return {};
}

}  // namespace

json conditions_to_json(const std::vector<ConditionReport>& conditions) {
  json out = json::array();
  for (const ConditionReport& c : conditions) {
    out.push_back({{"feature", c.feature},
                   {"flickers", c.flickers},
                   {"flicker_samples", c.flicker_samples},
                   {"longest_flicker_seconds", c.longest_flicker_seconds},
                   {"shortest_run_seconds", c.shortest_run_seconds},
                   {"proposed_debounce_seconds", c.proposed_debounce_seconds},
                   {"debounce_shared", c.debounce_shared}});
  }
  return out;
}

json model_to_json(const LearnedModel& m) {
  json dmps = json::array();
  for (const DmpEntry& e : m.dmps) dmps.push_back(dmp_to_json(e));
  json actions = json::array();
  for (const ActionChain& a : m.actions) {
    actions.push_back({{"id", a.id},
                       {"dmps", a.dmps},
                       {"conditions", a.conditions},
                       {"demo", a.demo},
                       {"trajectory", a.trajectory}});
  }
  json j = {{"format", kModelFormat},
            {"version", kModelVersion},
            {"features", m.features},
            {"dmps", dmps},
            {"actions", actions}};
  if (m.bt) {
    json bt;
    to_json(bt, *m.bt);
    j["bt"] = bt;
  }
  j["report"] = report_to_json(m.report);
  if (!m.runtime.debounce_us.empty() || m.runtime.max_repeats != 0) {
    j["runtime"] = {{"debounce_us", m.runtime.debounce_us}, {"max_repeats", m.runtime.max_repeats}};
  }
  return j;
}

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

// A JSON value with the path that led to it, for error messages.
class In {
 public:
  In(const json& j, std::string path, const std::string& source)
      : j_(j), path_(std::move(path)), source_(source) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw ModelFileError(source_ + ": " + (path_.empty() ? "top level" : path_) + ": " + message);
  }
  bool has(const char* key) const { return j_.is_object() && j_.contains(key); }
  In operator[](const char* key) const {
    if (!j_.is_object()) fail("expected an object");
    const auto it = j_.find(key);
    const std::string p = path_.empty() ? key : path_ + "." + key;
    if (it == j_.end()) In(j_, p, source_).fail("missing");
    return {*it, p, source_};
  }
  std::size_t size() const {
    if (!j_.is_array()) fail("expected an array");
    return j_.size();
  }
  In at(std::size_t i) const { return {j_[i], path_ + "[" + std::to_string(i) + "]", source_}; }
  const json& raw() const { return j_; }

  double number() const {
    if (!j_.is_number()) fail("expected a number");
    const double v = j_.get<double>();
    if (!std::isfinite(v)) fail("not finite");
    return v;
  }
  double positive() const {
    const double v = number();
    if (!(v > 0)) fail("must be > 0");
    return v;
  }
  std::size_t index() const {
    if (!j_.is_number_unsigned() && !(j_.is_number_integer() && j_.get<long long>() >= 0)) {
      fail("expected a non-negative integer");
    }
    return j_.get<std::size_t>();
  }
  bool boolean() const {
    if (!j_.is_boolean()) fail("expected true or false");
    return j_.get<bool>();
  }
  std::string string() const {
    if (!j_.is_string()) fail("expected a string");
    return j_.get<std::string>();
  }
  std::vector<double> numbers(std::size_t expected) const {
    const std::size_t n = size();
    if (expected != npos && n != expected) {
      fail("expected " + std::to_string(expected) + " numbers, found " + std::to_string(n));
    }
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = at(i).number();
    return v;
  }
  std::vector<std::string> strings() const {
    std::vector<std::string> v(size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = at(i).string();
    return v;
  }
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

 private:
  const json& j_;
  std::string path_;
  const std::string& source_;
};

StartState read_start(const In& in, int pos_dims, bool has_orientation) {
  StartState s;
  const auto pd = static_cast<std::size_t>(pos_dims);
  s.position = in["position"].numbers(pd);
  s.velocity = in["velocity"].numbers(pd);
  if (has_orientation) {
    const std::vector<double> q = in["quaternion"].numbers(4);
    const std::vector<double> w = in["angular_velocity"].numbers(3);
    std::copy(q.begin(), q.end(), s.quaternion.begin());
    std::copy(w.begin(), w.end(), s.angular_velocity.begin());
  }
  return s;
}

DmpEntry read_dmp(const In& in) {
  DmpEntry e;
  DmpParams& p = e.params;
  e.id = in["id"].string();
  if (e.id.empty()) in["id"].fail("empty id");
  const std::size_t pd = in["pos_dims"].index();
  if (pd > 255) in["pos_dims"].fail("at most 255 position dimensions");
  p.pos_dims = static_cast<int>(pd);
  p.has_orientation = in["has_orientation"].boolean();
  if (p.dims() == 0) in["pos_dims"].fail("a DMP needs a position or an orientation");
  const std::size_t nb = in["n_basis"].index();
  if (nb < 1 || nb > 65535) in["n_basis"].fail("must be in 1..65535");
  p.n_basis = static_cast<int>(nb);
  p.alpha = in["alpha"].positive();
  p.k = in["K"].positive();
  p.tau = in["tau"].positive();
  p.goal = in["goal"].numbers(pd + (p.has_orientation ? 4 : 0));
  if (p.has_orientation) {
    double norm2 = 0;
    for (std::size_t i = pd; i < pd + 4; ++i) norm2 += p.goal[i] * p.goal[i];
    if (std::abs(std::sqrt(norm2) - 1.0) > 1e-3) in["goal"].fail("goal quaternion is not unit");
  }
  p.centres = in["centres"].numbers(nb);
  p.widths = in["widths"].numbers(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    if (!(p.centres[i] > 0 && p.centres[i] <= 1) || (i > 0 && p.centres[i] > p.centres[i - 1])) {
      in["centres"].at(i).fail("centres must be non-increasing in (0, 1]");
    }
    if (!(p.widths[i] > 0)) in["widths"].at(i).fail("widths must be > 0");
  }
  const In w = in["weights"];
  if (w.size() != static_cast<std::size_t>(p.dims())) {
    w.fail("expected " + std::to_string(p.dims()) + " rows (one per dimension)");
  }
  for (std::size_t d = 0; d < w.size(); ++d) {
    const std::vector<double> row = w.at(d).numbers(nb);
    p.weights.insert(p.weights.end(), row.begin(), row.end());
  }
  e.start = read_start(in["start"], p.pos_dims, p.has_orientation);
  const In seg = in["segment"];
  e.segment.demo = seg["demo"].string();
  e.segment.trajectory = seg["trajectory"].index();
  e.segment.first = seg["first"].index();
  e.segment.last = seg["last"].index();
  e.segment.t_first = seg["t_first"].number();
  e.segment.t_last = seg["t_last"].number();
  e.dtw = in["dtw"].number();
  e.dtw_per_sample = in["dtw_per_sample"].number();
  return e;
}

DtwKind read_dtw_kind(const In& in) {
  const std::string k = in.string();
  if (k == "exact") return DtwKind::Exact;
  if (k == "fast") return DtwKind::Fast;
  in.fail("expected \"exact\" or \"fast\"");
}

std::vector<ConditionReport> read_conditions(const In& in) {
  std::vector<ConditionReport> out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const In c = in.at(i);
    ConditionReport r;
    r.feature = c["feature"].string();
    r.flickers = c["flickers"].index();
    r.flicker_samples = c["flicker_samples"].index();
    r.longest_flicker_seconds = c["longest_flicker_seconds"].number();
    r.shortest_run_seconds = c["shortest_run_seconds"].number();
    r.proposed_debounce_seconds = c["proposed_debounce_seconds"].number();
    if (c.has("debounce_shared")) r.debounce_shared = c["debounce_shared"].boolean();
    out.push_back(std::move(r));
  }
  return out;
}

LearnReport read_report(const In& in) {
  LearnReport r;
  const In s = in["settings"];
  r.settings.epsilon = s["epsilon"].number();
  r.settings.min_split = s["min_split"].index();
  for (std::size_t i = 0; i < s["basis"].size(); ++i) {
    r.settings.basis.push_back(static_cast<int>(s["basis"].at(i).index()));
  }
  r.settings.alpha = s["alpha"].numbers(In::npos);
  r.settings.dtw.kind = read_dtw_kind(s["dtw"]["kind"]);
  r.settings.dtw.band = s["dtw"]["band"].index();
  r.settings.dtw.radius = s["dtw"]["radius"].index();
  r.settings.fit.k = s["K"].number();
  r.settings.fit.ridge = s["ridge"].number();
  r.settings.fit.width_factor = s["width_factor"].number();
  r.settings.fit.derivative_half_window = static_cast<int>(s["derivative_half_window"].index());
  r.settings.orientation_weight = s["orientation_weight"].number();
  r.settings.threads = static_cast<unsigned>(s["threads"].index());
  if (s.has("noise_factor")) r.settings.noise_factor = s["noise_factor"].number();
  if (s.has("score_points")) r.settings.score_points = s["score_points"].index();
  if (s.has("smooth")) r.settings.smooth = s["smooth"].boolean();
  if (s.has("min_condition_samples")) {
    r.settings.min_condition_samples = s["min_condition_samples"].index();
  }
  if (s.has("min_condition_seconds")) {
    r.settings.min_condition_seconds = s["min_condition_seconds"].number();
  }
  const In trs = in["trajectories"];
  for (std::size_t i = 0; i < trs.size(); ++i) {
    const In t = trs.at(i);
    TrajectoryReport tr;
    tr.demo = t["demo"].string();
    tr.trajectory = t["trajectory"].index();
    tr.first = t["first"].index();
    tr.last = t["last"].index();
    for (std::size_t b = 0; b < t["boundaries"].size(); ++b) {
      tr.boundaries.push_back(t["boundaries"].at(b).index());
    }
    tr.dmps = t["dmps"].strings();
    const In at = t["attempts"];
    for (std::size_t k = 0; k < at.size(); ++k) {
      const In a = at.at(k);
      Attempt x;
      x.first = a["first"].index();
      x.last = a["last"].index();
      x.n_basis = static_cast<int>(a["n_basis"].index());
      x.alpha = a["alpha"].number();
      x.dtw = a["dtw"].number();
      x.dtw_per_sample = a["dtw_per_sample"].number();
      x.accepted = a["accepted"].boolean();
      x.seconds = a["seconds"].number();
      tr.attempts.push_back(x);
    }
    tr.resampled = t["resampled"].boolean();
    if (t.has("noise_floor")) tr.noise_floor = t["noise_floor"].number();
    if (t.has("threshold")) tr.threshold = t["threshold"].number();
    if (t.has("smoothed_noise_floor")) tr.smoothed_noise_floor = t["smoothed_noise_floor"].number();
    if (t.has("smoothing_half_window")) {
      tr.smoothing_half_window = static_cast<int>(t["smoothing_half_window"].index());
    }
    tr.seconds = t["seconds"].number();
    r.trajectories.push_back(std::move(tr));
  }
  if (in.has("conditions")) r.conditions = read_conditions(in["conditions"]);
  r.total_seconds = in["total_seconds"].number();
  if (in.has("bt")) r.bt = in["bt"].raw();
  return r;
}

}  // namespace

// "runtime": {"debounce_us": {feature: us}, "max_repeats": n}; each key optional.
RuntimeGuards read_runtime(const In& in, const std::set<std::string>& features) {
  RuntimeGuards g;
  if (!in.raw().is_object()) in.fail("expected an object");
  if (in.has("debounce_us")) {
    const In d = in["debounce_us"];
    if (!d.raw().is_object()) d.fail("expected an object {feature: microseconds}");
    for (const auto& [name, value] : d.raw().items()) {
      if (features.count(name) == 0) d.fail("unknown feature '" + name + "'");
      const std::size_t us = d[name.c_str()].index();
      if (us > rt::kMaxDebounceUs) {
        d[name.c_str()].fail("debounce " + std::to_string(us) + " us above the limit " +
                             std::to_string(rt::kMaxDebounceUs) + " us");
      }
      g.debounce_us[name] = static_cast<std::uint32_t>(us);
    }
  }
  if (in.has("max_repeats")) {
    const std::size_t n = in["max_repeats"].index();
    if (n > 0xFFFF) in["max_repeats"].fail("above 65535");
    g.max_repeats = static_cast<std::uint16_t>(n);
  }
  return g;
}

LearnedModel model_from_json(const json& j, const std::string& source) {
  const In top(j, "", source);
  if (!j.is_object()) top.fail("expected a JSON object");
  if (!top.has("format") || !j["format"].is_string() || j["format"] != kModelFormat) {
    top.fail(std::string("not a btdmp model (\"format\" must be \"") + kModelFormat + "\")");
  }
  const std::size_t version = top["version"].index();
  if (version != static_cast<std::size_t>(kModelVersion)) {
    top["version"].fail("unsupported version " + std::to_string(version) + " (this build reads " +
                        std::to_string(kModelVersion) + ")");
  }
  LearnedModel m;
  m.features = top["features"].strings();
  const std::set<std::string> feature_set(m.features.begin(), m.features.end());
  if (feature_set.size() != m.features.size()) top["features"].fail("duplicate feature name");

  std::set<std::string> ids;
  const In dmps = top["dmps"];
  for (std::size_t i = 0; i < dmps.size(); ++i) {
    DmpEntry e = read_dmp(dmps.at(i));
    if (!ids.insert(e.id).second) dmps.at(i)["id"].fail("duplicate DMP id '" + e.id + "'");
    m.dmps.push_back(std::move(e));
  }
  const In actions = top["actions"];
  std::set<std::string> action_ids;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const In a = actions.at(i);
    ActionChain c;
    c.id = a["id"].string();
    if (!action_ids.insert(c.id).second) a["id"].fail("duplicate action id '" + c.id + "'");
    c.dmps = a["dmps"].strings();
    if (c.dmps.empty()) a["dmps"].fail("an action needs at least one DMP");
    for (std::size_t k = 0; k < c.dmps.size(); ++k) {
      if (ids.count(c.dmps[k]) == 0) a["dmps"].at(k).fail("unknown DMP id '" + c.dmps[k] + "'");
    }
    const In cond = a["conditions"];
    if (!cond.raw().is_object()) cond.fail("expected an object {feature: value}");
    for (const auto& [name, value] : cond.raw().items()) {
      if (feature_set.count(name) == 0) cond.fail("unknown feature '" + name + "'");
      c.conditions[name] = cond[name.c_str()].number();
    }
    c.demo = a["demo"].string();
    c.trajectory = a["trajectory"].index();
    m.actions.push_back(std::move(c));
  }
  if (top.has("bt") && !j["bt"].is_null()) {
    try {
      BtNode node;
      from_json(j["bt"], node);
      m.bt = std::move(node);
    } catch (const std::exception& e) {
      top["bt"].fail(e.what());
    }
  }
  m.report = read_report(top["report"]);
  if (top.has("runtime")) m.runtime = read_runtime(top["runtime"], feature_set);
  return m;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // A hidden name beside the target, so the rename stays within one file system.
  std::string name = target.filename().string();
  name.insert(name.begin(), '.');
  name.append(".tmp.XXXXXX");
  std::string tmpl = (dir / name).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) {
    throw ModelFileError(path + ": cannot create a temporary file in " + dir.string() + ": " +
                         std::strerror(errno));
  }
  const auto fail = [&](const char* what) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmpl.c_str());
    throw ModelFileError(path + ": " + what + ": " + std::strerror(err));
  };
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0) fail("fsync failed");
  // mkstemp creates the file 0600; a model is an ordinary file (0644 less the umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0) fail("chmod failed");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmpl.c_str());
    throw ModelFileError(path + ": close failed: " + std::strerror(err));
  }
  if (::rename(tmpl.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmpl.c_str());
    throw ModelFileError(path +
                         ": cannot rename the temporary file into place: " + std::strerror(err));
  }
}

void save_model(const LearnedModel& model, const std::string& path) {
  const json j = model_to_json(model);
  const std::string bad = find_non_finite(j, "");
  if (!bad.empty()) throw ModelFileError(path + ": " + bad + ": not finite; model not written");
  write_file_atomically(path, j.dump(1) + "\n");
}

LearnedModel load_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelFileError(path + ": cannot open file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e999
    throw ModelFileError(path + ": not valid JSON: " + e.what());
  }
  return model_from_json(j, path);
}

}  // namespace btdmp::learn
