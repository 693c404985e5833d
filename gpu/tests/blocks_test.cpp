// The std140 blocks without GL (Magnum's PhongTest beside PhongGLTest): the offsets of the C++
// structs in blocks.hpp against offsets computed by the std140 rules (GL 4.5 core, 7.6.2.2) from
// the GLSL declarations in blocks.glsl. The rendering tests compare the same structs with what
// the driver reports for the linked program.
#include <prtlight/core/error.hpp>
#include <prtlight/gpu/blocks.hpp>

#include <cstddef>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu/internal/embedded_shaders.hpp"

using namespace prtlight;

namespace {

struct Layout {
  std::size_t size = 0, align = 0;
  std::map<std::string, std::size_t> offsets; // member -> offset ("lights[1].radiance" style)
};

std::size_t roundUp(std::size_t v, std::size_t a) {
  return (v + a - 1) / a * a;
}

// std140 over the subset blocks.glsl uses: int, vec4, structs and arrays of them.
class Std140 {
public:
  explicit Std140(std::map<std::string, int> defines) : defines_(std::move(defines)) {
    types_["int"] = Layout{4, 4, {}};
    types_["vec4"] = Layout{16, 16, {}};
  }
  // Members as "type name" or "type name[N]"; returns the layout of a struct or block of them.
  Layout aggregate(const std::vector<std::pair<std::string, std::string>>& members) {
    Layout out;
    out.align = 16; // rule 9: a structure's alignment is rounded up to a vec4's
    std::size_t offset = 0;
    for (const auto& [type, declarator] : members) {
      const Layout& t = types_.at(type);
      std::string name = declarator;
      int count = 0;
      if (const auto open = declarator.find('['); open != std::string::npos) {
        name = declarator.substr(0, open);
        const std::string n = declarator.substr(open + 1, declarator.find(']') - open - 1);
        count = std::isdigit(n[0]) ? std::stoi(n) : defines_.at(n);
      }
      // Rule 4: array elements are aligned, and strided, to a multiple of 16.
      const std::size_t align = count ? roundUp(t.align, 16) : t.align;
      const std::size_t stride = count ? roundUp(t.size, align) : t.size;
      offset = roundUp(offset, align);
      out.offsets[name] = offset;
      for (const auto& [inner, at] : t.offsets) out.offsets[name + "." + inner] = offset + at;
      if (count > 1) {
        out.offsets[name + "[1]"] = offset + stride;
        for (const auto& [inner, at] : t.offsets)
          out.offsets[name + "[1]." + inner] = offset + stride + at;
      }
      offset += count ? stride * std::size_t(count) : t.size;
    }
    out.size = roundUp(offset, out.align);
    return out;
  }
  void define(const std::string& name, Layout l) { types_[name] = std::move(l); }

private:
  std::map<std::string, int> defines_;
  std::map<std::string, Layout> types_;
};

// Every `struct X { ... };` and `uniform X { ... }` of blocks.glsl, in order, as layouts.
std::map<std::string, Layout> layoutsOfBlocksGlsl() {
  const auto& shaders = gpu::embeddedShaders();
  std::map<std::string, int> defines;
  const std::regex define(R"(#define (\w+) (\d+))");
  const std::string& constants = shaders.at("generated_constants.glsl");
  for (auto it = std::sregex_iterator(constants.begin(), constants.end(), define);
       it != std::sregex_iterator(); ++it)
    defines[(*it)[1]] = std::stoi((*it)[2]);
  Std140 rules(defines);
  std::map<std::string, Layout> out;
  const std::string text =
      std::regex_replace(shaders.at("blocks.glsl"), std::regex("//[^\n]*"), "");
  const std::regex aggregate(R"((?:struct|uniform) (\w+) \{([^}]*)\})");
  const std::regex member(R"((\w+) (\w+(?:\[\w+\])?);)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), aggregate);
       it != std::sregex_iterator(); ++it) {
    std::vector<std::pair<std::string, std::string>> members;
    const std::string body = (*it)[2];
    for (auto m = std::sregex_iterator(body.begin(), body.end(), member);
         m != std::sregex_iterator(); ++m)
      members.emplace_back((*m)[1], (*m)[2]);
    const Layout l = rules.aggregate(members);
    rules.define((*it)[1], l);
    out[(*it)[1]] = l;
  }
  return out;
}

} // namespace

TEST(Std140Blocks, CppOffsetsFollowTheRulesForTheGlslDeclarations) {
  const auto layouts = layoutsOfBlocksGlsl();
  ASSERT_EQ(layouts.count("SphericalLights"), 1u);
  ASSERT_EQ(layouts.count("EnvironmentSh"), 1u);
  ASSERT_EQ(layouts.count("ProbeSamples"), 1u);

  const Layout& lights = layouts.at("SphericalLights");
  EXPECT_EQ(lights.offsets.at("count"), offsetof(SphericalLightsBlock, count));
  EXPECT_EQ(lights.offsets.at("lights"), offsetof(SphericalLightsBlock, lights));
  EXPECT_EQ(lights.offsets.at("lights[1].radiance"), offsetof(SphericalLightsBlock, lights) +
                                                         sizeof(Std140SphericalLight) +
                                                         offsetof(Std140SphericalLight, radiance));
  EXPECT_EQ(lights.size, sizeof(SphericalLightsBlock));

  const Layout& env = layouts.at("EnvironmentSh");
  EXPECT_EQ(env.offsets.at("irradiance[1]"), sizeof(Std140Vec4));
  EXPECT_EQ(env.size, sizeof(EnvironmentShBlock));

  const Layout& probes = layouts.at("ProbeSamples");
  EXPECT_EQ(probes.offsets.at("samples"), offsetof(ProbeSamplesBlock, samples));
  EXPECT_EQ(probes.offsets.at("samples.gradZ"),
            offsetof(ProbeSamplesBlock, samples) + offsetof(Std140ProbeSample, gradZ));
  EXPECT_EQ(probes.offsets.at("samples[1].coeffs"), offsetof(ProbeSamplesBlock, samples) +
                                                        sizeof(Std140ProbeSample) +
                                                        offsetof(Std140ProbeSample, coeffs));
  EXPECT_EQ(probes.size, sizeof(ProbeSamplesBlock));
}

// The setters are constexpr: a block built at compile time, checked at compile time.
constexpr SphericalLightsBlock twoLights() {
  SphericalLightsBlock b;
  b.add({1, 2, 3}, 0.5f, {4, 5, 6});
  b.add({-1, 0, 0}, 0.25f, {1, 1, 1});
  return b;
}
static_assert(twoLights().count == 2);
static_assert(twoLights().lights[0].positionRadius.w == 0.5f);
static_assert(twoLights().lights[1].positionRadius.x == -1.0f);
static_assert(twoLights().lights[0].radiance.y == 5.0f && twoLights().lights[0].radiance.w == 0.0f);
static_assert(twoLights().lights[2].positionRadius.w == 0.0f, "unused lights keep the defaults");
static_assert(SphericalLightsBlock{}.pad0[2] == 0 && ProbeSamplesBlock{}.count == 0);

TEST(Std140Blocks, SettersFillTheSlotsAndRefuseWhatDoesNotFit) {
  SphericalLightsBlock lights;
  for (int i = 0; i < kMaxSphericalLights; ++i) lights.add(glm::vec3(float(i)), 0.1f, glm::vec3(1));
  EXPECT_EQ(lights.count, kMaxSphericalLights);
  EXPECT_EQ(lights.lights[kMaxSphericalLights - 1].positionRadius.x,
            float(kMaxSphericalLights - 1));
  EXPECT_THROW(lights.add(glm::vec3(0), 0.1f, glm::vec3(1)), Error);
  EXPECT_EQ(lights.count, kMaxSphericalLights); // nothing written past the array

  ProbeSamplesBlock probes;
  for (int i = 0; i < kMaxProbeSamples; ++i)
    probes.add(glm::vec3(float(i), 0, 0)).coeffs[0].x = 1.0f;
  EXPECT_EQ(probes.count, kMaxProbeSamples);
  EXPECT_EQ(probes.samples[3].position.x, 3.0f);
  EXPECT_EQ(probes.samples[3].coeffs[0].x, 1.0f);
  EXPECT_THROW(probes.add(glm::vec3(0)), Error);

  EnvironmentShBlock env;
  env.set(24, glm::vec3(1, 2, 3));
  EXPECT_EQ(env.irradiance[24].z, 3.0f);
  EXPECT_THROW(env.set(25, glm::vec3(0)), Error);
  EXPECT_THROW(env.set(-1, glm::vec3(0)), Error);
}
