// The constants C++ and GLSL share have one source: the GLSL that uses them is printed from the
// C++ at build time (gpu/generator). These tests read the embedded GLSL the renderer compiles and
// check it against references that share no code with the generator: the general Legendre basis
// (evalBasis), the closed forms of A_l, and the block structs. They also fail when a hand-written
// shader types a long constant again, which is how twins used to start.
#include <prtlight/gpu/blocks.hpp>
#include <prtlight/gpu/shading.hpp>
#include <prtlight/sh/sh.hpp>
#include <prtlight/testing/tolerance.hpp>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "gpu/internal/embedded_shaders.hpp"

using namespace prtlight;

namespace {

const std::string& shader(const std::string& name) {
  static const std::string none;
  const auto& all = gpu::embeddedShaders();
  const auto it = all.find(name);
  return it == all.end() ? none : it->second;
}

// Evaluates the expressions the generator prints: literals, d.x / d.y / d.z, + - * and brackets.
class ExpressionEvaluator {
public:
  ExpressionEvaluator(const std::string& text, const glm::dvec3& d) : s_(text), d_(d) {}
  double evaluate() {
    const double v = sum();
    skipSpace();
    if (pos_ != s_.size()) throw std::runtime_error("trailing text in " + s_);
    return v;
  }

private:
  void skipSpace() {
    while (pos_ < s_.size() && s_[pos_] == ' ') ++pos_;
  }
  double sum() {
    double v = product();
    for (skipSpace(); pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-'); skipSpace()) {
      const char op = s_[pos_++];
      const double r = product();
      v = op == '+' ? v + r : v - r;
    }
    return v;
  }
  double product() {
    double v = atom();
    for (skipSpace(); pos_ < s_.size() && s_[pos_] == '*'; skipSpace()) {
      ++pos_;
      v *= atom();
    }
    return v;
  }
  double atom() {
    skipSpace();
    if (s_[pos_] == '(') {
      ++pos_;
      const double v = sum();
      skipSpace();
      if (s_[pos_++] != ')') throw std::runtime_error("unbalanced brackets in " + s_);
      return v;
    }
    if (s_.compare(pos_, 2, "d.") == 0) {
      const char axis = s_[pos_ + 2];
      pos_ += 3;
      return axis == 'x' ? d_.x : axis == 'y' ? d_.y : d_.z;
    }
    std::size_t used = 0;
    const double v = std::stod(s_.substr(pos_), &used);
    pos_ += used;
    return v;
  }
  std::string s_;
  glm::dvec3 d_;
  std::size_t pos_ = 0;
};

std::map<int, std::string> basisExpressions() {
  std::map<int, std::string> out;
  const std::regex line(R"(^\s*y\[(\d+)\] = (.*);\s*$)");
  std::istringstream in(shader("sh_basis.glsl"));
  for (std::string s; std::getline(in, s);)
    if (std::smatch m; std::regex_match(s, m, line)) out[std::stoi(m[1])] = m[2];
  return out;
}

int defineValue(const std::string& name) {
  const std::regex re("#define " + name + R"( (\d+))");
  std::smatch m;
  const std::string& text = shader("generated_constants.glsl");
  if (!std::regex_search(text, m, re)) return -1;
  return std::stoi(m[1]);
}

} // namespace

TEST(GlslConstants, GeneratedBasisIsTheOrthonormalBasis) {
  const std::map<int, std::string> expressions = basisExpressions();
  ASSERT_EQ(expressions.size(), 25u) << shader("sh_basis.glsl");
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 200; ++trial) {
    const glm::dvec3 d = unitDirection({g(rng), g(rng), g(rng)});
    double reference[25];
    evalBasis(5, d, reference); // the general Legendre recurrence, not the unrolled bands
    for (const auto& [k, text] : expressions)
      PRTLIGHT_ASSERT_NEAR_BOUND(ExpressionEvaluator(text, d).evaluate(), reference[k], 1e-12,
                                 prtlight::test::bounds::kDoubleRounding)
          << "y[" << k << "]";
  }
}

TEST(GlslConstants, ClampedCosineTableHasTheClosedForms) {
  // A_0 = pi, A_1 = 2pi/3, A_2 = pi/4, A_3 = 0, A_4 = -pi/24 (Ramamoorthi & Hanrahan 2001).
  const double pi = std::numbers::pi;
  const double closedForm[5] = {pi, 2 * pi / 3, pi / 4, 0.0, -pi / 24};
  const std::regex table(R"(float\[5\]\(([^)]*)\))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(shader("generated_constants.glsl"), m, table));
  std::istringstream values{std::string(m[1])};
  for (int l = 0; l < 5; ++l) {
    std::string v;
    std::getline(values, v, ',');
    PRTLIGHT_EXPECT_NEAR_BOUND(std::stod(v), closedForm[l], 1e-6,
                               "float literals carry 7 significant digits")
        << "A_" << l;
    EXPECT_EQ(float(std::stod(v)), clampedCosineFactorF(l)) << "the CPU twin's A_" << l;
  }
}

TEST(GlslConstants, LimitsAreTheBlockSizes) {
  EXPECT_EQ(defineValue("PRT_MAX_SPHERICAL_LIGHTS"), kMaxSphericalLights);
  EXPECT_EQ(defineValue("PRT_MAX_PROBE_SAMPLES"), kMaxProbeSamples);
  EXPECT_EQ(defineValue("PRT_BLOCK_COEFFS"), kBlockCoeffs);
}

TEST(GlslConstants, HandWrittenShadersTypeNoLongConstants) {
  // Five or more significant digits in a hand-written shader means a constant typed twice.
  const std::regex longNumber(R"([0-9]*\.?[0-9]{5,}(e[-+]?[0-9]+)?)");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(PRTLIGHT_SHADER_SOURCE_DIR)) {
    if (entry.path().extension() != ".glsl") continue;
    ++files;
    std::ifstream in(entry.path());
    int lineNumber = 0;
    for (std::string line; std::getline(in, line);) {
      ++lineNumber;
      const std::string code = line.substr(0, line.find("//"));
      std::smatch m;
      EXPECT_FALSE(std::regex_search(code, m, longNumber))
          << entry.path().filename().string() << ":" << lineNumber << ": " << line;
    }
  }
  EXPECT_GT(files, 5);
  EXPECT_FALSE(
      std::filesystem::exists(std::filesystem::path(PRTLIGHT_SHADER_SOURCE_DIR) / "sh_basis.glsl"))
      << "sh_basis.glsl is generated; a copy in the source tree would shadow nothing and drift";
}
