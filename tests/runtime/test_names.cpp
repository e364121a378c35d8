// Every value of every enum the runtime exposes has its own name: to_string() for people and,
// for the faults, short_name() for reports. The value lists are written out here, by hand, so a
// value added to an enum without a name fails (its name is the fallback or another's).
#include <cstring>
#include <initializer_list>
#include <set>
#include <string>

#include <catch2/catch.hpp>

#include "btdmp/rt/controller.hpp"
#include "btdmp/rt/trace.hpp"
#include "btdmp/rt/vocabulary.hpp"

namespace {

using namespace btdmp::rt;

// Names of `values` under `name`: none empty, none the fallback, no two alike.
template <class E, class F>
void check_names(std::initializer_list<E> values, F name, const char* fallback) {
  std::set<std::string> seen;
  for (const E v : values) {
    const std::string s = name(v);
    INFO("value " << static_cast<int>(v) << " is named '" << s << "'");
    CHECK(!s.empty());
    CHECK(s != fallback);
    CHECK(seen.insert(s).second);
  }
}

// Kebab-case: lower-case words joined by single hyphens.
bool kebab(const std::string& s) {
  if (s.empty() || s.front() == '-' || s.back() == '-') return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c == '-' && s[i - 1] != '-');
    if (!ok) return false;
  }
  return true;
}

constexpr std::initializer_list<Fault> kFaults = {
    Fault::None,           Fault::InvalidInput, Fault::StaleInput, Fault::ClockNotMonotonic,
    Fault::DmpStartFailed, Fault::NoProgress,   Fault::External};

}  // namespace

TEST_CASE("every fault has a sentence and a short kebab-case name of its own") {
  check_names(
      kFaults, [](Fault f) { return to_string(f); }, "unknown fault");
  check_names(
      kFaults, [](Fault f) { return short_name(f); }, "unknown");
  for (const Fault f : kFaults) {
    INFO(short_name(f));
    CHECK(kebab(short_name(f)));
  }
  CHECK(std::strcmp(short_name(Fault::StaleInput), "stale-input") == 0);
  CHECK(std::strcmp(short_name(static_cast<Fault>(0x3F)), "unknown") == 0);
}

TEST_CASE("init errors, step results, trace kinds, statuses and DMP errors have own names") {
  check_names(
      {InitError::Ok, InitError::BadModel, InitError::BadConfig, InitError::BadStorage},
      [](InitError e) { return to_string(e); }, "unknown init error");
  check_names(
      {StepResult::Running, StepResult::Success, StepResult::Failure, StepResult::Fault},
      [](StepResult r) { return to_string(r); }, "?");
  check_names(
      {TraceKind::NodeStatus, TraceKind::ActionSwitch, TraceKind::Fault, TraceKind::TickRepeat},
      [](TraceKind k) { return to_string(k); }, "?");
  check_names(
      {Status::Idle, Status::Running, Status::Success, Status::Failure},
      [](Status s) { return to_string(s); }, "?");
  check_names(
      {DmpError::Ok, DmpError::TooManyDims, DmpError::BadStart, DmpError::BadStep},
      [](DmpError e) { return to_string(e); }, "unknown DMP error");
}
