// Irradiance of the distant environment: sum_i E_i y_i(n). Mirrors shadeEnvironment().
vec3 prtShadeEnvironment(vec3 n) {
  float y[PRT_SH_COEFFS];
  prtShBasis(n, y);
  vec3 e = vec3(0.0);
  for (int i = 0; i < PRT_SH_COEFFS; ++i) e += y[i] * uEnvironmentSh.irradiance[i].rgb;
  return e;
}
