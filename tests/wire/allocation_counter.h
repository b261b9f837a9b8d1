#pragma once

#include <cstdint>

namespace pipescan::wire::test {

/// Heap allocations (global operator new, all forms) made by any thread of this test binary
/// since it started. The binary replaces the global allocation operators
/// (allocation_counter.cpp) so that tests can show a hot path allocates nothing.
std::uint64_t allocationCount();

}  // namespace pipescan::wire::test
