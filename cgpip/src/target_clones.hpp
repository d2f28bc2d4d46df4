// CGPIP_CLONES: a function compiled twice, for AVX2 and for the x86-64 baseline, the one for the
// running CPU picked at load time; for the kernels' straight min / max and sum loops, which the
// compiler vectorises. Other compilers and CPUs: one plain build.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define CGPIP_CLONES [[gnu::target_clones("avx2", "default")]]
#else
#define CGPIP_CLONES
#endif
