// Declarations shared by the DMP integrator's sources (internal). The integrator is split by
// concern: dmp.cpp (start, step, read: the public entry points), dmp_exp.hpp (the bounded
// exponential behind the phase and the bases), dmp_transition.cpp (the exact transition over a
// step), dmp_basis.hpp / .cpp (the basis window and the weighted basis sum) and dmp_so3.cpp (the
// orientation DMP on the log error). The derivation of every formula is in docs/dmp.md; comments
// name its sections ("see §...").
#pragma once

#include <cstdint>
#include <type_traits>

#include "btdmp/rt/dmp.hpp"

namespace btdmp::rt::detail {

inline constexpr real kOne = real(1);
inline constexpr real kHalf = real(0.5);
// rt::real's bits as an unsigned integer (std::bit_cast): exponent arithmetic, bitwise equality.
using Bits = std::conditional_t<sizeof(real) == sizeof(float), std::uint32_t, std::uint64_t>;

// Fills st.phi, st.gamma0, st.gamma1, st.phase_rate and st.s_decay for the step dt
// (dmp_transition.cpp).
void compute_transition(DmpState& st, real alpha, real dt);

// Sets the orientation dims from start.quaternion and start.angular_velocity and st.q_goal from
// goal_q (w, x, y, z) normalised: the prepared start's q_goal when `prepared` (start.prepared is
// for this start), it is goal_ready and the goal is not overridden (the same values, bit for
// bit); BadStart for a zero or non-finite quaternion (dmp_so3.cpp).
DmpError start_orientation(DmpState& st, const DmpSpec& spec, const real* goal_q, bool prepared,
                           const DmpStart& start);

// so3::normalised(q, out), out of line (dmp_so3.cpp): the one copy of it in the DMP's flash, for
// the start quaternion, the goal and dmp_prepare()'s unit goal.
bool unit_quaternion(const real* q, real* out);

// The quaternion, angular velocity and angular acceleration of the orientation dims (dmp_so3.cpp).
void read_orientation(const DmpState& st, const DmpOutput& out);

}  // namespace btdmp::rt::detail
