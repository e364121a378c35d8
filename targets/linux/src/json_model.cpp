// The model from JSON: learn::load_model, then the tables btdmp sim runs (tools/sim SimModel).
#include "btdmp/linux/json_model.hpp"

#include <exception>

#include "btdmp/gen/tables.hpp"
#include "btdmp/learn/model.hpp"

namespace btdmp::linux_target {

JsonModel::JsonModel() = default;
JsonModel::~JsonModel() = default;

std::string JsonModel::init(const Options& options, const rt::Config& config) {
  try {
    tables_ = std::make_unique<gen::RuntimeTables>(gen::flatten(learn::load_model(options.model)));
  } catch (const std::exception& e) {  // learn's errors start with the path; gen's do not
    const std::string what = e.what();
    return what.rfind(options.model, 0) == 0 ? "model " + what
                                             : "model '" + options.model + "': " + what;
  }
  const rt::Model& model = tables_->model();
  nodes_.assign(model.node_count, rt::NodeState{});
  rt::Capacity capacity = rt::required_capacity(model);
  capacity.trace = 256;
  const rt::Storage storage{
      nodes_.data(), static_cast<std::uint32_t>(nodes_.size()), &trace_.log, nullptr, nullptr, 0,
      filter_.view()};
  const rt::InitResult r = rt::init(core_, model, capacity, config, storage);
  if (r.ok()) return {};
  if (r.error == rt::InitError::BadModel)
    return "model '" + options.model + "': the runtime rejects it: " + gen::describe_error(r.model);
  return "model '" + options.model + "': " + init_error(r);
}

}  // namespace btdmp::linux_target
