/* Force-included (-include) into meshopt 0.7's C++ when compiling for
 * wasm32-unknown-unknown. meshopt's own include_wasm32/math.h only maps
 * sqrtf/fabsf to builtins, but meshoptimizer's vendored sources (0.7.0) also
 * call floorf, ceilf, log2f, cosf, frexpf, ldexpf. floorf/ceilf become wasm
 * instructions; the rest become calls that Rust's compiler_builtins (libm
 * port, built by -Zbuild-std) resolves at link time. */
#pragma once
#define floorf(x) __builtin_floorf(x)
#define ceilf(x) __builtin_ceilf(x)
#define log2f(x) __builtin_log2f(x)
#define cosf(x) __builtin_cosf(x)
#define frexpf(x, e) __builtin_frexpf(x, e)
#define ldexpf(x, e) __builtin_ldexpf(x, e)
