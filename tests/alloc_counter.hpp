// Counts every heap allocation of the test process (operator new is replaced).
#pragma once
#include <atomic>
#include <cstdint>

namespace kinedex::test {
std::uint64_t allocations();
}
