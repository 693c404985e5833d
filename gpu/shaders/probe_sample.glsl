// Per-object probe samples (the seed's "single sample, extrapolate to every vertex" and "multiple
// samples with gradients"): each sample is extrapolated to q as c + grad(c).(q - p_k) (Annen04),
// blended with weights 1/(|q - p_k|^2 + PRT_PROBE_WEIGHT_EPSILON) normalised to sum 1, and evaluated at n.
// Mirrors shadeProbeSamples().
vec3 prtShadeProbeSamples(vec3 q, vec3 n) {
  if (uProbeSamples.count <= 0) return vec3(0.0);
  float y[PRT_SH_COEFFS];
  prtShBasis(n, y);
  vec3 sum = vec3(0.0);
  float weightSum = 0.0;
  for (int k = 0; k < uProbeSamples.count; ++k) {
    vec3 d = q - uProbeSamples.samples[k].position.xyz;
    float w = 1.0 / (dot(d, d) + PRT_PROBE_WEIGHT_EPSILON);
    vec3 e = vec3(0.0);
    for (int i = 0; i < PRT_SH_COEFFS; ++i) {
      vec3 c = uProbeSamples.samples[k].coeffs[i].rgb + d.x * uProbeSamples.samples[k].gradX[i].rgb +
               d.y * uProbeSamples.samples[k].gradY[i].rgb + d.z * uProbeSamples.samples[k].gradZ[i].rgb;
      e += y[i] * c;
    }
    sum += w * e;
    weightSum += w;
  }
  return sum / weightSum;
}
