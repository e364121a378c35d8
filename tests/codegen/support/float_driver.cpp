// The equivalence scenario on the float build of the generated tables (compiled with
// BTDMP_REAL_FLOAT against a float build of the runtime). test_equivalence.cpp runs it and
// compares its output with the offline rollout in double.
//   usage: float_driver [--generated-constants] START_0 .. START_{d-1} -- FEATURE_0 ..
//          FEATURE_{f-1}   (--generated-constants: no RAM for DMP start constants, so the
//          controller uses the generated kDmpConstants, as a firmware does)
//          float_driver --dump-params      (the compiled parameter table, one %a value a line)
// Numbers are read as doubles (hex-float or decimal) and rounded to float; each output line is
// one cycle: "action dmp limited p_0 .. p_{d-1} qw qx qy qz", values in %a (exact).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <type_traits>
#include <vector>

#include "eq_model.hpp"
#include "eq_scenario.hpp"

static_assert(std::is_same_v<btdmp::rt::real, float>, "the float driver needs BTDMP_REAL_FLOAT");

int main(int argc, char** argv) {
  using btdmp::rt::real;
  const btdmp::rt::Model& m = eq_model();
  if (argc == 2 && std::strcmp(argv[1], "--dump-params") == 0) {
    for (std::uint32_t i = 0; i < m.param_count; ++i) std::printf("%a\n", double(m.params[i]));
    return 0;
  }
  std::vector<real> start, features;
  bool after = false;
  const bool generated = argc > 1 && std::strcmp(argv[1], "--generated-constants") == 0;
  for (int i = generated ? 2 : 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--") == 0) {
      after = true;
      continue;
    }
    (after ? features : start).push_back(static_cast<real>(std::strtod(argv[i], nullptr)));
  }
  if (start.size() != eq_capacity.pos_dims || features.size() != m.feature_count) {
    std::fprintf(stderr, "float_driver: expected %d start values and %d features\n",
                 eq_capacity.pos_dims, m.feature_count);
    return 2;
  }
  features.push_back(0);  // keep data() valid for a model without features
  std::vector<btdmp::test::EqSample> out;
  constexpr btdmp::rt::Capacity no_ram_constants = [] {
    btdmp::rt::Capacity c = eq_capacity;
    c.dmps = 0;
    return c;
  }();
  const bool ran =
      generated
          ? btdmp::test::run_eq_scenario<no_ram_constants>(m, start.data(), features.data(), out)
          : btdmp::test::run_eq_scenario<eq_capacity>(m, start.data(), features.data(), out);
  if (!ran) {
    std::fprintf(stderr, "float_driver: the scenario failed\n");
    return 1;
  }
  for (const auto& s : out) {
    std::printf("%u %u %u", s.action, s.dmp, s.limited);
    for (int i = 0; i < eq_capacity.pos_dims; ++i) std::printf(" %a", double(s.position[i]));
    for (int i = 0; i < 4; ++i) std::printf(" %a", double(s.quaternion[i]));
    std::printf("\n");
  }
  return 0;
}
