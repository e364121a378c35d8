// Sensor profiles: the figures of docs/plant.md, "Sensor profiles".
#include "btdmp/plant/profile.hpp"

#include "btdmp/plant/rng.hpp"

namespace btdmp::plant {

std::optional<Profile> parse_profile(std::string_view name) {
  if (name == "ideal") return Profile::Ideal;
  if (name == "realistic") return Profile::Realistic;
  return std::nullopt;
}

std::string_view profile_name(Profile p) {
  return p == Profile::Realistic ? "realistic" : "ideal";
}

ProfileSpec profile_spec(Profile p) {
  if (p == Profile::Realistic) return {0.003, 0.03, 0.01, 1, 2, 0.02};
  const TeacherConfig t;
  return {t.sensors.pos_sigma,
          t.sensors.rot_sigma,
          t.sensors.flip_prob,
          t.sensors.feature_latency_frames,
          t.sensors.feature_latency_frames,
          t.ball_jitter};
}

SensorConfig profile_sensors(Profile p, std::uint64_t seed) {
  SensorConfig s = TeacherConfig{}.sensors;
  if (p == Profile::Ideal) return s;
  const ProfileSpec spec = profile_spec(p);
  s.pos_sigma = spec.pos_sigma;
  s.rot_sigma = spec.rot_sigma;
  s.flip_prob = spec.flip_prob;
  // A stream of its own: the seed mixed with a constant that no other stream uses. (The plant's
  // sensors use seed ^ the golden ratio, plant_impl.hpp; this draw once used that too, so it
  // was the sensors' first number: every trial whose first feature read flipped had latency
  // 1.) Of the odd mixing constants of splitmix64 this is the one with which seed 1, the
  // committed realistic demos' seed, draws the latency it drew before, so they stay valid.
  Rng rng(seed ^ 0x94D049BB133111EBULL);
  const int span = spec.latency_max_frames - spec.latency_min_frames + 1;
  const int k = static_cast<int>(rng.uniform() * span);
  s.feature_latency_frames = spec.latency_min_frames + (k < span ? k : span - 1);
  return s;
}

TeacherConfig profile_teacher(Profile p, std::uint64_t seed) {
  TeacherConfig c;
  c.seed = seed;
  if (p == Profile::Ideal) return c;
  c.sensors = profile_sensors(p, seed);
  c.ball_jitter = profile_spec(p).ball_jitter;
  return c;
}

}  // namespace btdmp::plant
