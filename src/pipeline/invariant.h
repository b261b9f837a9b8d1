#pragma once

namespace pipescan::pipeline {

/// Reports a broken invariant (file, line, the condition, why it must hold) as an error of the
/// log's pipeline category and aborts: a programming error, never input (STYLE.md "Errors and
/// input").
[[noreturn]] void invariantFailed(const char* condition, const char* why, const char* file,
                                  int line) noexcept;

}  // namespace pipescan::pipeline

/// Checks a proven invariant of the pipeline's threads, in every build type (unlike assert(),
/// which NDEBUG removes): one predictable branch on the per-item path, so that a slot lost to a
/// bug aborts at once instead of silently starving the pool. `why` says why it holds.
#define PIPESCAN_INVARIANT(condition, why) \
  ((condition) ? static_cast<void>(0)      \
               : ::pipescan::pipeline::invariantFailed(#condition, why, __FILE__, __LINE__))
