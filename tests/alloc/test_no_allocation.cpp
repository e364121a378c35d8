// The runtime allocates nothing after init: global operator new/delete and malloc/free are
// replaced by counting versions, and a million control cycles must leave the counts untouched.
#include <atomic>
#include <cstdlib>
#include <new>

#include <catch2/catch.hpp>

#include "btdmp/rt/controller.hpp"
#include "reference_model.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void __libc_free(void*);

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_frees{0};
}  // namespace

extern "C" void* malloc(std::size_t n) {
  ++g_allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  ++g_allocations;
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  ++g_allocations;
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) {
  if (p != nullptr) ++g_frees;
  __libc_free(p);
}
void* operator new(std::size_t n) {
  void* p = malloc(n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }

using namespace btdmp;

TEST_CASE("the counting allocator sees allocations") {
  const long before = g_allocations;
  int* p = new int(3);
  CHECK(g_allocations == before + 1);
  delete p;
}

TEST_CASE("1,000,000 control cycles allocate nothing") {
  static rt::Controller<test::kReferenceCapacity> ctl;  // static: no stack limits, no heap
  rt::Config config;
  REQUIRE(ctl.init(test::reference_model(true), config) == rt::InitError::Ok);
  rt::Inputs in{};
  rt::Outputs out{};
  for (int i = 0; i < 3; ++i) in.position[i] = test::kReferenceStart[i];
  for (int i = 0; i < 4; ++i) in.quaternion[i] = test::kReferenceStart[3 + i];

  const long allocs = g_allocations;
  const long frees = g_frees;
  long switches = 0;
  std::uint16_t last_action = rt::kNoAction;
  for (long k = 0; k < 1'000'000; ++k) {
    // Change which Sequence applies every 2.5 s and fault once, so starts, preemptions, chain
    // ends, halts and fault recovery all run inside the counted window.
    const int phase = static_cast<int>(k / 2500) % 4;
    for (int f = 0; f < 6; ++f) in.features[f] = (f / 2 == phase % 3) ? 1 : 0;
    in.now_us += 1000;
    in.stamp_us = (k == 400'000) ? 0 : in.now_us;
    ctl.step(in, out);
    if (out.fault != rt::Fault::None) ctl.clear_fault();
    if (out.active_action != last_action) ++switches;
    last_action = out.active_action;
  }
  CHECK(g_allocations - allocs == 0);
  CHECK(g_frees - frees == 0);
  CHECK(switches > 100);  // the window really exercised the switching paths
}
