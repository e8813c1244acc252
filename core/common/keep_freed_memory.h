// keepFreedMemory: a process-wide allocator policy for the native executables (CLI, benchmarks),
// called first thing in main(). Not in the core library's code paths: a library must not change
// its host's allocator.
//
// glibc serves a large allocation (above a threshold that adapts up to 32 MB) with its own mmap
// and returns it to the system on free, and trims the heap top above 128 KB. The solver's stages
// allocate and free vectors and factors of tens to hundreds of MB again and again (every
// factorization, every Gauss–Newton iteration), so every one of them faults its pages in afresh;
// on the shared VMs this project runs on a page fault is dear (perf on igea's pipeline: ~17 % of
// the metric stage's samples in the kernel's page-fault path, ~4 s CPU of the whole run in page
// faults and the memset/memmove that trigger them). Serving everything from the heap and never
// trimming it reuses the pages. Measured (bench_quads igea → 20k quads, 3 interleaved pairs,
// same binary, idle machine): 16.75 / 16.70 / 16.85 s → 13.88 / 13.82 / 13.87 s (metric 4.1 →
// 3.6 s, parameterization 9.5 → 7.8 s), peak RSS 739 → 786 MB. The wasm build already behaves so
// (its heap only grows), so this also makes the native/wasm ratios of the benchmarks fair.
#pragma once
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace mf {

inline void keepFreedMemory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);                       // no chunk gets its own mapping: all from the heap
  mallopt(M_TRIM_THRESHOLD, 0x7fffffff);        // and freed memory stays there (≈ 2 GB of free top before a trim)
#endif
}

}  // namespace mf
