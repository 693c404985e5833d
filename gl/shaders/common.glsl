// Shared constants. PRT_SH_ORDER (2..5), PRT_MAX_SPHERICAL_LIGHTS and PRT_MAX_PROBE_SAMPLES are
// prepended as #define lines by the loader (gl/src/program.cpp) or by the host application.
#ifndef PRT_SH_ORDER
#define PRT_SH_ORDER 3
#endif
#ifndef PRT_MAX_SPHERICAL_LIGHTS
#define PRT_MAX_SPHERICAL_LIGHTS 16
#endif
#ifndef PRT_MAX_PROBE_SAMPLES
#define PRT_MAX_PROBE_SAMPLES 8
#endif
#define PRT_SH_COEFFS (PRT_SH_ORDER * PRT_SH_ORDER)
#define PRT_PI 3.14159265358979

// Clamped-cosine factors A_l for l < 5 (Ramamoorthi & Hanrahan 2001); mirrors clampedCosineFactorF.
float prtClampedCosine(int l) {
  const float a[5] = float[5](PRT_PI, 2.0 * PRT_PI / 3.0, PRT_PI / 4.0, 0.0, -PRT_PI / 24.0);
  return a[l];
}
