#pragma once
// Counting global operator new/delete for "no allocation after set-up" tests. Link
// hil::test_alloc_counter into the test executable (the replacement applies to that executable
// only) and compare allocations() before and after the code under test.

namespace hil::test {

/// Allocations through any global operator new since the program started.
[[nodiscard]] long allocations() noexcept;

}  // namespace hil::test
