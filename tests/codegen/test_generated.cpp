// The generated C++ tables: compiled into this test by btdmp_add_model (eq_model.hpp/.cpp, from the
// model learned in the build), they must equal the flattened model bit for bit, validate, carry
// the exact capacity and hash, and be written deterministically.
#include <array>
#include <bit>
#include <filesystem>
#include <type_traits>

#include <catch2/catch.hpp>

#include "btdmp/gen/tables.hpp"
#include "btdmp/rt/controller.hpp"
#include "btdmp/rt/dmp.hpp"
#include "codegen_fixtures.hpp"
#include "eq_model.hpp"

namespace {

using namespace btdmp;

using Bits = std::conditional_t<sizeof(rt::real) == 4, std::uint32_t, std::uint64_t>;
bool same_bits(rt::real a, rt::real b) {
  return std::bit_cast<Bits>(a) == std::bit_cast<Bits>(b);
}

std::string write_error(const gen::Tables& t, const std::string& name,
                        const gen::WriteOptions& o = {}) {
  try {
    (void)gen::write_tables(t, name, o);
  } catch (const gen::GenError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("generated: the compiled tables are the flattened model, bit for bit") {
  const gen::Tables t = gen::flatten(learn::load_model(BTDMP_CODEGEN_TEST_MODEL));
  const gen::RuntimeTables r(t);
  const rt::Model& want = r.model();
  const rt::Model& got = eq_model();

  REQUIRE(got.node_count == want.node_count);
  for (std::uint16_t i = 0; i < got.node_count; ++i) {
    INFO("node " << i);
    CHECK(got.nodes[i].kind == want.nodes[i].kind);
    CHECK(got.nodes[i].first_child == want.nodes[i].first_child);
    CHECK(got.nodes[i].child_count == want.nodes[i].child_count);
    CHECK(got.nodes[i].arg == want.nodes[i].arg);
  }
  REQUIRE(got.condition_count == want.condition_count);
  for (std::uint16_t i = 0; i < got.condition_count; ++i) {
    CHECK(got.conditions[i].feature == want.conditions[i].feature);
    CHECK(got.conditions[i].op == want.conditions[i].op);
    CHECK(same_bits(got.conditions[i].threshold, want.conditions[i].threshold));
  }
  REQUIRE(got.action_count == want.action_count);
  for (std::uint16_t i = 0; i < got.action_count; ++i) {
    CHECK(got.actions[i].first == want.actions[i].first);
    CHECK(got.actions[i].count == want.actions[i].count);
  }
  REQUIRE(got.action_dmp_count == want.action_dmp_count);
  for (std::uint16_t i = 0; i < got.action_dmp_count; ++i) {
    CHECK(got.action_dmps[i] == want.action_dmps[i]);
  }
  REQUIRE(got.dmp_count == want.dmp_count);
  for (std::uint16_t i = 0; i < got.dmp_count; ++i) {
    const rt::DmpSpec& a = got.dmps[i];
    const rt::DmpSpec& b = want.dmps[i];
    CHECK(a.pos_dims == b.pos_dims);
    CHECK(a.has_orientation == b.has_orientation);
    CHECK(a.n_basis == b.n_basis);
    CHECK(same_bits(a.alpha, b.alpha));
    CHECK(same_bits(a.k, b.k));
    CHECK(same_bits(a.tau, b.tau));
    CHECK(a.goal_offset == b.goal_offset);
    CHECK(a.basis_offset == b.basis_offset);
    CHECK(a.weight_offset == b.weight_offset);
  }
  REQUIRE(got.param_count == want.param_count);
  std::size_t differing = 0;
  for (std::uint32_t i = 0; i < got.param_count; ++i) {
    if (!same_bits(got.params[i], want.params[i])) ++differing;
  }
  CHECK(differing == 0);
  CHECK(got.feature_count == want.feature_count);
  CHECK(got.hash == t.hash);
  CHECK(eq_model_hash == t.hash);

  CHECK(eq_capacity.nodes == t.capacity.nodes);
  CHECK(eq_capacity.basis == t.capacity.basis);
  CHECK(eq_capacity.pos_dims == t.capacity.pos_dims);
  CHECK(eq_capacity.features == t.capacity.features);
  CHECK(eq_capacity.trace == t.capacity.trace);
  CHECK(eq_capacity.depth == t.capacity.depth);
  CHECK(eq_capacity.dmps == t.capacity.dmps);
  CHECK(rt::validate(got, eq_capacity) == rt::ModelError::Ok);

  REQUIRE(eq_feature_count == t.features.size());
  for (std::size_t i = 0; i < t.features.size(); ++i) CHECK(t.features[i] == eq_feature_names[i]);
  REQUIRE(eq_action_count == t.action_ids.size());
  for (std::size_t i = 0; i < t.action_ids.size(); ++i) CHECK(t.action_ids[i] == eq_action_ids[i]);
  REQUIRE(eq_dmp_count == t.dmp_ids.size());
  for (std::size_t i = 0; i < t.dmp_ids.size(); ++i) CHECK(t.dmp_ids[i] == eq_dmp_ids[i]);
}

namespace {

// The real-valued fields of a DmpConstants, in declaration order.
std::array<rt::real, 17> scalars(const rt::DmpConstants& k) {
  return {k.tau_scale, k.dt,      k.tau,        k.inv_tau,   k.d,         k.phi[0],
          k.phi[1],    k.phi[2],  k.phi[3],     k.gamma0[0], k.gamma0[1], k.gamma1[0],
          k.gamma1[1], k.s_decay, k.phase_rate, k.inv_sum,   k.inv_sum1};
}

bool same_constants(const rt::DmpConstants& a, const rt::DmpConstants& b, std::uint8_t dims) {
  bool same = a.spec == b.spec && a.full_scan == b.full_scan && a.basis_lo == b.basis_lo &&
              a.basis_hi == b.basis_hi && a.basis_lo1 == b.basis_lo1 && a.basis_hi1 == b.basis_hi1;
  const std::array<rt::real, 17> x = scalars(a), y = scalars(b);
  for (std::size_t i = 0; i < x.size(); ++i) same = same && same_bits(x[i], y[i]);
  for (std::uint8_t i = 0; i < dims; ++i) {
    same = same && same_bits(a.acc[i], b.acc[i]) && same_bits(a.acc1[i], b.acc1[i]);
  }
  same = same && a.goal_ready == b.goal_ready;
  for (int i = 0; i < 4 && a.goal_ready; ++i) same = same && same_bits(a.q_goal[i], b.q_goal[i]);
  return same;
}

rt::ControllerCore& core_without_ram_constants(std::uint32_t period_us) {
  static rt::ControllerCore core;
  static rt::NodeState nodes[eq_capacity.nodes];
  static rt::FeatureFilterStorage<eq_capacity.features> filter;
  rt::Config config;
  config.period_us = period_us;
  REQUIRE(
      rt::init(core, eq_model(), eq_capacity, config,
               rt::Storage{nodes, eq_capacity.nodes, nullptr, nullptr, nullptr, 0, filter.view()})
          .ok());
  return core;
}

}  // namespace

// The generator runs dmp_prepare() in this build's rt::real (tests/codegen builds the generated
// variant of that type), so the compiled constants are its results exactly.
TEST_CASE("generated: kDmpConstants are dmp_prepare()'s at 1000 us, and init uses them") {
  const rt::Model& m = eq_model();
  REQUIRE(m.dmp_count > 0);
  REQUIRE(m.dmp_constants != nullptr);
  for (std::uint16_t d = 0; d < m.dmp_count; ++d) {
    INFO("DMP " << d);
    rt::DmpConstants want;
    rt::DmpDim scratch[rt::kMaxPosDims + 3];
    REQUIRE(rt::dmp_prepare(want, m.dmps[d], m.params, 1, rt::period_seconds(1000), scratch,
                            rt::kMaxPosDims + 3) == rt::DmpError::Ok);
    CHECK(same_constants(m.dmp_constants[d], want, rt::dmp_dim_count(m.dmps[d])));
  }
  // No RAM for constants: the generated ones at their period, none (each start computes its
  // own) at another.
  CHECK(core_without_ram_constants(1000).dmp_constants == m.dmp_constants);
  CHECK(core_without_ram_constants(2000).dmp_constants == nullptr);
}

TEST_CASE("generated: output is deterministic") {
  const learn::LearnedModel m = learn::load_model(BTDMP_CODEGEN_TEST_MODEL);
  gen::WriteOptions o;
  o.source = "eq_model.json";
  const gen::GeneratedFiles a = gen::write_tables(gen::flatten(m), "eq", o);
  const gen::GeneratedFiles b = gen::write_tables(gen::flatten(m), "eq", o);
  CHECK(a.header == b.header);
  CHECK(a.source == b.source);

  // Through model.json again (save, load): the same bytes.
  const std::string scratch = BTDMP_CODEGEN_SCRATCH;
  std::filesystem::create_directories(scratch);
  learn::save_model(m, scratch + "/again.json");
  const gen::GeneratedFiles c =
      gen::write_tables(gen::flatten(learn::load_model(scratch + "/again.json")), "eq", o);
  CHECK(c.header == a.header);
  CHECK(c.source == a.source);

  // What the build generated (btdmp codegen via btdmp_add_model) is this text.
  const gen::Tables t = gen::generate_files(BTDMP_CODEGEN_TEST_MODEL, "eq", scratch + "/gen");
  CHECK(test::read_text(scratch + "/gen/eq_model.hpp") == a.header);
  CHECK(test::read_text(scratch + "/gen/eq_model.cpp") == a.source);
  CHECK(t.hash == eq_model_hash);
}

TEST_CASE("generated: scalar variants and the static_asserts that guard them") {
  const gen::Tables t = gen::flatten(test::hand_model());
  gen::WriteOptions o;
  const std::string both = gen::write_tables(t, "hand", o).source;
  CHECK(both.find("#if defined(BTDMP_REAL_FLOAT)") != std::string::npos);
  CHECK(both.find("std::is_same_v<btdmp::rt::real, float>") != std::string::npos);
  CHECK(both.find("std::is_same_v<btdmp::rt::real, double>") != std::string::npos);
  o.reals = gen::RealVariants::Double;
  const std::string only_double = gen::write_tables(t, "hand", o).source;
  CHECK(only_double.find("hand tables were generated for double only") != std::string::npos);
  CHECK(only_double.find("rt::real, float>") == std::string::npos);
  // A value float cannot hold: the float variant is refused, the double one is fine.
  gen::Tables huge = t;
  huge.params[huge.dmps[0].basis_offset + 2] = 1e39;  // a width
  o.reals = gen::RealVariants::Both;
  CHECK(write_error(huge, "hand", o) ==
        "DMP 'd0': a basis centre or width is not a positive finite float");
  o.reals = gen::RealVariants::Double;
  CHECK(write_error(huge, "hand", o) == "no error");
}

TEST_CASE("generated: model names must make identifiers") {
  CHECK(gen::valid_model_name("scoop"));
  CHECK(gen::valid_model_name("Scoop_2"));
  CHECK_FALSE(gen::valid_model_name(""));
  CHECK_FALSE(gen::valid_model_name("2scoop"));
  CHECK_FALSE(gen::valid_model_name("_scoop"));
  CHECK_FALSE(gen::valid_model_name("sc__oop"));
  CHECK_FALSE(gen::valid_model_name("scoop_"));
  CHECK_FALSE(gen::valid_model_name("sco-op"));
  CHECK_FALSE(gen::valid_model_name(std::string(65, 'a')));
  CHECK(write_error(gen::flatten(test::hand_model()), "a-b") ==
        "model name 'a-b' is not usable as a C++ identifier prefix ([A-Za-z][A-Za-z0-9_]*, no "
        "'__', no trailing '_', at most 64 characters)");
}

TEST_CASE("generated: names and comments cannot break the generated code") {
  learn::LearnedModel m = test::hand_model();
  m.features[0] =
      "quote\" back\\slash ?"
      "?= tab\t\xc3\xa9";
  m.bt->children[0].children[0].feature = m.features[0];
  m.bt->children[2].children[0].feature = m.features[0];
  m.bt->name = "ends in a backslash \\";
  const gen::GeneratedFiles f = gen::write_tables(gen::flatten(m), "hand");
  CHECK(f.header.find("\"quote\\\" back\\\\slash \\077\\077= tab\\011\\303\\251\"") !=
        std::string::npos);
  // Comments carry no backslash (a trailing one would continue the comment onto the next line).
  for (std::size_t p = f.source.find("//"); p != std::string::npos;
       p = f.source.find("//", p + 1)) {
    const std::size_t end = f.source.find('\n', p);
    CHECK(f.source.substr(p, end - p).find('\\') == std::string::npos);
  }
}
