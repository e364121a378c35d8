// Cortex-M4F smoke program for the generated tables: validates them and plays the model for one
// simulated second. Built by tests/codegen/arm-build.sh (compile and link only; running it needs
// QEMU, which the target issue covers). Returns 0 when the tables validate and the tree acts.
#include "btdmp/rt/controller.hpp"
#include "eq_model.hpp"

namespace {
btdmp::rt::Controller<eq_capacity> controller;
}

int main() {
  if (btdmp::rt::validate(eq_model(), eq_capacity) != btdmp::rt::ModelError::Ok) return 1;
  btdmp::rt::Config config;
  config.limits.max_speed = 1000;
  if (controller.init(eq_model(), config) != btdmp::rt::InitError::Ok) return 2;
  btdmp::rt::Inputs in{};
  in.quaternion[0] = 1;
  bool acted = false;
  for (std::uint32_t k = 0; k < 1000; ++k) {
    in.now_us = std::uint64_t{1000} * (k + 1);
    in.stamp_us = in.now_us;
    btdmp::rt::Outputs out{};
    controller.step(in, out);
    acted = acted || out.active_action != btdmp::rt::kNoAction;
  }
  return acted ? 0 : 3;
}
