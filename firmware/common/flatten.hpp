// PAMPC_FLATTEN marks a hot kernel whose callees (Eigen's expression-template helpers above all)
// are all to be inlined into it. GCC 12 at -O3 otherwise keeps some of Eigen's per-packet
// assignment kernels as out-of-line calls inside our fixed-size loops: callgrind showed about
// 30k of 362k instructions per RTI in such calls. GCC and Clang both know the attribute.
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define PAMPC_FLATTEN __attribute__((flatten))
#else
#define PAMPC_FLATTEN
#endif
