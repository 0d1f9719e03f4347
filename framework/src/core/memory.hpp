// The memory a problem would need, estimated before the large allocations (the regressor's Gram
// matrices, an objective's Gram matrices or per-sample rows) and refused above a limit, so that
// a problem too large for the machine is bad input naming its size (exit 2), not std::bad_alloc.
#pragma once

#include <string>

namespace cfw {

// The limit in bytes: CFW_MEMORY_LIMIT (bytes, or with a suffix K, M, G or T: powers of 1024),
// else the lesser of 8 GiB and half the physical memory (docs/commands.md, "Memory").
double memory_limit();

// Throws InputError when `bytes` (what `what` needs) exceeds memory_limit().
void require_memory(double bytes, const std::string& what);

}  // namespace cfw
