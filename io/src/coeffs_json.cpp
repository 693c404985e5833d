#include <prtlight/io/coeffs_json.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

namespace prtlight::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// nlohmann prints the shortest decimal that reads back to the same double.
std::string number(double v) {
  return json(v).dump();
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

ShRgb coeffsFromJson(const std::string& text) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw Error("coefficient file is empty");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) { // parse errors and number overflow alike
    throw Error(std::string("coefficient JSON is malformed: ") + e.what());
  }
  if (!j.is_object()) throw Error("coefficient JSON must be an object");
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

ShRgb loadCoeffs(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error("cannot open \"" + path + "\": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open \"" + path + "\"");
  std::ostringstream ss;
  ss << in.rdbuf();
  try {
    return coeffsFromJson(ss.str());
  } catch (const Error& e) {
    throw Error("\"" + path + "\": " + e.what());
  }
}

void saveText(const std::string& path, const std::string& text) {
  saveBytes(path, text.data(), text.size());
}

void saveBytes(const std::string& path, const void* data, std::size_t size) {
  const fs::path target(path);
  std::mt19937_64 rng(std::random_device{}());
  const fs::path tmp = target.parent_path() / ("." + target.filename().string() + ".tmp" +
                                               std::to_string(rng() % 1000000007ull));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write \"" + path + "\"");
    out.write(static_cast<const char*>(data), std::streamsize(size));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error("cannot write \"" + path + "\": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("cannot write \"" + path + "\": " + ec.message());
  }
}

std::string toThreeJsLightProbe(const ShRgb& coeffs) {
  const ShRgb c = withOrder(toConvention(coeffs, ShConvention::NoCondonShortley), 3);
  json sh = json::array();
  for (const auto& v : c.coeffs) {
    sh.push_back(v.x);
    sh.push_back(v.y);
    sh.push_back(v.z);
  }
  json j = {{"type", "LightProbe"}, {"intensity", 1.0}, {"sh", sh}};
  return j.dump() + "\n";
}

} // namespace prtlight::io
