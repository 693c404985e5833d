#include <prtlight/io/coeffs_json.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include <charconv>

#include <nlohmann/json.hpp>

#include "strict_json.hpp"

namespace prtlight::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The shortest decimal that reads back to the same double (std::to_chars guarantees it; nlohmann's
// Grisu2 round-trips but now and then prints 17 digits, 0.0068388702000000004 for 0.0068388702);
// -0 prints as 0. The forms to_chars picks (1e-05, 123.5) are all valid JSON numbers.
std::string number(double v) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v == 0.0 ? 0.0 : v).ptr;
  return std::string(text, end);
}

std::string rowsJson(const ShRgb& c) {
  std::string s = "[";
  for (std::size_t i = 0; i < c.coeffs.size(); ++i) {
    if (i) s += ",\n  ";
    s += "[" + number(c.coeffs[i].x) + ", " + number(c.coeffs[i].y) + ", " + number(c.coeffs[i].z) +
         "]";
  }
  return s + "]";
}

} // namespace

std::string coeffsToJson(const ShRgb& c) {
  for (const auto& v : c.coeffs)
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      throw Error("refusing to write non-finite SH coefficients");
  return "{\"order\": " + std::to_string(c.order) + ", \"convention\": \"" +
         conventionName(c.convention) + "\",\n \"coeffs\": " + rowsJson(c) + "}\n";
}

namespace {

json parseObject(const std::string& text) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw Error("coefficient file is empty");
  json j;
  try {
    j = detail::parseStrictJson(text);
  } catch (const json::exception& e) { // parse errors and number overflow alike
    throw Error(std::string("coefficient JSON is malformed: ") + e.what());
  } catch (const Error& e) {
    throw Error(std::string("coefficient JSON: ") + e.what());
  }
  if (!j.is_object()) throw Error("coefficient JSON must be an object");
  return j;
}

// A misspelt key ("Sun", "conventon") would be dropped and the file read differently: refused.
void onlyKeys(const json& j, const std::string& where, std::initializer_list<const char*> keys) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    std::string all;
    for (const char* k : keys) {
      known = known || it.key() == k;
      all += std::string(all.empty() ? "" : ", ") + "\"" + k + "\"";
    }
    if (!known)
      throw Error("coefficient JSON: " + where + "unknown key \"" + it.key() + "\" (known: " + all +
                  ")");
  }
}

ShRgb coeffsFromObject(const json& j);

json lightToJson(const DiscLightFit& l) {
  return {{"dir", {l.direction.x, l.direction.y, l.direction.z}},
          {"half_angle", l.halfAngle},
          {"radiance", {l.radiance.x, l.radiance.y, l.radiance.z}},
          {"solid_angle", l.solidAngle}};
}

DiscLightFit lightFromJson(const json& j, const std::string& field) {
  auto fail = [&](const std::string& why) {
    throw Error("coefficient JSON: " + field + ": " + why);
  };
  if (!j.is_object()) fail("must be an object");
  onlyKeys(j, field + ": ", {"dir", "half_angle", "radiance", "solid_angle"});
  auto vec3 = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
      fail(std::string(key) + " must be [x, y, z]");
    glm::dvec3 v;
    for (int a = 0; a < 3; ++a) {
      if (!j[key][a].is_number()) fail(std::string(key) + " has a non-number");
      v[a] = j[key][a].get<double>();
      if (!std::isfinite(v[a])) fail(std::string(key) + " has a non-finite value");
    }
    return v;
  };
  DiscLightFit l;
  const glm::dvec3 d = vec3("dir");
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  if (!(len > 0)) fail("dir must not be zero");
  l.direction = d / len;
  l.radiance = vec3("radiance");
  if (l.radiance.x < 0 || l.radiance.y < 0 || l.radiance.z < 0) fail("radiance must be >= 0");
  if (!j.contains("half_angle") || !j["half_angle"].is_number())
    fail("half_angle must be a number");
  l.halfAngle = j["half_angle"].get<double>();
  if (!(l.halfAngle > 0 && l.halfAngle <= 3.141592653589793)) fail("half_angle must be in (0, pi]");
  l.solidAngle = 2.0 * 3.141592653589793 * (1.0 - std::cos(l.halfAngle));
  return l;
}

} // namespace

ShRgb coeffsFromJson(const std::string& text) {
  const json j = parseObject(text);
  if (j.contains("sun") || j.contains("lights"))
    throw Error("coefficient JSON: it carries disc lights (\"sun\" or \"lights\"), which a bare "
                "coefficient set cannot hold; read it as a coefficient file (loadCoeffsFile)");
  onlyKeys(j, "", {"order", "convention", "coeffs"});
  return coeffsFromObject(j);
}

CoeffsFile coeffsFileFromJson(const std::string& text) {
  const json j = parseObject(text);
  onlyKeys(j, "", {"order", "convention", "coeffs", "sun", "lights"});
  CoeffsFile f;
  f.coeffs = coeffsFromObject(j);
  if (j.contains("sun")) {
    f.lights.push_back(lightFromJson(j["sun"], "sun"));
    f.asSun = true;
  }
  if (j.contains("lights")) {
    if (!j["lights"].is_array()) throw Error("coefficient JSON: \"lights\" must be an array");
    for (std::size_t i = 0; i < j["lights"].size(); ++i)
      f.lights.push_back(lightFromJson(j["lights"][i], "lights[" + std::to_string(i) + "]"));
    f.asSun = false;
  }
  return f;
}

std::string coeffsToJson(const CoeffsFile& f) {
  std::string text = coeffsToJson(f.coeffs);
  if (f.lights.empty()) return text;
  for (const auto& l : f.lights)
    if (!std::isfinite(l.direction.x + l.direction.y + l.direction.z + l.halfAngle + l.radiance.x +
                       l.radiance.y + l.radiance.z))
      throw Error("refusing to write a non-finite disc light");
  std::string extra;
  if (f.asSun && f.lights.size() == 1) {
    extra = ",\n \"sun\": " + lightToJson(f.lights[0]).dump();
  } else {
    json all = json::array();
    for (const auto& l : f.lights) all.push_back(lightToJson(l));
    extra = ",\n \"lights\": " + all.dump();
  }
  text.insert(text.rfind('}'), extra);
  return text;
}

namespace {

ShRgb coeffsFromObject(const json& j) {
  if (!j.contains("order") || !j["order"].is_number_integer())
    throw Error("coefficient JSON: \"order\" must be an integer");
  const long long order = j["order"].get<long long>();
  if (order < 1 || order > kMaxOrder)
    throw Error("coefficient JSON: \"order\" " + std::to_string(order) + " is out of range (1.." +
                std::to_string(kMaxOrder) + ")");
  ShConvention conv = ShConvention::CondonShortley;
  if (j.contains("convention")) {
    if (!j["convention"].is_string())
      throw Error("coefficient JSON: \"convention\" must be a string");
    conv = parseConvention(j["convention"].get<std::string>());
  }
  if (!j.contains("coeffs") || !j["coeffs"].is_array())
    throw Error("coefficient JSON: \"coeffs\" must be an array of [r, g, b] rows");
  const json& rows = j["coeffs"];
  if (rows.size() != std::size_t(order * order))
    throw Error("coefficient JSON: \"coeffs\" has " + std::to_string(rows.size()) +
                " rows, expected " + std::to_string(order * order) + " for order " +
                std::to_string(order));
  ShRgb out(int(order), conv);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json& r = rows[i];
    if (!r.is_array() || r.size() != 3)
      throw Error("coefficient JSON: row " + std::to_string(i) + " must be [r, g, b]");
    for (int ch = 0; ch < 3; ++ch) {
      if (!r[ch].is_number())
        throw Error("coefficient JSON: row " + std::to_string(i) + " has a non-number");
      const double v = r[ch].get<double>();
      if (!std::isfinite(v))
        throw Error("coefficient JSON: row " + std::to_string(i) + " has a non-finite value");
      out.coeffs[i][ch] = v;
    }
  }
  return out;
}

// "-" is standard input, so commands chain: prtlight light ... | prtlight rotate - ...
std::string slurpCoeffs(const std::string& path) {
  std::ostringstream ss;
  if (path == "-") {
    ss << std::cin.rdbuf();
    if (std::cin.bad()) throw Error("cannot read standard input");
    return ss.str();
  }
  requireRegularFile(path, "");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open \"" + path + "\"");
  ss << in.rdbuf();
  return ss.str();
}

} // namespace

CoeffsFile loadCoeffsFile(const std::string& path) {
  const std::string text = slurpCoeffs(path);
  try {
    return coeffsFileFromJson(text);
  } catch (const Error& e) {
    throw Error("\"" + path + "\": " + e.what());
  }
}

ShRgb loadCoeffs(const std::string& path) {
  const std::string text = slurpCoeffs(path);
  try {
    return coeffsFromJson(text);
  } catch (const Error& e) {
    throw Error("\"" + path + "\": " + e.what());
  }
}

std::string toThreeJsLightProbe(const ShRgb& coeffs) {
  const ShRgb c = withOrder(toConvention(coeffs, ShConvention::NoCondonShortley), 3);
  json sh = json::array();
  for (const auto& v : c.coeffs) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      throw Error("refusing to write non-finite SH coefficients");
    for (int ch = 0; ch < 3; ++ch) sh.push_back(v[ch] == 0.0 ? 0.0 : v[ch]); // never -0
  }
  json j = {{"type", "LightProbe"}, {"intensity", 1.0}, {"sh", sh}};
  return j.dump() + "\n";
}

namespace {

// k_i = A_l c_i K_i / pi for the polynomials p = (1, y, z, x, yx, yz, 3z^2 - 1, zx, x^2 - y^2):
// sum_i k_i p_i(n) is the Lambertian E(n) / pi. c is the radiance SH (Condon-Shortley), A_l = pi,
// 2pi/3, pi/4 the cosine lobe (Ramamoorthi01), K_i the signed basis constant in front of p_i.
std::array<glm::dvec3, 9> preScaledIrradianceL2(const ShRgb& coeffs) {
  const ShRgb c = withOrder(toConvention(coeffs, ShConvention::CondonShortley), 3);
  const double pi = 3.141592653589793, sqrtPi = std::sqrt(pi);
  const double basis[9] = {1.0 / (2.0 * sqrtPi),
                           -std::sqrt(3.0) / (2.0 * sqrtPi),
                           std::sqrt(3.0) / (2.0 * sqrtPi),
                           -std::sqrt(3.0) / (2.0 * sqrtPi),
                           std::sqrt(15.0) / (2.0 * sqrtPi),
                           -std::sqrt(15.0) / (2.0 * sqrtPi),
                           std::sqrt(5.0) / (4.0 * sqrtPi),
                           -std::sqrt(15.0) / (2.0 * sqrtPi),
                           std::sqrt(15.0) / (4.0 * sqrtPi)};
  const double lobe[3] = {pi, 2.0 * pi / 3.0, pi / 4.0};
  std::array<glm::dvec3, 9> k;
  for (int i = 0; i < 9; ++i) {
    const int l = i == 0 ? 0 : i < 4 ? 1 : 2;
    k[std::size_t(i)] = c.coeffs[std::size_t(i)] * (lobe[l] * basis[i] / pi);
    const glm::dvec3& v = k[std::size_t(i)];
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      throw Error("refusing to write non-finite SH coefficients");
  }
  return k;
}

double noNegativeZero(double v) {
  return v == 0 ? 0.0 : v;
}

} // namespace

std::string toFilamentShTxt(const ShRgb& coeffs) {
  const std::array<glm::dvec3, 9> k = preScaledIrradianceL2(coeffs);
  const char* names[9] = {"L00", "L1-1", "L10", "L11", "L2-2", "L2-1", "L20", "L21", "L22"};
  std::string out;
  for (int i = 0; i < 9; ++i) {
    const glm::dvec3& v = k[std::size_t(i)];
    // Filament reads these as float: beyond its range they would be inf there.
    for (int ch = 0; ch < 3; ++ch)
      if (!(std::abs(v[ch]) <= double(std::numeric_limits<float>::max())))
        throw Error(std::string("refusing to write Filament SH: ") + names[i] +
                    " is outside float range (the coefficients are too large)");
    // Sized by a first pass: %.15f of 3e38 is 55 characters a number.
    const char* format = "(%.15f, %.15f, %.15f); // %s, irradiance, pre-scaled base\n";
    const double x = noNegativeZero(v.x), y = noNegativeZero(v.y), z = noNegativeZero(v.z);
    std::string line(std::size_t(std::snprintf(nullptr, 0, format, x, y, z, names[i])), '\0');
    std::snprintf(line.data(), line.size() + 1, format, x, y, z, names[i]);
    out += line;
  }
  return out;
}

std::string toUnitySphericalHarmonicsL2(const ShRgb& coeffs) {
  const std::array<glm::dvec3, 9> k = preScaledIrradianceL2(coeffs);
  // prtlight's frame is right-handed, Unity's left-handed, both +Y up: z_unity = -z, which turns
  // the sign of the polynomials odd in z (z, yz, zx).
  const double flip[9] = {1, 1, -1, 1, 1, -1, 1, -1, 1};
  json sh = json::array();
  for (int ch = 0; ch < 3; ++ch) {
    json row = json::array();
    for (int i = 0; i < 9; ++i) row.push_back(noNegativeZero(flip[i] * k[std::size_t(i)][ch]));
    sh.push_back(row);
  }
  json j = {{"type", "SphericalHarmonicsL2"},
            {"frame", "Unity: left-handed, +Y up; z is the negated z of prtlight's frame"},
            {"sh", sh}};
  return j.dump() + "\n";
}

} // namespace prtlight::io
