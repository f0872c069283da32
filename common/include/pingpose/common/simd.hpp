#pragma once

// Function multi-versioning, x86-64 only. target_clones names x86 ISA levels ("avx2",
// "arch=x86-64-v3"), which compilers for other architectures reject; there the function is
// compiled once for the target's baseline (NEON is part of the aarch64 baseline), and the
// result is the same function.
//
// Usage, in front of a function definition: PINGPOSE_TARGET_CLONES("avx2", "default")
#if defined(__x86_64__) && defined(__GNUC__)
#define PINGPOSE_TARGET_CLONES(...) __attribute__((target_clones(__VA_ARGS__)))
#else
#define PINGPOSE_TARGET_CLONES(...)
#endif
