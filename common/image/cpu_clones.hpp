#pragma once
// For the few pixel kernels the vectoriser widens: on x86-64 GCC builds each of them twice, for the
// baseline (SSE2, 2 doubles a vector) and for AVX2 (4), and the loader picks one by the CPU (function
// multiversioning: an ifunc), so one binary runs on any x86-64 node and uses the wider vectors where it
// has them. The two give the same results bit for bit: the avx2 target has no FMA, so nothing is
// contracted, and the width of a vector does not change IEEE arithmetic. Elsewhere (other CPUs, Clang)
// a kernel is built once, for the baseline; and under ThreadSanitizer, whose instrumented ifunc resolvers
// run while the loader relocates the program, before TSan's runtime is up, and crash it.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
#define HRR_CLONED_FOR_AVX2 [[gnu::target_clones("avx2", "default")]]
#else
#define HRR_CLONED_FOR_AVX2
#endif
