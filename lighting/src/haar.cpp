#include <prtlight/lighting/haar.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/lighting/envmap.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <numeric>

#include "core/internal/parallel_for.hpp"
#include <glm/geometric.hpp>

namespace prtlight {

namespace {

bool isPowerOfTwo(int n) {
  return n > 0 && (n & (n - 1)) == 0;
}

void checkSize(int size) {
  if (!isPowerOfTwo(size) || size > 8192)
    throw Error("cube face size must be a power of two up to 8192, got " + std::to_string(size));
}

// Face and face coordinates s, t in [0, 1] of a direction (inverse of cubeFaceDirection).
void directionToFace(const glm::dvec3& r, int& face, double& s, double& t) {
  const double ax = std::abs(r.x), ay = std::abs(r.y), az = std::abs(r.z);
  double sc, tc, ma;
  if (ax >= ay && ax >= az) {
    ma = ax;
    face = r.x > 0 ? kPosX : kNegX;
    sc = r.x > 0 ? -r.z : r.z;
    tc = -r.y;
  } else if (ay >= az) {
    ma = ay;
    face = r.y > 0 ? kPosY : kNegY;
    sc = r.x;
    tc = r.y > 0 ? r.z : -r.z;
  } else {
    ma = az;
    face = r.z > 0 ? kPosZ : kNegZ;
    sc = r.z > 0 ? r.x : -r.x;
    tc = -r.y;
  }
  s = 0.5 * (sc / ma + 1.0);
  t = 0.5 * (tc / ma + 1.0);
}

template <class Sampler> CubeMap buildCube(int size, int sub, const Sampler& sample) {
  CubeMap out;
  out.size = size;
  for (auto& f : out.faces) f = Image(size, size);
  detail::parallelFor(0, 6 * size, [&](int job) {
    const int face = job / size, j = job % size;
    for (int i = 0; i < size; ++i) {
      glm::dvec3 sum(0.0);
      for (int b = 0; b < sub; ++b)
        for (int a = 0; a < sub; ++a) {
          const double sc = 2.0 * (i + (a + 0.5) / sub) / size - 1.0,
                       tc = 2.0 * (j + (b + 0.5) / sub) / size - 1.0;
          sum += sample(glm::normalize(cubeFaceDirection(face, sc, tc)));
        }
      sum /= double(sub * sub);
      float* p = out.faces[face].pixel(i, j);
      p[0] = float(sum.x), p[1] = float(sum.y), p[2] = float(sum.z);
    }
  });
  return out;
}

// Support of coefficient (row, col) of a size x size non-standard Haar layout: origin and side.
void support(int size, int row, int col, int& r0, int& c0, int& side) {
  if (row == 0 && col == 0) {
    r0 = c0 = 0;
    side = size;
    return;
  }
  int half = 1;
  while (half * 2 <= std::max(row, col)) half *= 2;
  side = size / half;
  r0 = (row >= half ? row - half : row) * side;
  c0 = (col >= half ? col - half : col) * side;
}

} // namespace

glm::dvec3 sampleCubeMap(const CubeMap& cube, const glm::dvec3& dir) {
  int face;
  double s, t;
  directionToFace(dir, face, s, t);
  const Image& img = cube.faces[face];
  const double fx = std::clamp(s * cube.size - 0.5, 0.0, cube.size - 1.0);
  const double fy = std::clamp(t * cube.size - 0.5, 0.0, cube.size - 1.0);
  const int x0 = int(fx), y0 = int(fy), x1 = std::min(x0 + 1, cube.size - 1),
            y1 = std::min(y0 + 1, cube.size - 1);
  const double tx = fx - x0, ty = fy - y0;
  auto texel = [&](int x, int y) {
    const float* p = img.pixel(x, y);
    return glm::dvec3(p[0], p[1], p[2]);
  };
  return glm::mix(glm::mix(texel(x0, y0), texel(x1, y0), tx),
                  glm::mix(texel(x0, y1), texel(x1, y1), tx), ty);
}

CubeMap resampleToCube(const Image& latLong, int size) {
  checkSize(size);
  if (latLong.width <= 0 || latLong.height <= 0) throw Error("cannot resample an empty map");
  const int sub = std::max(2, int(std::ceil(double(latLong.width) / 4.0 / size)));
  return buildCube(size, sub, [&](const glm::dvec3& d) { return sampleLatLong(latLong, d); });
}

CubeMap resampleToCube(const CubeMap& cube, int size) {
  checkSize(size);
  checkCubeMap(cube);
  const int sub = std::max(2, (cube.size + size - 1) / size);
  return buildCube(size, sub, [&](const glm::dvec3& d) { return sampleCubeMap(cube, d); });
}

CubeMap rotateCubeMap(const CubeMap& cube, const glm::dmat3& R, double blurRadians) {
  checkCubeMap(cube);
  if (!std::isfinite(blurRadians) || blurRadians < 0.0 || blurRadians > 1.0)
    throw Error("blur must be within 0..1 radians");
  const glm::dmat3 Rt = glm::transpose(R); // light arriving from d after the turn came from R^T d
  if (blurRadians == 0.0)
    return buildCube(cube.size, 2,
                     [&](const glm::dvec3& d) { return sampleCubeMap(cube, Rt * d); });
  // Gaussian on the tangent plane: radii by the inverse CDF of the Rayleigh distribution at
  // stratified probabilities, angles on a golden-angle spiral; equal weights.
  constexpr int kOffsets = 32;
  double radius[kOffsets], angle[kOffsets];
  for (int k = 0; k < kOffsets; ++k) {
    radius[k] = blurRadians * std::sqrt(-2.0 * std::log(1.0 - (k + 0.5) / kOffsets));
    angle[k] = k * std::numbers::pi * (3.0 - std::sqrt(5.0));
  }
  return buildCube(cube.size, 1, [&](const glm::dvec3& d) {
    const glm::dvec3 src = Rt * d;
    const glm::dvec3 t1 = glm::normalize(
        glm::cross(src, std::abs(src.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0)));
    const glm::dvec3 t2 = glm::cross(src, t1);
    glm::dvec3 sum(0.0);
    for (int k = 0; k < kOffsets; ++k)
      sum += sampleCubeMap(cube,
                           src + radius[k] * (std::cos(angle[k]) * t1 + std::sin(angle[k]) * t2));
    return sum / double(kOffsets);
  });
}

void haarForward(float* data, int size, int stride) {
  checkSize(size);
  std::vector<float> tmp(std::size_t(size) * size);
  auto at = [&](int r, int c) -> float& { return data[(std::size_t(r) * size + c) * stride]; };
  for (int s = size; s >= 2; s /= 2) {
    const int h = s / 2;
    for (int i = 0; i < h; ++i)
      for (int j = 0; j < h; ++j) {
        const float a = at(2 * i, 2 * j), b = at(2 * i, 2 * j + 1), c = at(2 * i + 1, 2 * j),
                    d = at(2 * i + 1, 2 * j + 1);
        tmp[std::size_t(i) * s + j] = 0.5f * (a + b + c + d);
        tmp[std::size_t(i) * s + j + h] = 0.5f * (a - b + c - d);
        tmp[std::size_t(i + h) * s + j] = 0.5f * (a + b - c - d);
        tmp[std::size_t(i + h) * s + j + h] = 0.5f * (a - b - c + d);
      }
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) at(i, j) = tmp[std::size_t(i) * s + j];
  }
}

void haarInverse(float* data, int size, int stride) {
  checkSize(size);
  std::vector<float> tmp(std::size_t(size) * size);
  auto at = [&](int r, int c) -> float& { return data[(std::size_t(r) * size + c) * stride]; };
  for (int s = 2; s <= size; s *= 2) {
    const int h = s / 2;
    for (int i = 0; i < h; ++i)
      for (int j = 0; j < h; ++j) {
        const float avg = at(i, j), dh = at(i, j + h), dv = at(i + h, j), dd = at(i + h, j + h);
        tmp[std::size_t(2 * i) * s + 2 * j] = 0.5f * (avg + dh + dv + dd);
        tmp[std::size_t(2 * i) * s + 2 * j + 1] = 0.5f * (avg - dh + dv - dd);
        tmp[std::size_t(2 * i + 1) * s + 2 * j] = 0.5f * (avg + dh - dv - dd);
        tmp[std::size_t(2 * i + 1) * s + 2 * j + 1] = 0.5f * (avg - dh - dv + dd);
      }
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) at(i, j) = tmp[std::size_t(i) * s + j];
  }
}

HaarCube haarTransform(const CubeMap& cube) {
  checkCubeMap(cube);
  checkSize(cube.size);
  HaarCube h{cube};
  for (auto& f : h.coeffs.faces)
    for (int ch = 0; ch < 3; ++ch) haarForward(f.rgb.data() + ch, cube.size, 3);
  return h;
}

CubeMap haarReconstruct(const HaarCube& h) {
  CubeMap out = h.coeffs;
  for (auto& f : out.faces)
    for (int ch = 0; ch < 3; ++ch) haarInverse(f.rgb.data() + ch, out.size, 3);
  return out;
}

namespace {

// sqrt(mean texel solid angle over the support) per coefficient position of a face size, from a
// summed-area table of exact texel solid angles; cached per size (the sizes in use are few).
std::shared_ptr<const std::vector<float>> areaWeights(int size) {
  static std::mutex mutex;
  static std::map<int, std::shared_ptr<const std::vector<float>>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(size); it != cache.end()) return it->second;
  std::vector<double> sat(std::size_t(size + 1) * (size + 1), 0.0);
  auto S = [&](int r, int c) -> double& { return sat[std::size_t(r) * (size + 1) + c]; };
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c)
      S(r + 1, c + 1) = cubeTexelSolidAngle(size, c, r) + S(r, c + 1) + S(r + 1, c) - S(r, c);
  auto w = std::make_shared<std::vector<float>>(std::size_t(size) * size);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      int r0, c0, side;
      support(size, r, c, r0, c0, side);
      const double omega =
          S(r0 + side, c0 + side) - S(r0, c0 + side) - S(r0 + side, c0) + S(r0, c0);
      (*w)[std::size_t(r) * size + c] = float(std::sqrt(omega / (double(side) * side)));
    }
  if (cache.size() > 16) cache.clear();
  cache.emplace(size, w);
  return w;
}

// Marks the k highest scores; ties at the cut go to the lowest positions (deterministic).
void selectTop(const std::vector<float>& score, std::size_t k, std::vector<char>& keep) {
  const std::size_t total = score.size();
  keep.assign(total, 0);
  if (k >= total) {
    std::fill(keep.begin(), keep.end(), 1);
    return;
  }
  if (k == 0) return;
  std::vector<float> sorted = score;
  std::nth_element(sorted.begin(), sorted.begin() + (k - 1), sorted.end(), std::greater<float>());
  const float cut = sorted[k - 1];
  std::size_t taken = 0;
  for (std::size_t p = 0; p < total; ++p)
    if (score[p] > cut) keep[p] = 1, ++taken;
  for (std::size_t p = 0; p < total && taken < k; ++p)
    if (score[p] == cut) keep[p] = 1, ++taken;
}

} // namespace

HaarSelection keepLargest(HaarCube& h, std::size_t k, HaarRanking ranking, HaarChannels channels) {
  const int size = h.coeffs.size;
  const std::size_t perFace = std::size_t(size) * size, total = 6 * perFace;
  const auto weights = ranking == HaarRanking::AreaWeighted ? areaWeights(size) : nullptr;
  auto weight = [&](std::size_t p) { return weights ? (*weights)[p % perFace] : 1.0f; };
  auto value = [&](std::size_t pos, int ch) -> float& {
    return h.coeffs.faces[pos / perFace].rgb[(pos % perFace) * 3 + ch];
  };
  HaarSelection sel;
  std::vector<char> keptAny(total, 0), keep;
  std::vector<float> score(total);
  auto apply = [&](int ch) {
    for (std::size_t p = 0; p < total; ++p) {
      if (!keep[p])
        value(p, ch) = 0.0f;
      else if (value(p, ch) != 0.0f)
        ++sel.kept[ch], keptAny[p] = 1;
    }
  };
  if (channels == HaarChannels::Luminance) {
    for (std::size_t p = 0; p < total; ++p)
      score[p] = weight(p) * (0.2126f * std::abs(value(p, 0)) + 0.7152f * std::abs(value(p, 1)) +
                              0.0722f * std::abs(value(p, 2)));
    selectTop(score, k, keep);
    for (int ch = 0; ch < 3; ++ch) apply(ch);
  } else {
    for (int ch = 0; ch < 3; ++ch) {
      for (std::size_t p = 0; p < total; ++p) score[p] = weight(p) * std::abs(value(p, ch));
      selectTop(score, k, keep);
      apply(ch);
    }
  }
  for (std::size_t p = 0; p < total; ++p)
    if (keptAny[p]) sel.positions.push_back(std::uint32_t(p));
  return sel;
}

std::size_t quantize(HaarCube& h, int bits) {
  if (bits < 2 || bits > 24) throw Error("quantisation bits must be within 2..24");
  const double levels = double((1 << (bits - 1)) - 1);
  std::size_t nonZero = 0;
  for (auto& f : h.coeffs.faces)
    for (int ch = 0; ch < 3; ++ch) {
      float peak = 0.0f;
      for (std::size_t i = ch; i < f.rgb.size(); i += 3) peak = std::max(peak, std::abs(f.rgb[i]));
      if (peak == 0.0f) continue;
      const double scale = peak / levels;
      for (std::size_t i = ch; i < f.rgb.size(); i += 3) {
        if (f.rgb[i] == 0.0f) continue;
        f.rgb[i] = float(std::round(f.rgb[i] / scale) * scale);
        ++nonZero;
      }
    }
  return nonZero * (std::size_t(bits + 7) / 8 + 4) + 6 * 3 * sizeof(float);
}

double relativeL2Error(const CubeMap& a, const CubeMap& b) {
  checkCubeMap(a);
  checkCubeMap(b);
  if (a.size != b.size) throw Error("cube maps differ in size");
  double num = 0.0, den = 0.0;
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < a.size; ++j)
      for (int i = 0; i < a.size; ++i) {
        const double w = cubeTexelSolidAngle(a.size, i, j);
        const float *p = a.faces[f].pixel(i, j), *q = b.faces[f].pixel(i, j);
        for (int c = 0; c < 3; ++c) {
          num += w * double(p[c] - q[c]) * double(p[c] - q[c]);
          den += w * double(p[c]) * double(p[c]);
        }
      }
  return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}

glm::dvec3 cubeIrradiance(const CubeMap& cube, const glm::dvec3& normal) {
  glm::dvec3 e(0.0);
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < cube.size; ++j)
      for (int i = 0; i < cube.size; ++i) {
        const glm::dvec3 d = glm::normalize(cubeTexelDirection(f, cube.size, i, j));
        const double c = glm::dot(normal, d);
        if (c <= 0) continue;
        const float* p = cube.faces[f].pixel(i, j);
        e += cubeTexelSolidAngle(cube.size, i, j) * c * glm::dvec3(p[0], p[1], p[2]);
      }
  return e;
}

} // namespace prtlight

namespace prtlight {

FlickerStats measureFlicker(const CubeMap& cube, const glm::dvec3& axis, int steps,
                            double degreesPerStep, std::size_t keep, double blurRadians,
                            const std::function<void(double)>& progress) {
  if (steps < 2 || steps > 100000) throw Error("flicker steps must be within 2..100000");
  constexpr int kNormals = 64;
  std::vector<glm::dvec3> normals;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < kNormals; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kNormals, s = std::sqrt(1.0 - z * z);
    normals.push_back({s * std::cos(golden * k), z, s * std::sin(golden * k)});
  }
  auto luminance = [](const glm::dvec3& e) { return 0.2126 * e.x + 0.7152 * e.y + 0.0722 * e.z; };
  const glm::dvec3 a = glm::normalize(axis);
  FlickerStats stats;
  std::vector<std::uint32_t> prevKept;
  std::vector<double> prevApprox, prevExact;
  double meanE = 0.0;
  for (int t = 0; t < steps; ++t) {
    if (progress) progress(double(t) / steps);
    const double angle = degreesPerStep * t * std::numbers::pi / 180.0;
    // Rodrigues' rotation matrix about a.
    const double c = std::cos(angle), s = std::sin(angle);
    const glm::dmat3 K(0, a.z, -a.y, -a.z, 0, a.x, a.y, -a.x, 0); // columns
    const glm::dmat3 R = glm::dmat3(1.0) + s * K + (1.0 - c) * (K * K);
    const CubeMap turned = rotateCubeMap(cube, R, blurRadians);
    HaarCube h = haarTransform(turned);
    const HaarSelection sel =
        keepLargest(h, keep, HaarRanking::AreaWeighted, HaarChannels::Luminance);
    const CubeMap approx = haarReconstruct(h);
    stats.meanRelativeL2 += relativeL2Error(turned, approx) / steps;
    std::vector<double> eApprox(kNormals), eExact(kNormals);
    for (int k = 0; k < kNormals; ++k) {
      eApprox[k] = luminance(cubeIrradiance(approx, normals[k]));
      eExact[k] = luminance(cubeIrradiance(turned, normals[k]));
      meanE += eExact[k] / (double(kNormals) * steps);
    }
    if (t > 0) {
      std::vector<std::uint32_t> diff;
      std::set_symmetric_difference(sel.positions.begin(), sel.positions.end(), prevKept.begin(),
                                    prevKept.end(), std::back_inserter(diff));
      const double churn =
          sel.positions.empty() ? 0.0 : double(diff.size()) / (2.0 * double(sel.positions.size()));
      stats.meanChurn += churn / (steps - 1);
      stats.maxChurn = std::max(stats.maxChurn, churn);
      double excess = 0.0;
      for (int k = 0; k < kNormals; ++k)
        excess +=
            std::abs(std::abs(eApprox[k] - prevApprox[k]) - std::abs(eExact[k] - prevExact[k])) /
            kNormals;
      stats.meanExcessChange += excess / (steps - 1);
    }
    prevKept = sel.positions;
    prevApprox = eApprox;
    prevExact = eExact;
  }
  if (meanE > 0) stats.meanExcessChange /= meanE;
  return stats;
}

ShRgb haarReprojectedSh(const CubeMap& cube, const glm::dmat3& R, std::size_t keep,
                        double blurRadians, int order) {
  HaarCube h = haarTransform(rotateCubeMap(cube, R, blurRadians));
  keepLargest(h, keep, HaarRanking::AreaWeighted, HaarChannels::Luminance);
  return projectCubeMap(haarReconstruct(h), order);
}

} // namespace prtlight
