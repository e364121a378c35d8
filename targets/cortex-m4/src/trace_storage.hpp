// The controller's trace on the target: the ring the build asks for (BTDMP_FIRMWARE_TRACE events,
// fw_capacity.trace), or none at all. With none, rt::Storage gets no trace, so the tick pushes no
// events, and no ring or log takes RAM.
#pragma once

#include <cstdint>

#include "btdmp/rt/trace.hpp"

namespace btdmp::fw {

template <std::uint16_t N>
rt::TraceLog* trace_log() {
  static constinit rt::Trace<N> trace{};  // constant-initialised: no guard, no constructor
  return &trace.log;
}

template <>
inline rt::TraceLog* trace_log<0>() {
  return nullptr;
}

}  // namespace btdmp::fw
