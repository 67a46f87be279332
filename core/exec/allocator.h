#pragma once

namespace ltlens::exec {

// Keeps freed memory in the process instead of returning it to the kernel at once. LibTorch
// allocates and frees blocks of a few hundred kilobytes for every minibatch; with glibc's default
// (dynamic) mmap threshold those can come from fresh mmap pages each time, and the page faults
// cost more than the arithmetic (PPO on one map ran at 10k instead of 37k steps/s, a third of
// the time in the kernel). Call once at program start; a no-op on non-glibc systems.
void tuneAllocator();

} // namespace ltlens::exec
