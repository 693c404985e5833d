#include "cli_util.hpp"

#include <prtlight/core/error.hpp>
#include <prtlight/lighting/envmap.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <unistd.h>

namespace prtlight::cli {

void addOrder(CLI::App* command, int& order) {
  command->add_option("--order", order, "SH order N (bands l < N, N^2 coefficients)")->required();
}

void addOut(CLI::App* command, std::string& out, bool required) {
  auto* o = command->add_option("-o,--output", out,
                                required ? "output file"
                                         : "output file, - for stdout (default: JSON on stdout)");
  if (required) o->required();
}
// Parses exactly n comma-separated finite numbers; names the option in the error.
std::vector<double> parseNumbers(const std::string& text, std::size_t n, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  for (std::string tok; std::getline(ss, tok, ',');) {
    const char* begin = tok.c_str();
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(begin, &end);
    // end must reach the token's end: a NUL inside it would stop strtod early and look like one.
    if (tok.empty() || end == begin || end != begin + tok.size() || errno == ERANGE ||
        !std::isfinite(x))
      throw Error(what + " expects " + std::to_string(n) + " finite comma-separated numbers, got " +
                  quoteForMessage(text));
    v.push_back(x);
  }
  if (v.size() != n || (!text.empty() && text.back() == ','))
    throw Error(what + " expects " + std::to_string(n) + " comma-separated numbers, got " +
                quoteForMessage(text));
  return v;
}

std::uint64_t parseUint64(const std::string& text, const std::string& what) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || !std::isdigit((unsigned char)text[0]) || ec != std::errc() ||
      end != text.data() + text.size())
    throw Error(what + " must be an integer within 0..18446744073709551615, got " +
                quoteForMessage(text));
  return v;
}

std::string quoteForMessage(const std::string& text) {
  constexpr std::size_t kShown = 60;
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size() && i < kShown; ++i) {
    const unsigned char c = (unsigned char)text[i];
    if (c < 0x20 || c == 0x7f || c == '"' || c == '\\') {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02x", c);
      out += esc;
    } else {
      out += char(c);
    }
  }
  out += "\"";
  if (text.size() > kShown) out += " (cut; " + std::to_string(text.size()) + " bytes)";
  return out;
}

void printLoadWarnings(const Scene& scene) {
  for (const std::string& w : scene.loadWarnings) std::cerr << "prtlight: warning: " << w << "\n";
}

glm::dvec3 parseVec3(const std::string& text, const std::string& what) {
  const auto v = parseNumbers(text, 3, what);
  return {v[0], v[1], v[2]};
}

// Writes JSON to -o when given, else to stdout.
void emit(const std::string& text, const std::string& outPath) {
  if (outPath.empty())
    std::cout << text << std::flush;
  else
    io::saveText(outPath, text);
}

namespace {

// The path of the first non-finite number in j ("irradiance[1]"), or "" when all are finite.
std::string firstNonFinite(const nlohmann::json& j, const std::string& at) {
  if (j.is_number_float()) return std::isfinite(j.get<double>()) ? "" : (at.empty() ? "value" : at);
  if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      if (auto bad = firstNonFinite(j[i], at + "[" + std::to_string(i) + "]"); !bad.empty())
        return bad;
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (auto bad = firstNonFinite(*it, at.empty() ? it.key() : at + "." + it.key()); !bad.empty())
        return bad;
  }
  return "";
}

} // namespace

double shortestDecimal(float f) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, f);
  return std::strtod(std::string(buf, r.ptr).c_str(), nullptr);
}

namespace {

// docs/cli.md: numbers never print as -0 (a sign on a zero means nothing to a reader or a diff).
void dropNegativeZeros(nlohmann::json& j) {
  if (j.is_number_float() && j.get<double>() == 0.0)
    j = 0.0;
  else if (j.is_structured())
    for (auto& child : j) dropNegativeZeros(child);
}

} // namespace

void emitJson(const nlohmann::json& result, const std::string& outPath) {
  if (const std::string bad = firstNonFinite(result, ""); !bad.empty())
    throw Error("the result is not finite (" + bad +
                "): the input's values overflow; nothing was written");
  nlohmann::json clean = result;
  dropNegativeZeros(clean);
  emit(clean.dump() + "\n", outPath);
}

Progress::Progress(std::string stage) : terminal_(isatty(2) != 0) {
  this->stage(std::move(stage));
}

Progress::~Progress() {
  if (terminal_) std::fprintf(stderr, "\r\033[K");
}

void Progress::stage(std::string stage) {
  stage_ = std::move(stage);
  lastDraw_ = -1.0;
  draw(stage_ + "...");
}

void Progress::operator()(double fraction) {
  if (!terminal_) return;
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (now - lastDraw_ < 0.1 && fraction < 1.0) return;
  lastDraw_ = now;
  draw(stage_ + " " + std::to_string(int(100.0 * std::clamp(fraction, 0.0, 1.0))) + " %");
}

void Progress::draw(const std::string& text) {
  if (terminal_) std::fprintf(stderr, "\r\033[Kprtlight: %s", text.c_str());
}

} // namespace prtlight::cli
