/* jemalloc options compiled into the xsect executables (cmake/xsect_dependencies.cmake,
 * xsect::allocator). Freed pages are kept for reuse instead of being returned to the
 * system after a decay time: on 100 oblique sections the returns (madvise + TLB flushes,
 * expensive in a VM) were ~11% of the run; keeping them cut user+sys CPU from 107 to 82 s
 * and raised the peak RSS from 2.78 to 3.29 GB (docs/core-performance.md, "Allocator").
 * thp:always asks for transparent huge pages on jemalloc's memory (madvise; nothing where
 * the system has THP off): oblique 20 sections 19,282 -> 3,680 page faults and 1.37 -> 1.13 s
 * CPU, parallel 0.71 -> 0.59 s, fan 2.74 -> 2.55 s, orthogonal 0.47 -> 0.41 s (min of 3,
 * interleaved); peak RSS +6-10% (oblique 111 -> 125 MB; 100 oblique 2.32 -> 2.41 GB, no
 * faster there). The MALLOC_CONF environment variable overrides this (jemalloc reads it after this
 * string), e.g. MALLOC_CONF=dirty_decay_ms:10000,muzzy_decay_ms:0 for jemalloc's defaults. */
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1,thp:always";
