#include "allocator.h"

#include <cstdlib> // defines __GLIBC__ on glibc systems

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace ltlens::exec {

void tuneAllocator()
{
#if defined(__GLIBC__)
    // Blocks below 32 MB (glibc's largest allowed threshold on 64-bit) come from the heap and
    // are reused; the heap is trimmed only beyond 256 MB of free memory at its top.
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
    mallopt(M_TOP_PAD, 64 * 1024 * 1024);
#endif
}

} // namespace ltlens::exec
