// btdmp-controller's model: a learned model.json, turned into runtime tables the way btdmp sim
// does (gen::flatten + gen::RuntimeTables), in storage sized from the model.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "btdmp/linux/daemon.hpp"
#include "btdmp/rt/trace.hpp"

namespace btdmp::gen {
class RuntimeTables;
}

namespace btdmp::linux_target {

class JsonModel : public ModelSource {
 public:
  JsonModel();
  ~JsonModel() override;
  bool builtin() const override { return false; }
  std::string init(const Options& options, const rt::Config& config) override;
  rt::ControllerCore& core() override { return core_; }

 private:
  std::unique_ptr<gen::RuntimeTables> tables_;
  std::vector<rt::NodeState> nodes_;
  rt::Trace<256> trace_{};
  rt::FeatureFilterStorage<rt::kMaxFeatures> filter_{};
  rt::ControllerCore core_{};
};

}  // namespace btdmp::linux_target
