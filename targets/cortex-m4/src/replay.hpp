// Recorded inputs for selftest_replay.elf (tools/replay_to_cpp writes the data).
#pragma once

#include <cstdint>

namespace btdmp::fw {

struct ReplayCycle {
  std::uint64_t now_us, stamp_us;
  float position[3], quaternion[4], features[8];
  // The host (double) build's command in this cycle: position and orientation (w, x, y, z).
  float expected[3], expected_quaternion[4];
};
struct ReplayEpisode {
  const ReplayCycle* cycles;
  std::uint32_t count;
};
struct ReplayConfig {
  std::uint32_t period_us, bt_divisor;
  float tau_scale;
  std::uint32_t watchdog_us, end_hold_us;
  float max_speed, max_acceleration, max_angular_speed, max_angular_acceleration;
  float box_min[3], box_max[3];
};

extern const ReplayEpisode kReplayEpisodes[];
extern const unsigned kReplayEpisodeCount;
extern const ReplayConfig kReplayConfig;

}  // namespace btdmp::fw
