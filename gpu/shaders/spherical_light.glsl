// Spherical lights evaluated per pixel as SH: tau = asin(r/d) (through cos tau = sqrt(d^2-r^2)/d),
// the zonal coefficients 2pi int_{cos tau}^1 P_l = 2pi sin^2 tau P_l'(cos tau)/(l(l+1)) (l >= 1),
// and the Legendre form of the irradiance
//   E(n) = sum_l A_l z_l sqrt((2l+1)/4pi) P_l(n.d).
// Mirrors shadeSphericalLight() in gpu/src/shading.cpp term by term.
vec3 prtShadeSphericalLight(SphericalLight light, vec3 p, vec3 n) {
  vec3 toLight = light.positionRadius.xyz - p;
  float r = light.positionRadius.w;
  float d2 = dot(toLight, toLight);
  // Inside, the sphere fills every direction: cos tau = -1, sin^2 tau = 0, 1 - cos tau = 2.
  float cosTau = -1.0;
  float sinSq = 0.0;
  float oneMinusCos = 2.0;
  vec3 axis = vec3(0.0, 0.0, 1.0);
  if (d2 > r * r) {
    // sin^2 tau = r^2/d^2 exactly, and 1 - cos tau = sin^2 tau / (1 + cos tau): small caps keep
    // their precision (a sun's 1 - cos tau is 1.1e-5).
    float invD = 1.0 / sqrt(d2);
    cosTau = sqrt(d2 - r * r) * invD;
    sinSq = r * r * invD * invD;
    oneMinusCos = sinSq / (1.0 + cosTau);
    axis = toLight * invD;
  }
  float c = dot(n, axis);
  float pt[PRT_SH_ORDER + 1];
  float dt[PRT_SH_ORDER + 1];
  float pn[PRT_SH_ORDER + 1];
  pt[0] = 1.0;
  pt[1] = cosTau;
  dt[0] = 0.0;
  dt[1] = 1.0;
  pn[0] = 1.0;
  pn[1] = c;
  for (int l = 2; l < PRT_SH_ORDER; ++l) {
    pt[l] = (float(2 * l - 1) * cosTau * pt[l - 1] - float(l - 1) * pt[l - 2]) / float(l);
    dt[l] = dt[l - 2] + float(2 * l - 1) * pt[l - 1];
    pn[l] = (float(2 * l - 1) * c * pn[l - 1] - float(l - 1) * pn[l - 2]) / float(l);
  }
  float e = 0.0;
  for (int l = 0; l < PRT_SH_ORDER; ++l) {
    float g = l == 0 ? 2.0 * PRT_PI * oneMinusCos
                     : 2.0 * PRT_PI * sinSq * dt[l] / float(l * (l + 1));
    e += prtClampedCosine(l) * g * (float(2 * l + 1) / (4.0 * PRT_PI)) * pn[l];
  }
  return e * light.radiance.rgb;
}

vec3 prtShadeSphericalLights(vec3 p, vec3 n) {
  vec3 e = vec3(0.0);
  for (int i = 0; i < uSphericalLights.count; ++i) e += prtShadeSphericalLight(uSphericalLights.lights[i], p, n);
  return e;
}
