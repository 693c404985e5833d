// Shared constants. PRT_SH_ORDER (2..5) is prepended as a #define line by the loader
// (gl/src/program.cpp) or by the host application; everything C++ also knows comes from
// generated_constants.glsl, which the build prints from the C++ headers.
#include "generated_constants.glsl"
#ifndef PRT_SH_ORDER
#define PRT_SH_ORDER 3
#endif
#define PRT_SH_COEFFS (PRT_SH_ORDER * PRT_SH_ORDER)
