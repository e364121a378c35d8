// The runtime scalar type. Host builds use double; the Cortex-M4F build defines BTDMP_REAL_FLOAT
// because its FPU is single precision only.
#pragma once

namespace btdmp::rt {

#if defined(BTDMP_REAL_FLOAT)
using real = float;
#else
using real = double;
#endif

}  // namespace btdmp::rt
