#pragma once

#include <cstdint>

namespace pipescan::bench {

/// Number of global operator new calls so far in this process (counted by the replacement
/// operators in allocation_counter.cpp, linked into each bench). Thread-safe.
std::uint64_t allocationCount();

}  // namespace pipescan::bench
