#include <prtlight/io/scene_io.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/io/coeffs_json.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/texture_io.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/sh/sh.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>

#include "strict_json.hpp"

namespace prtlight::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kFloatMax = double(std::numeric_limits<float>::max());
// Geometry and probes beyond this are refused: see SceneParser::volume.
constexpr double kMaxSceneCoordinate = 1e18;
constexpr double kMinRelativeSpacing = 1e-5;
// A glTF point light's radius when neither its extras nor the scene file give one (docs/scene.md).
constexpr double kDefaultPointLightRadius = 0.05;
// Lumens per watt at 555 nm, the definition of the candela: glTF's photometric lights to radiance.
constexpr double kLumensPerWatt = 683.0;

// A number for a message, as a user would write it: 1e+20, 0.05.
std::string shortNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.7g", v);
  return text;
}

// Reads typed fields with errors that name them.
struct Reader {
  std::string label;
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw Error(label + ": " + field + ": " + what);
  }
  double number(const json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "must be a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "must be finite");
    // Scene values are stored and shaded as float: beyond its range they would become inf.
    if (std::abs(v) > kFloatMax) fail(field, "is outside float range (|x| <= 3.4e38)");
    return v;
  }
  // The one key of `kinds` that j names; an entry naming two kinds is an error, not a choice.
  std::string oneKind(const json& j, const std::string& field,
                      std::initializer_list<const char*> kinds) const {
    std::string found, all;
    for (const char* k : kinds) {
      all += std::string(all.empty() ? "" : ", ") + "\"" + k + "\"";
      if (!j.contains(k)) continue;
      if (!found.empty()) fail(field, "names both \"" + found + "\" and \"" + k + "\"; give one");
      found = k;
    }
    if (found.empty()) fail(field, "needs one of " + all);
    return found;
  }
  glm::vec3 vec3(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 3) fail(field, "must be an array of 3 numbers");
    return {float(number(j[0], field + "[0]")), float(number(j[1], field + "[1]")),
            float(number(j[2], field + "[2]"))};
  }
  // Light in a scene file (emission, a light's radiance or colour) is never negative; maps and
  // coefficient files are signals and may be (ringing, filtering): docs/scene.md.
  glm::vec3 light(const json& j, const std::string& field) const {
    const glm::vec3 v = vec3(j, field);
    if (v.x < 0 || v.y < 0 || v.z < 0) fail(field, "must be >= 0 (light is never negative)");
    return v;
  }
  std::string string(const json& j, const std::string& field) const {
    if (!j.is_string()) fail(field, "must be a string");
    return j.get<std::string>();
  }
  void onlyKeys(const json& j, const std::string& field,
                std::initializer_list<const char*> keys) const {
    if (!j.is_object()) fail(field, "must be an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known = known || it.key() == k;
      if (!known) fail(field + "." + it.key(), "unknown field");
    }
  }
};

void fixWinding(Mesh& m) {
  double volume = 0.0; // divergence theorem: positive for outward counter-clockwise faces
  for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const glm::dvec3 a(m.positions[m.indices[i]]), b(m.positions[m.indices[i + 1]]),
        c(m.positions[m.indices[i + 2]]);
    volume += glm::dot(a, glm::cross(b, c));
  }
  if (volume < 0.0)
    for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3)
      std::swap(m.indices[i + 1], m.indices[i + 2]);
}

// Area-weighted, shared by every vertex at the same position: vertices split only for their
// texture coordinates (a UV seam) keep one normal, so the seam shows no crease.
void smoothNormals(Mesh& m) {
  std::map<std::array<float, 3>, std::size_t> weld;
  std::vector<std::size_t> slot(m.positions.size());
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const glm::vec3& p = m.positions[i];
    slot[i] = weld.emplace(std::array<float, 3>{p.x, p.y, p.z}, weld.size()).first->second;
  }
  std::vector<glm::vec3> sum(weld.size(), glm::vec3(0.0f));
  for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const glm::vec3 &a = m.positions[m.indices[i]], &b = m.positions[m.indices[i + 1]],
                    &c = m.positions[m.indices[i + 2]];
    const glm::vec3 n = glm::cross(b - a, c - a); // length = 2 area: area-weighted
    for (int k = 0; k < 3; ++k) sum[slot[m.indices[i + k]]] += n;
  }
  m.normals.resize(m.positions.size());
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const glm::vec3 n = sum[slot[i]];
    const float len = glm::length(n);
    m.normals[i] = len > 0.0f ? n / len : glm::vec3(0, 1, 0);
  }
}

double signedVolume(const Mesh& m) {
  double volume = 0.0;
  for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3)
    volume += glm::dot(glm::dvec3(m.positions[m.indices[i]]),
                       glm::cross(glm::dvec3(m.positions[m.indices[i + 1]]),
                                  glm::dvec3(m.positions[m.indices[i + 2]])));
  return volume / 6.0;
}

// Reverses every triangle; file normals (glTF) turn with them.
void flipFaces(Mesh& m, bool recomputeNormals) {
  for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3)
    std::swap(m.indices[i + 1], m.indices[i + 2]);
  if (recomputeNormals)
    smoothNormals(m);
  else
    for (auto& n : m.normals) n = -n;
}

} // namespace

bool isClosedMesh(const Mesh& m) {
  // Weld positions by value (glTF splits vertices at seams), then count undirected edges.
  std::map<std::array<float, 3>, std::uint32_t> weld;
  std::vector<std::uint32_t> id(m.positions.size());
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    id[i] = weld.emplace(std::array<float, 3>{m.positions[i].x, m.positions[i].y, m.positions[i].z},
                         std::uint32_t(weld.size()))
                .first->second;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = id[m.indices[t + k]], b = id[m.indices[t + (k + 1) % 3]];
      if (a == b) continue; // degenerate
      if (a > b) std::swap(a, b);
      ++edges[{a, b}];
    }
  if (edges.empty()) return false;
  for (const auto& [edge, count] : edges)
    if (count != 2) return false;
  return true;
}

bool meshEncloses(const Mesh& m, const glm::dvec3& p) {
  // A direction no axis-aligned wall or grid lines up with; Moller-Trumbore per triangle.
  const glm::dvec3 d = glm::normalize(glm::dvec3(0.5773, 0.6123, 0.5403));
  int crossings = 0;
  for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]),
        c(m.positions[m.indices[t + 2]]);
    const glm::dvec3 e1 = b - a, e2 = c - a, q = glm::cross(d, e2);
    const double det = glm::dot(e1, q);
    if (std::abs(det) < 1e-300) continue;
    const glm::dvec3 s = p - a;
    const double u = glm::dot(s, q) / det;
    if (u < 0.0 || u > 1.0) continue;
    const glm::dvec3 r = glm::cross(s, e1);
    const double v = glm::dot(d, r) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    if (glm::dot(e2, r) / det > 0.0) ++crossings;
  }
  return crossings % 2 == 1;
}

namespace {

// tinyobjloader reads a vertex number it cannot parse ("nan", "inf", "abc") as 0 without a word;
// this pass finds them first, with their line.
void checkObjNumbers(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (std::size_t lineNo = 1; std::getline(in, line); ++lineNo) {
    std::istringstream tokens(line);
    std::string kind, token;
    tokens >> kind;
    if (kind != "v" && kind != "vn" && kind != "vt") continue;
    int count = 0;
    while (tokens >> token) {
      if (token[0] == '#') break;
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end != token.c_str() + token.size() || !std::isfinite(v) || std::abs(v) > kFloatMax)
        throw Error("mesh \"" + path + "\" line " + std::to_string(lineNo) + ": \"" + token +
                    "\" is not a finite number within float range");
      ++count;
    }
    if (kind == "v" && count < 3)
      throw Error("mesh \"" + path + "\" line " + std::to_string(lineNo) +
                  ": a vertex needs 3 coordinates");
  }
}

} // namespace

MeshFile readObjFile(const std::string& path, bool keepWinding) {
  requireRegularFile(path, "mesh");
  checkObjNumbers(path);
  tinyobj::ObjReader reader;
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  if (!reader.ParseFromFile(path, config)) {
    std::string why = reader.Error();
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw Error("cannot read mesh \"" + path + "\": " + why);
  }
  MeshFile file;
  // tinyobjloader reports a missing or unreadable .mtl as a warning and loads the faces without it.
  if (const std::string w = reader.Warning(); w.find("aterial") != std::string::npos) {
    std::string why = w;
    std::replace(why.begin(), why.end(), '\n', ' ');
    file.ignored.push_back("its materials: " + why);
  }
  const auto& attrib = reader.GetAttrib();
  Mesh& m = file.mesh;
  m.positions.resize(attrib.vertices.size() / 3);
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    m.positions[i] = {attrib.vertices[3 * i], attrib.vertices[3 * i + 1],
                      attrib.vertices[3 * i + 2]};
  const auto& materials = reader.GetMaterials();
  // map_Kd, map_Ke and map_d, relative to the .mtl (tinyobjloader looks for it beside the OBJ).
  // A face has one vt per corner for all of them, so their -s (scale) and -o (offset) options,
  // which move the coordinates, must agree; -clamp on clamps each map. map_d becomes the alpha of
  // map_Kd (or of white), the cut-out mask.
  const fs::path objDir = fs::path(path).parent_path();
  struct ObjMaps {
    std::shared_ptr<const Texture> albedo, emission;
    const tinyobj::texture_option_t* coordinates = nullptr; // null: the material has no map
    const char* coordinatesFrom = "";
  };
  std::vector<ObjMaps> maps(materials.size());
  auto samplingOf = [](const tinyobj::texture_option_t& option) {
    TextureSampling sampling;
    if (option.clamp) sampling.wrapU = sampling.wrapV = TextureWrap::ClampToEdge;
    return sampling;
  };
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const auto& mtl = materials[i];
    const std::string where = "mesh \"" + path + "\": material \"" + mtl.name + "\": ";
    const std::pair<const char*, const tinyobj::texture_option_t*> present[] = {
        {mtl.diffuse_texname.empty() ? nullptr : "map_Kd", &mtl.diffuse_texopt},
        {mtl.emissive_texname.empty() ? nullptr : "map_Ke", &mtl.emissive_texopt},
        {mtl.alpha_texname.empty() ? nullptr : "map_d", &mtl.alpha_texopt}};
    for (const auto& [map, option] : present) {
      if (!map) continue;
      if (!maps[i].coordinates) {
        maps[i].coordinates = option;
        maps[i].coordinatesFrom = map;
        continue;
      }
      const auto* first = maps[i].coordinates;
      for (int k = 0; k < 2; ++k)
        if (option->scale[k] != first->scale[k] ||
            option->origin_offset[k] != first->origin_offset[k])
          throw Error(where + map + ": its -s and -o differ from " + maps[i].coordinatesFrom +
                      "'s (prtlight keeps one texture coordinate per face corner)");
    }
    auto load = [&](const char* map, auto&& loader) {
      try {
        return loader();
      } catch (const Error& e) {
        throw Error(where + map + ": " + e.what());
      }
    };
    if (!mtl.alpha_texname.empty()) {
      MaskChannel channel = MaskChannel::AlphaElseFirst;
      switch (mtl.alpha_texopt.imfchan) {
      case 'r':
        channel = MaskChannel::Red;
        break;
      case 'g':
        channel = MaskChannel::Green;
        break;
      case 'b':
        channel = MaskChannel::Blue;
        break;
      case 'l':
        channel = MaskChannel::Luminance;
        break;
      case 'm':
        break;
      default:
        throw Error(where + "map_d: -imfchan " + std::string(1, mtl.alpha_texopt.imfchan) +
                    " is not read (r, g, b, l or m)");
      }
      const std::string colour =
          mtl.diffuse_texname.empty() ? std::string() : (objDir / mtl.diffuse_texname).string();
      maps[i].albedo = load("map_d", [&] {
        return loadTextureWithMask(
            colour, (objDir / mtl.alpha_texname).string(), channel,
            samplingOf(colour.empty() ? mtl.alpha_texopt : mtl.diffuse_texopt));
      });
    } else if (!mtl.diffuse_texname.empty()) {
      maps[i].albedo = load("map_Kd", [&] {
        return loadTexture((objDir / mtl.diffuse_texname).string(), samplingOf(mtl.diffuse_texopt));
      });
    }
    if (!mtl.emissive_texname.empty())
      maps[i].emission = load("map_Ke", [&] {
        return loadTexture((objDir / mtl.emissive_texname).string(),
                           samplingOf(mtl.emissive_texopt));
      });
  }
  // A corner of a textured face is its own vertex per (position, texture coordinate) pair;
  // other corners share their position's vertex.
  std::map<std::pair<int, int>, std::uint32_t> corners;
  std::vector<glm::vec2> texcoords(m.positions.size(), glm::vec2(0.0f));
  bool textured = false;
  for (const auto& shape : reader.GetShapes()) {
    for (std::size_t c = 0; c < shape.mesh.indices.size(); ++c) {
      const auto& idx = shape.mesh.indices[c];
      if (idx.vertex_index < 0 || std::size_t(idx.vertex_index) >= attrib.vertices.size() / 3)
        throw Error("mesh \"" + path + "\" has a face index out of range");
      const std::size_t t = c / 3;
      const int id = t < shape.mesh.material_ids.size() ? shape.mesh.material_ids[t] : -1;
      const bool faceTextured =
          id >= 0 && std::size_t(id) < materials.size() && maps[std::size_t(id)].coordinates;
      if (!faceTextured) {
        m.indices.push_back(std::uint32_t(idx.vertex_index));
        continue;
      }
      if (idx.texcoord_index < 0 || std::size_t(idx.texcoord_index) >= attrib.texcoords.size() / 2)
        throw Error("mesh \"" + path + "\": material \"" + materials[std::size_t(id)].name +
                    "\" has " + maps[std::size_t(id)].coordinatesFrom +
                    ", but a face using it has no texture coordinate (f v/vt)");
      const auto [it, added] = corners.emplace(std::pair{idx.vertex_index, idx.texcoord_index},
                                               std::uint32_t(m.positions.size()));
      if (added) {
        const auto& opt = *maps[std::size_t(id)].coordinates;
        const double u = attrib.texcoords[2 * std::size_t(idx.texcoord_index)],
                     v = attrib.texcoords[2 * std::size_t(idx.texcoord_index) + 1];
        m.positions.push_back(m.positions[std::size_t(idx.vertex_index)]);
        // OBJ's v runs up from the image's bottom row; Texture's from its top row.
        texcoords.push_back(glm::vec2(float(opt.scale[0] * u + opt.origin_offset[0]),
                                      float(1.0 - (opt.scale[1] * v + opt.origin_offset[1]))));
      }
      m.indices.push_back(it->second);
      textured = true;
    }
    for (std::size_t t = 0; t < shape.mesh.indices.size() / 3; ++t) {
      const int id = t < shape.mesh.material_ids.size() ? shape.mesh.material_ids[t] : -1;
      file.triangleMaterial.push_back(id >= 0 && std::size_t(id) < materials.size() ? id : -1);
    }
  }
  if (m.indices.empty()) throw Error("mesh \"" + path + "\" has no triangles");
  if (textured) m.texcoords = std::move(texcoords);
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const auto& mtl = materials[i];
    Material mat;
    mat.name = mtl.name;
    mat.albedo = glm::vec3(mtl.diffuse[0], mtl.diffuse[1], mtl.diffuse[2]);
    mat.emission = glm::vec3(mtl.emission[0], mtl.emission[1], mtl.emission[2]);
    for (int c = 0; c < 3; ++c)
      if (!(mat.albedo[c] >= 0 && mat.albedo[c] <= 1) || !(mat.emission[c] >= 0) ||
          !std::isfinite(mat.emission[c]))
        throw Error("mesh \"" + path + "\": material \"" + mtl.name +
                    "\" needs Kd within 0..1 and Ke >= 0, finite");
    mat.albedoTexture = maps[i].albedo;
    mat.emissionTexture = maps[i].emission;
    // map_Ke with Ke absent (tinyobjloader's 0) or 0: the map is the emission.
    if (mat.emissionTexture && mat.emission == glm::vec3(0.0f)) mat.emission = glm::vec3(1.0f);
    const std::string what = "material \"" + mtl.name + "\": ";
    if (!(mtl.dissolve >= 0.0f && mtl.dissolve <= 1.0f))
      throw Error("mesh \"" + path + "\": " + what + "d (or 1 - Tr) must be within 0..1, got " +
                  std::to_string(mtl.dissolve));
    if (mtl.dissolve < 1.0f || !mtl.alpha_texname.empty()) {
      // Cut-outs, as glTF's MASK: there is no blending in a diffuse light transport.
      mat.alphaMask = true;
      mat.alpha = mtl.dissolve;
      mat.alphaCutoff = 0.5f;
      file.ignored.push_back(what + "the partial cover of d < 1 and map_d (drawn and baked as a "
                                    "cut-out where d x map_d < 0.5)");
    }
    file.materials.push_back(mat);
  }
  // Shared positions with per-position smooth normals (the OBJ's own normals are per corner and
  // may split vertices; recomputing keeps one normal per position).
  if (!keepWinding) fixWinding(m);
  smoothNormals(m);
  m.name = path;
  return file;
}

Mesh loadObj(const std::string& path, bool keepWinding) {
  return readObjFile(path, keepWinding).mesh;
}

namespace {

std::string accessorTypeName(int type) {
  switch (type) {
  case TINYGLTF_TYPE_SCALAR:
    return "SCALAR";
  case TINYGLTF_TYPE_VEC2:
    return "VEC2";
  case TINYGLTF_TYPE_VEC3:
    return "VEC3";
  case TINYGLTF_TYPE_VEC4:
    return "VEC4";
  default:
    return "type " + std::to_string(type);
  }
}

} // namespace

namespace {

// The extensions read (docs/scene.md); a file that requires another one cannot be drawn right.
constexpr const char* kReadGltfExtensions[] = {
    "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_texture_transform"};

bool readsExtension(const std::string& name) {
  for (const char* e : kReadGltfExtensions)
    if (name == e) return true;
  return false;
}

// tinygltf hands every image's bytes (from a file, a GLB buffer view or a data URI) here. They stay
// encoded; OpenImageIO decodes the ones a material uses, after checking their size.
bool keepEncodedImage(tinygltf::Image* image, int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  return true;
}

// How a material's base-colour texture is reached from a primitive: TEXCOORD_n, then
// KHR_texture_transform's uv' = T R S uv, applied to the coordinates at load (the transform is
// affine, so it commutes with interpolation). R is the rotation by which the extension's example
// (offset [0, 1], rotation pi/2, scale 0.5: the lower-left quadrant) comes out: u' = cos r u +
// sin r v, v' = -sin r u + cos r v, as three.js and Blender's importer apply it.
struct GltfTextureUse {
  bool textured = false;
  int texCoord = 0;
  glm::dmat3 transform{1.0};
};

TextureSampling gltfSampling(const tinygltf::Model& model, int sampler, const std::string& where) {
  TextureSampling out;
  if (sampler < 0) return out;
  if (std::size_t(sampler) >= model.samplers.size())
    throw Error(where + ": sampler " + std::to_string(sampler) + " does not exist");
  const tinygltf::Sampler& s = model.samplers[std::size_t(sampler)];
  auto wrap = [&](int mode, const char* field) {
    switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_REPEAT:
      return TextureWrap::Repeat;
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
      return TextureWrap::ClampToEdge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
      return TextureWrap::MirroredRepeat;
    default:
      throw Error(where + ": sampler " + std::to_string(sampler) + " " + field + " " +
                  std::to_string(mode) + " is not a glTF wrap mode (33071, 33648, 10497)");
    }
  };
  out.wrapU = wrap(s.wrapS, "wrapS");
  out.wrapV = wrap(s.wrapT, "wrapT");
  if (s.magFilter != -1 && s.magFilter != TINYGLTF_TEXTURE_FILTER_NEAREST &&
      s.magFilter != TINYGLTF_TEXTURE_FILTER_LINEAR)
    throw Error(where + ": sampler " + std::to_string(sampler) + " magFilter " +
                std::to_string(s.magFilter) + " is not a glTF filter (9728, 9729)");
  const int minFilters[] = {-1, 9728, 9729, 9984, 9985, 9986, 9987};
  if (std::find(std::begin(minFilters), std::end(minFilters), s.minFilter) == std::end(minFilters))
    throw Error(where + ": sampler " + std::to_string(sampler) + " minFilter " +
                std::to_string(s.minFilter) + " is not a glTF filter (9728, 9729, 9984..9987)");
  out.nearestMagnification = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
  return out;
}

// A glTF material as a diffuse one: albedo = baseColorFactor x baseColorTexture x (1 -
// metallicFactor x metallicRoughnessTexture's blue) (a metal reflects no diffuse light),
// emission = emissiveFactor x emissiveStrength x emissiveTexture. What changes the diffuse result
// and is not read is named in `ignored`. `metallicAlbedoOf(base or -1, metallicRoughness,
// metallicFactor)` folds the two textures into one.
Material diffuseMaterialOf(
    const tinygltf::Material& m, int index, const std::string& path,
    std::vector<std::string>& ignored,
    const std::function<std::shared_ptr<const Texture>(int)>& textureOf,
    const std::function<std::shared_ptr<const Texture>(int, int, float)>& metallicAlbedoOf,
    GltfTextureUse& use) {
  const std::string what =
      "material " + std::to_string(index) + (m.name.empty() ? "" : " \"" + m.name + "\"") + ": ";
  auto fail = [&](const std::string& why) { throw Error("glTF \"" + path + "\": " + what + why); };
  const auto& pbr = m.pbrMetallicRoughness;
  std::vector<double> base = pbr.baseColorFactor;
  if (base.empty()) base = {1, 1, 1, 1};
  if (base.size() != 4) fail("baseColorFactor needs 4 numbers");
  const double metallic = pbr.metallicFactor;
  if (!(metallic >= 0 && metallic <= 1)) fail("metallicFactor must be within 0..1");
  Material out;
  out.name = m.name.empty() ? "material " + std::to_string(index) : m.name;
  const bool metalTextured = pbr.metallicRoughnessTexture.index >= 0 && metallic > 0;
  for (int c = 0; c < 3; ++c) {
    if (!(base[std::size_t(c)] >= 0 && base[std::size_t(c)] <= 1))
      fail("baseColorFactor must be within 0..1");
    // With a metallic-roughness texture the metalness is in the albedo texture.
    out.albedo[c] = float(base[std::size_t(c)] * (metalTextured ? 1.0 : 1.0 - metallic));
  }
  double strength = 1.0;
  if (const auto e = m.extensions.find("KHR_materials_emissive_strength");
      e != m.extensions.end() && e->second.Has("emissiveStrength")) {
    strength = e->second.Get("emissiveStrength").GetNumberAsDouble();
    if (!(strength >= 0 && std::isfinite(strength))) fail("emissiveStrength must be >= 0");
  }
  if (!m.emissiveFactor.empty()) {
    if (m.emissiveFactor.size() != 3) fail("emissiveFactor needs 3 numbers");
    for (int c = 0; c < 3; ++c) {
      const double e = m.emissiveFactor[std::size_t(c)] * strength;
      if (!(e >= 0 && e <= kFloatMax))
        fail("emissiveFactor x emissiveStrength must be >= 0, finite");
      out.emission[c] = float(e);
    }
  }
  // A texture reference's coordinate set and KHR_texture_transform.
  auto readUse = [&](const tinygltf::TextureInfo& info, const std::string& field) {
    GltfTextureUse u;
    u.textured = true;
    u.texCoord = info.texCoord;
    if (const auto t = info.extensions.find("KHR_texture_transform"); t != info.extensions.end()) {
      const tinygltf::Value& v = t->second;
      const std::string ext = field + ".KHR_texture_transform.";
      auto pair = [&](const char* key, double fallback) {
        glm::dvec2 p(fallback);
        if (!v.Has(key)) return p;
        const tinygltf::Value& a = v.Get(key);
        if (!a.IsArray() || a.ArrayLen() != 2 || !a.Get(0).IsNumber() || !a.Get(1).IsNumber())
          fail(ext + key + " needs 2 numbers");
        p = {a.Get(0).GetNumberAsDouble(), a.Get(1).GetNumberAsDouble()};
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) fail(ext + key + " must be finite");
        return p;
      };
      const glm::dvec2 offset = pair("offset", 0.0), scale = pair("scale", 1.0);
      double r = 0.0;
      if (v.Has("rotation")) {
        if (!v.Get("rotation").IsNumber()) fail(ext + "rotation must be a number");
        r = v.Get("rotation").GetNumberAsDouble();
        if (!std::isfinite(r)) fail(ext + "rotation must be finite");
      }
      if (v.Has("texCoord")) {
        if (!v.Get("texCoord").IsInt()) fail(ext + "texCoord must be an integer");
        u.texCoord = v.Get("texCoord").GetNumberAsInt();
      }
      // Column-major: u' = c sx u + s sy v + ox, v' = -s sx u + c sy v + oy.
      const double c = std::cos(r), sn = std::sin(r);
      u.transform = glm::dmat3(c * scale.x, -sn * scale.x, 0.0, sn * scale.y, c * scale.y, 0.0,
                               offset.x, offset.y, 1.0);
    }
    if (u.texCoord < 0) fail(field + ".texCoord must be >= 0");
    return u;
  };
  if (const auto& info = pbr.baseColorTexture; info.index >= 0) {
    use = readUse(info, "baseColorTexture");
    if (!metalTextured) out.albedoTexture = textureOf(info.index);
  }
  if (metalTextured) {
    const auto& info = pbr.metallicRoughnessTexture;
    const GltfTextureUse metal = readUse(info, "metallicRoughnessTexture");
    if (use.textured && (metal.texCoord != use.texCoord || metal.transform != use.transform))
      fail("metallicRoughnessTexture reads other texture coordinates than baseColorTexture "
           "(another TEXCOORD_n or KHR_texture_transform); prtlight keeps one set per material");
    use = metal;
    out.albedoTexture = metallicAlbedoOf(pbr.baseColorTexture.index, info.index, float(metallic));
  }
  // Meshes keep one coordinate set per material: the emissive texture must read the base
  // colour's, or be the only texture.
  if (const auto& info = m.emissiveTexture; info.index >= 0) {
    const GltfTextureUse emissive = readUse(info, "emissiveTexture");
    if (use.textured && (emissive.texCoord != use.texCoord || emissive.transform != use.transform))
      fail("emissiveTexture reads other texture coordinates than baseColorTexture (another "
           "TEXCOORD_n or KHR_texture_transform); prtlight keeps one set per material");
    use = emissive;
    out.emissionTexture = textureOf(info.index);
  }
  out.doubleSided = m.doubleSided;
  // MASK: cut-outs at alphaCutoff. BLEND (partial cover: glass, foliage cards) becomes MASK at
  // 0.5, so mostly transparent surfaces let light through rather than block it.
  out.alpha = float(base[3]);
  if (!(out.alpha >= 0 && out.alpha <= 1)) fail("baseColorFactor's alpha must be within 0..1");
  if (m.alphaMode == "MASK") {
    out.alphaMask = true;
    out.alphaCutoff = float(m.alphaCutoff);
    if (!(m.alphaCutoff >= 0 && m.alphaCutoff <= 1)) fail("alphaCutoff must be within 0..1");
  } else if (m.alphaMode == "BLEND") {
    out.alphaMask = true;
    out.alphaCutoff = 0.5f;
    ignored.push_back(what + "alphaMode BLEND's partial cover (drawn and baked as MASK at 0.5)");
  } else if (m.alphaMode != "OPAQUE") {
    fail("alphaMode \"" + m.alphaMode + "\" is not OPAQUE, MASK or BLEND");
  }
  for (const auto& [name, value] : m.extensions)
    if (!readsExtension(name))
      ignored.push_back(what + name + " (a diffuse material is used without it)");
  return out;
}

} // namespace

Mesh loadGltf(const std::string& path) {
  return readGltfFile(path).mesh;
}

MeshFile readGltfFile(const std::string& path) {
  requireRegularFile(path, "mesh");
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  loader.SetImageLoader(&keepEncodedImage, nullptr);
  const bool binary = fs::path(path).extension() == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok) throw Error("cannot read glTF \"" + path + "\": " + err);
  MeshFile file;
  Mesh& out = file.mesh;
  for (const std::string& e : model.extensionsRequired)
    if (!readsExtension(e))
      throw Error("glTF \"" + path + "\" requires the extension " + e +
                  ", which prtlight does not read");
  for (const std::string& e : model.extensionsUsed)
    if (!readsExtension(e) && e.rfind("KHR_materials_", 0) != 0) // materials: named per material
      file.ignored.push_back("extension " + e + " (not read)");
  // A texture's encoded image and sampler; its bytes stay in `model`.
  auto encodedOf = [&](int index) {
    const std::string where = "glTF \"" + path + "\": texture " + std::to_string(index);
    if (index < 0 || std::size_t(index) >= model.textures.size())
      throw Error(where + " does not exist");
    const tinygltf::Texture& t = model.textures[std::size_t(index)];
    if (t.source < 0 || std::size_t(t.source) >= model.images.size())
      throw Error(where + ": its source image " + std::to_string(t.source) + " does not exist");
    const TextureSampling sampling = gltfSampling(model, t.sampler, where);
    const tinygltf::Image& image = model.images[std::size_t(t.source)];
    const std::string imageName =
        "image " + std::to_string(t.source) +
        (image.uri.empty() || image.uri.rfind("data:", 0) == 0 ? std::string()
                                                               : " \"" + image.uri + "\"");
    if (image.image.empty())
      throw Error(where + ": " + imageName +
                  (image.uri.empty() || image.uri.rfind("data:", 0) == 0
                       ? " has no data"
                       : ": the file \"" + (fs::path(path).parent_path() / image.uri).string() +
                             "\" is missing or unreadable"));
    std::string extension = image.mimeType == "image/jpeg" ? "jpg"
                            : image.mimeType == "image/png"
                                ? "png"
                                : fs::path(image.uri).extension().string();
    if (!extension.empty() && extension[0] == '.') extension.erase(0, 1);
    if (extension.empty()) extension = "png";
    return std::pair{EncodedImage{image.image.data(), image.image.size(), extension,
                                  "\"" + path + "\" " + imageName},
                     sampling};
  };
  // Each texture is decoded once, however many materials use it.
  std::map<int, std::shared_ptr<const Texture>> textures;
  auto textureOf = [&](int index) {
    if (const auto it = textures.find(index); it != textures.end()) return it->second;
    const auto [image, sampling] = encodedOf(index);
    auto texture = decodeTexture(image.bytes, image.size, image.extension, image.name, sampling);
    textures[index] = texture;
    return texture;
  };
  // Base colour and metalness folded into one albedo texture, sampled as the base colour is.
  auto metallicAlbedoOf = [&](int baseIndex, int metalIndex, float metallic) {
    const auto [metal, metalSampling] = encodedOf(metalIndex);
    if (baseIndex < 0) return decodeDiffuseAlbedo(nullptr, metal, metallic, metalSampling);
    const auto [base, baseSampling] = encodedOf(baseIndex);
    return decodeDiffuseAlbedo(&base, metal, metallic, baseSampling);
  };
  std::vector<GltfTextureUse> textureUse(model.materials.size());
  for (std::size_t i = 0; i < model.materials.size(); ++i)
    file.materials.push_back(diffuseMaterialOf(model.materials[i], int(i), path, file.ignored,
                                               textureOf, metallicAlbedoOf, textureUse[i]));
  bool anyTexcoords = false;
  auto accessorFloats = [&](int index, int components) {
    const auto& acc = model.accessors.at(index);
    const auto& view = model.bufferViews.at(acc.bufferView);
    const auto& buf = model.buffers.at(view.buffer);
    if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
      throw Error("glTF \"" + path + "\": accessor " + std::to_string(index) +
                  " is not float (component type " + std::to_string(acc.componentType) + ")");
    if (acc.type != TINYGLTF_TYPE_VEC3 || components != 3)
      throw Error("glTF \"" + path + "\": accessor " + std::to_string(index) +
                  " must be VEC3 for POSITION and NORMAL, not " + accessorTypeName(acc.type));
    if (acc.sparse.isSparse)
      throw Error("glTF \"" + path + "\": sparse accessors are not supported");
    const std::size_t stride = view.byteStride ? view.byteStride : sizeof(float) * components;
    if (stride < sizeof(float) * components)
      throw Error("glTF \"" + path + "\": buffer view stride " + std::to_string(stride) +
                  " is shorter than its element");
    std::vector<float> v(acc.count * components);
    for (std::size_t i = 0; i < acc.count; ++i) {
      const std::size_t off = view.byteOffset + acc.byteOffset + i * stride;
      if (off + sizeof(float) * components > buf.data.size())
        throw Error("glTF \"" + path + "\": accessor out of range");
      std::memcpy(&v[i * components], buf.data.data() + off, sizeof(float) * components);
    }
    return v;
  };
  // TEXCOORD_n: float, or unsigned byte or short normalised to 0..1 (glTF 2.0, 3.7.2.1).
  auto accessorTexcoords = [&](int index) {
    const std::string where = "glTF \"" + path + "\": TEXCOORD accessor " + std::to_string(index);
    const auto& acc = model.accessors.at(index);
    if (acc.type != TINYGLTF_TYPE_VEC2)
      throw Error(where + " must be VEC2, not " + accessorTypeName(acc.type));
    if (acc.sparse.isSparse) throw Error(where + ": sparse accessors are not supported");
    const int size = acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT            ? 4
                     : acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                     : acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE  ? 1
                                                                                   : 0;
    if (size == 0 || (size < 4 && !acc.normalized))
      throw Error(where + " must be float, or normalised unsigned byte or short");
    const auto& view = model.bufferViews.at(acc.bufferView);
    const auto& buf = model.buffers.at(view.buffer);
    const std::size_t stride = view.byteStride ? view.byteStride : std::size_t(2 * size);
    if (stride < std::size_t(2 * size))
      throw Error(where + ": buffer view stride " + std::to_string(stride) +
                  " is shorter than its element");
    std::vector<glm::dvec2> uv(acc.count);
    for (std::size_t i = 0; i < acc.count; ++i) {
      const std::size_t off = view.byteOffset + acc.byteOffset + i * stride;
      if (off + std::size_t(2 * size) > buf.data.size()) throw Error(where + " is out of range");
      for (int c = 0; c < 2; ++c) {
        const unsigned char* b = buf.data.data() + off + std::size_t(c * size);
        if (size == 4) {
          float f;
          std::memcpy(&f, b, 4);
          if (!std::isfinite(f))
            throw Error(where + " vertex " + std::to_string(i) + " is not finite");
          uv[i][c] = f;
        } else if (size == 2) {
          std::uint16_t u;
          std::memcpy(&u, b, 2);
          uv[i][c] = u / 65535.0;
        } else {
          uv[i][c] = *b / 255.0;
        }
      }
    }
    return uv;
  };
  // KHR_lights_punctual: a light sits at its node's origin and shines along the node's -Z.
  auto readNodeLight = [&](const tinygltf::Node& node, const glm::mat4& world) {
    const auto ext = node.extensions.find("KHR_lights_punctual");
    if (ext == node.extensions.end() || !ext->second.Has("light")) return;
    const int index = ext->second.Get("light").GetNumberAsInt();
    if (index < 0 || std::size_t(index) >= model.lights.size())
      throw Error("glTF \"" + path + "\": a node names light " + std::to_string(index) +
                  ", which the file does not have");
    const tinygltf::Light& l = model.lights[std::size_t(index)];
    const std::string name =
        "light " + std::to_string(index) + (l.name.empty() ? "" : " \"" + l.name + "\"");
    auto fail = [&](const std::string& why) {
      throw Error("glTF \"" + path + "\": " + name + ": " + why);
    };
    glm::vec3 color(1.0f);
    if (!l.color.empty()) {
      if (l.color.size() != 3) fail("color needs 3 numbers");
      for (int c = 0; c < 3; ++c) {
        if (!(l.color[std::size_t(c)] >= 0 && l.color[std::size_t(c)] <= kFloatMax))
          fail("color must be >= 0");
        color[c] = float(l.color[std::size_t(c)]);
      }
    }
    if (!(l.intensity >= 0 && l.intensity <= kFloatMax)) fail("intensity must be >= 0, finite");
    if (l.type == "point") {
      MeshFile::PointLight p;
      p.name = name;
      p.position = glm::vec3(world * glm::vec4(0, 0, 0, 1));
      p.color = color;
      p.intensity = l.intensity;
      if (l.extras.Has("radius")) {
        p.radius = l.extras.Get("radius").GetNumberAsDouble();
        if (!(p.radius > 0 && p.radius <= kFloatMax)) fail("extras.radius must be > 0");
      }
      if (l.range > 0)
        file.ignored.push_back(name + ": range " + std::to_string(l.range) +
                               " (lights here fall off with distance alone)");
      file.pointLights.push_back(p);
    } else if (l.type == "directional") {
      MeshFile::DirectionalLight d;
      d.name = name;
      const glm::dvec3 toward = glm::dvec3(glm::mat3(world) * glm::vec3(0, 0, 1));
      if (!(glm::length(toward) > 0) || !std::isfinite(glm::length(toward)))
        fail("its node's transform has no direction");
      d.towardLight = glm::normalize(toward);
      d.color = color;
      d.intensity = l.intensity;
      file.directionalLights.push_back(d);
    } else if (l.type == "spot") {
      fail("spot lights are not supported (a cone needs shadowed direct light; give a point "
           "light, or leave it out)");
    } else {
      fail("unknown light type \"" + l.type + "\"");
    }
  };
  // The first perspective camera in the node tree: at its node's origin, looking along -Z, +Y up.
  auto readNodeCamera = [&](const tinygltf::Node& node, const glm::mat4& world) {
    if (node.camera < 0 || file.camera) return;
    if (std::size_t(node.camera) >= model.cameras.size())
      throw Error("glTF \"" + path + "\": a node names camera " + std::to_string(node.camera) +
                  ", which the file does not have");
    const tinygltf::Camera& c = model.cameras[std::size_t(node.camera)];
    if (c.type != "perspective") {
      file.ignored.push_back("camera " + std::to_string(node.camera) + ": " + c.type +
                             " (only perspective cameras are read)");
      return;
    }
    const auto& pc = c.perspective;
    if (!(pc.yfov > 0 && pc.yfov < 3.14159) || !(pc.znear > 0))
      throw Error("glTF \"" + path + "\": camera " + std::to_string(node.camera) +
                  " needs 0 < yfov < pi and znear > 0");
    Camera cam;
    cam.position = glm::vec3(world * glm::vec4(0, 0, 0, 1));
    const glm::vec3 forward = glm::mat3(world) * glm::vec3(0, 0, -1);
    cam.target = cam.position + glm::normalize(forward);
    cam.up = glm::normalize(glm::mat3(world) * glm::vec3(0, 1, 0));
    cam.fovYDegrees = float(pc.yfov * 180.0 / 3.141592653589793);
    cam.nearPlane = float(pc.znear);
    cam.farPlane = pc.zfar > pc.znear ? float(pc.zfar) : std::max(100.0f, 1e4f * cam.nearPlane);
    file.camera = cam;
  };
  constexpr int kMaxDepth = 64; // node graphs must be trees; a cycle or a deep chain is an error
  // A node listed as the child of several parents is instanced once per path: 40 nodes that each
  // list the next one twice are 2^39 instances. These bound the work, whatever the graph.
  constexpr std::size_t kMaxNodeInstances = 100'000;
  constexpr std::size_t kMaxVertices = std::size_t(1) << 26;
  std::size_t nodeInstances = 0;
  std::function<void(int, const glm::mat4&, int)> visit = [&](int nodeIndex,
                                                              const glm::mat4& parent, int depth) {
    if (depth > kMaxDepth)
      throw Error("glTF \"" + path + "\": node hierarchy deeper than 64 (a cycle?)");
    if (++nodeInstances > kMaxNodeInstances)
      throw Error("glTF \"" + path + "\": its node graph expands to more than " +
                  std::to_string(kMaxNodeInstances) +
                  " node instances (nodes shared by several parents); the limit bounds the work");
    const auto& node = model.nodes.at(nodeIndex);
    glm::mat4 local(1.0f);
    if (node.matrix.size() == 16) {
      for (int k = 0; k < 16; ++k) local[k / 4][k % 4] = float(node.matrix[k]);
    } else {
      if (node.translation.size() == 3)
        local = glm::translate(
            local, glm::vec3(node.translation[0], node.translation[1], node.translation[2]));
      if (node.rotation.size() == 4)
        local *= glm::mat4_cast(glm::quat(float(node.rotation[3]), float(node.rotation[0]),
                                          float(node.rotation[1]), float(node.rotation[2])));
      if (node.scale.size() == 3)
        local = glm::scale(local, glm::vec3(node.scale[0], node.scale[1], node.scale[2]));
    }
    const glm::mat4 world = parent * local;
    const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(world)));
    readNodeLight(node, world);
    readNodeCamera(node, world);
    if (node.mesh >= 0)
      for (const auto& prim : model.meshes.at(node.mesh).primitives) {
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) continue;
        const auto pos = prim.attributes.find("POSITION");
        if (pos == prim.attributes.end()) continue;
        const std::vector<float> p = accessorFloats(pos->second, 3);
        const std::size_t base = out.positions.size(), count = p.size() / 3;
        if (base + count > kMaxVertices)
          throw Error("glTF \"" + path + "\": more than " + std::to_string(kMaxVertices) +
                      " vertices once its nodes are instanced; the limit bounds the work");
        for (std::size_t i = 0; i < count; ++i)
          out.positions.push_back(
              glm::vec3(world * glm::vec4(p[3 * i], p[3 * i + 1], p[3 * i + 2], 1.0f)));
        const auto nrm = prim.attributes.find("NORMAL");
        std::vector<float> nv =
            nrm != prim.attributes.end() ? accessorFloats(nrm->second, 3) : std::vector<float>();
        for (std::size_t i = 0; i < count; ++i) {
          if (nv.size() != p.size()) {
            out.normals.push_back(glm::vec3(0.0f)); // none in the file: smoothed below
            continue;
          }
          // glTF requires unit normals (spec 3.7.2.1); a NaN, inf or vanishing one would shade
          // every pixel it touches NaN, far from this file.
          const glm::dvec3 n(nv[3 * i], nv[3 * i + 1], nv[3 * i + 2]);
          const double len = glm::length(n);
          if (!(len >= 0.5 && len <= 2.0))
            throw Error("glTF \"" + path + "\": NORMAL accessor " + std::to_string(nrm->second) +
                        " vertex " + std::to_string(i) + " is (" + json(n.x).dump() + ", " +
                        json(n.y).dump() + ", " + json(n.z).dump() +
                        "), not a unit vector as glTF requires");
          const glm::vec3 worldNormal = glm::normalize(normalMatrix * glm::vec3(n / len));
          if (!std::isfinite(worldNormal.x) || !std::isfinite(worldNormal.y) ||
              !std::isfinite(worldNormal.z))
            throw Error("glTF \"" + path + "\": node " + std::to_string(nodeIndex) +
                        " has a singular transform (a zero scale?): its normals are undefined");
          out.normals.push_back(worldNormal);
        }
        const int material =
            prim.material >= 0 && std::size_t(prim.material) < model.materials.size()
                ? prim.material
                : -1;
        if (material >= 0 && textureUse[std::size_t(material)].textured) {
          const GltfTextureUse& use = textureUse[std::size_t(material)];
          const std::string set = "TEXCOORD_" + std::to_string(use.texCoord);
          const auto tc = prim.attributes.find(set);
          if (tc == prim.attributes.end())
            throw Error("glTF \"" + path + "\": mesh " + std::to_string(node.mesh) + ": material " +
                        std::to_string(material) + " reads " + set +
                        ", which a primitive using it does not have");
          const std::vector<glm::dvec2> uv = accessorTexcoords(tc->second);
          if (uv.size() != count)
            throw Error("glTF \"" + path + "\": " + set + " accessor " +
                        std::to_string(tc->second) + " has " + std::to_string(uv.size()) +
                        " elements for " + std::to_string(count) + " positions");
          for (const glm::dvec2& t : uv)
            out.texcoords.push_back(glm::vec2(glm::dvec2(use.transform * glm::dvec3(t, 1.0))));
          anyTexcoords = true;
        } else {
          out.texcoords.resize(out.positions.size(), glm::vec2(0.0f));
        }
        if (prim.indices >= 0) {
          const auto& acc = model.accessors.at(prim.indices);
          const auto& view = model.bufferViews.at(acc.bufferView);
          const auto& buf = model.buffers.at(view.buffer);
          if (acc.type != TINYGLTF_TYPE_SCALAR ||
              (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT &&
               acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
               acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE))
            throw Error("glTF \"" + path + "\": index accessor " + std::to_string(prim.indices) +
                        " must be SCALAR unsigned byte, short or int");
          const int size = acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT     ? 4
                           : acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                                                                                         : 1;
          for (std::size_t i = 0; i < acc.count; ++i) {
            const std::size_t off =
                view.byteOffset + acc.byteOffset + i * (view.byteStride ? view.byteStride : size);
            if (off + size > buf.data.size())
              throw Error("glTF \"" + path + "\": index accessor out of range");
            std::uint32_t v = 0;
            std::memcpy(&v, buf.data.data() + off, size);
            if (v >= count) throw Error("glTF \"" + path + "\": index out of range");
            out.indices.push_back(std::uint32_t(base + v));
          }
        } else {
          for (std::size_t i = 0; i < count; ++i) out.indices.push_back(std::uint32_t(base + i));
        }
        file.triangleMaterial.resize(out.indices.size() / 3, material);
      }
    for (int child : node.children) visit(child, world, depth + 1);
  };
  const int sceneIndex = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (model.scenes.empty()) throw Error("glTF \"" + path + "\" has no scene");
  try {
    for (int n : model.scenes.at(sceneIndex).nodes) visit(n, glm::mat4(1.0f), 0);
  } catch (const std::out_of_range&) {
    throw Error("glTF \"" + path +
                "\" refers to a missing node, mesh, accessor, buffer view or buffer");
  }
  if (out.indices.empty()) throw Error("glTF \"" + path + "\" has no triangles");
  bool missingNormals = false;
  for (const auto& n : out.normals) missingNormals = missingNormals || n == glm::vec3(0.0f);
  if (missingNormals) smoothNormals(out);
  if (!anyTexcoords) out.texcoords.clear();
  // Primitives whose index count is not a multiple of 3 leave a partial triangle: cut to whole
  // ones.
  out.indices.resize(out.indices.size() / 3 * 3);
  file.triangleMaterial.resize(out.indices.size() / 3, -1);
  return file;
}

namespace {

// One parser per top-level key of a scene file, run in the order of kSceneKeys: materials before
// the meshes that name them, sh_order and the lights before the probe samples taken from them.
struct SceneParser {
  Reader r;
  std::string baseDir;
  Scene s;
  std::map<std::string, int> materialIndex{{"default", 0}};
  struct Orientation {
    FaceOrientation faces;
    bool recomputeNormals; // OBJ: normals follow the winding; glTF: the file's, negated
  };
  std::vector<Orientation> orientations;     // per mesh
  std::vector<DiscLightFit> discsFromCoeffs; // the lights of the last coefficient file read
  bool cameraGiven = false, cameraFromFile = false;
  struct Split {
    std::size_t mesh;                  // index in s.meshes
    std::vector<int> triangleMaterial; // the file's material per triangle, -1: none
    int materialBase;                  // where the file's materials start in s.materials
  };
  std::vector<Split> splits;
  std::vector<EnvironmentSource> fileDirectionalLights;

  // A room holds its probe grid: most of the centres of the grid box's 3x3x3 blocks lie inside
  // it. An object's grid surrounds it, and the box's centre alone may fall inside the object (the
  // viewer's bunny did, and was turned inside out).
  bool holdsProbeGrid(const Mesh& mesh) const {
    if (!s.volume) return false;
    int inside = 0;
    for (int k = 0; k < 27; ++k) {
      const glm::dvec3 f((k % 3 + 0.5) / 3.0, (k / 3 % 3 + 0.5) / 3.0, (k / 9 + 0.5) / 3.0);
      inside +=
          meshEncloses(mesh, s.volume->boundsMin + f * (s.volume->boundsMax - s.volume->boundsMin));
    }
    return inside > 13;
  }

  // FaceOrientation::Auto, once lights, camera and grid are known (docs/scene.md).
  void orientClosedMeshes() {
    std::vector<glm::dvec3> inside;
    for (const auto& l : s.sphericalLights) inside.push_back(glm::dvec3(l.position));
    inside.push_back(glm::dvec3(s.camera.position));
    for (std::size_t i = 0; i < s.meshes.size(); ++i) {
      Mesh& mesh = s.meshes[i];
      if (orientations[i].faces != FaceOrientation::Auto || !isClosedMesh(mesh)) continue;
      bool room = holdsProbeGrid(mesh);
      for (const auto& q : inside) room = room || meshEncloses(mesh, q);
      const bool facesOut = signedVolume(mesh) > 0.0;
      if (room == facesOut) flipFaces(mesh, orientations[i].recomputeNormals);
    }
  }

  std::string resolve(const std::string& p) const { return (fs::path(baseDir) / p).string(); }

  void shOrder(const json& v) {
    if (!v.is_number_integer()) r.fail("sh_order", "must be an integer 2..5");
    s.shOrder = v.get<int>();
    if (s.shOrder < 2 || s.shOrder > 5) r.fail("sh_order", "must be an integer 2..5");
  }

  void camera(const json& v) {
    cameraGiven = true;
    const json& c = v;
    r.onlyKeys(c, "camera",
               {"position", "target", "up", "fov_y_degrees", "near", "far", "exposure"});
    if (c.contains("position")) s.camera.position = r.vec3(c["position"], "camera.position");
    if (c.contains("target")) s.camera.target = r.vec3(c["target"], "camera.target");
    if (c.contains("up")) s.camera.up = r.vec3(c["up"], "camera.up");
    if (c.contains("fov_y_degrees"))
      s.camera.fovYDegrees = float(r.number(c["fov_y_degrees"], "camera.fov_y_degrees"));
    if (c.contains("near")) s.camera.nearPlane = float(r.number(c["near"], "camera.near"));
    if (c.contains("far")) s.camera.farPlane = float(r.number(c["far"], "camera.far"));
    if (c.contains("exposure")) {
      const double e = r.number(c["exposure"], "camera.exposure");
      if (!(std::abs(e) <= 64)) r.fail("camera.exposure", "must be within -64..64 stops");
      s.camera.exposure = float(e);
    }
    const glm::dvec3 view = glm::dvec3(s.camera.target) - glm::dvec3(s.camera.position);
    const glm::dvec3 up(s.camera.up);
    const bool alongView =
        !(glm::length(glm::cross(view, up)) > 1e-4 * glm::length(view) * glm::length(up));
    if (glm::length(view) > 0 && alongView) {
      if (c.contains("up"))
        r.fail("camera.up", "is zero or along the view direction (target - position); give one "
                            "across it");
      // Straight down (or up) with the default +Y: screen top -Z looking down, +Z looking up,
      // so x runs to the right as in a plan view.
      s.camera.up = glm::vec3(0.0f, 0.0f, view.y < 0 ? -1.0f : 1.0f);
      s.loadWarnings.push_back(std::string("camera: it looks straight ") +
                               (view.y < 0 ? "down" : "up") +
                               " and the default up [0, 1, 0] is "
                               "along the view; using up [0, 0, " +
                               (view.y < 0 ? "-1" : "1") + "] (give \"up\" to choose)");
    }
  }

  // {"axis": [x, y, z], "degrees": a}: a turn by a about the axis, right-handed (active).
  glm::dmat3 rotation(const json& v, const std::string& f) const {
    r.onlyKeys(v, f, {"axis", "degrees"});
    const glm::dvec3 axis(r.vec3(v.value("axis", json()), f + ".axis"));
    if (!(glm::length(axis) > 0)) r.fail(f + ".axis", "must not be zero");
    const double degrees = r.number(v.value("degrees", json()), f + ".degrees");
    if (!(std::abs(degrees) <= 36000)) r.fail(f + ".degrees", "must be within -36000..36000");
    return glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::normalize(axis)));
  }

  // "hanning" or {"kind": "hanning", "cutoff": 2.5}; kinds none|hanning|lanczos|auto.
  void environmentWindow(const json& v) {
    const json kind = v.is_object() ? v.value("kind", json()) : v;
    if (v.is_object()) r.onlyKeys(v, "environment_window", {"kind", "cutoff"});
    try {
      s.environmentWindow = parseWindowKind(r.string(kind, "environment_window").c_str());
    } catch (const Error& e) {
      if (std::string(e.what()).rfind(r.label, 0) == 0) throw;
      r.fail("environment_window", e.what());
    }
    if (v.is_object() && v.contains("cutoff")) {
      const double c = r.number(v["cutoff"], "environment_window.cutoff");
      if (!(c >= 0 && c <= 64)) r.fail("environment_window.cutoff", "must be within 0..64");
      s.environmentWindowCutoff = c;
    }
  }

  void background(const json& v) {
    const std::string b = r.string(v, "background");
    if (b == "black")
      s.background = Background::Black;
    else if (b == "environment")
      s.background = Background::Environment;
    else
      r.fail("background", "must be \"black\" or \"environment\", got \"" + b + "\"");
  }

  void materials(const json& v) {
    if (!v.is_array()) r.fail("materials", "must be an array");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const json& m = v[i];
      const std::string f = "materials[" + std::to_string(i) + "]";
      r.onlyKeys(m, f, {"name", "albedo", "emission"});
      Material mat;
      mat.name = r.string(m.value("name", json()), f + ".name");
      if (m.contains("albedo")) mat.albedo = r.vec3(m["albedo"], f + ".albedo");
      if (m.contains("emission")) mat.emission = r.light(m["emission"], f + ".emission");
      if (materialIndex.count(mat.name) && mat.name != "default")
        r.fail(f + ".name", "duplicate material \"" + mat.name + "\"");
      if (mat.name == "default")
        s.materials[0] = mat;
      else {
        materialIndex[mat.name] = int(s.materials.size());
        s.materials.push_back(mat);
      }
    }
  }

  void meshes(const json& v) {
    if (!v.is_array()) r.fail("meshes", "must be an array");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const json& m = v[i];
      const std::string f = "meshes[" + std::to_string(i) + "]";
      r.onlyKeys(m, f,
                 {"obj", "gltf", "sphere", "material", "scale", "translate", "faces", "file_lights",
                  "point_light_radius"});
      FaceOrientation faces = FaceOrientation::Auto;
      if (m.contains("faces")) {
        const std::string mode = r.string(m["faces"], f + ".faces");
        if (mode == "keep")
          faces = FaceOrientation::Keep;
        else if (mode == "flip")
          faces = FaceOrientation::Flip;
        else if (mode != "auto")
          r.fail(f + ".faces", "must be \"auto\", \"keep\" or \"flip\"");
      }
      Mesh mesh;
      MeshFile file; // obj and gltf: the materials, lights and camera beside the triangles
      r.oneKind(m, f, {"obj", "gltf", "sphere"});
      try {
        if (m.contains("obj")) {
          file =
              readObjFile(resolve(r.string(m["obj"], f + ".obj")), faces != FaceOrientation::Auto);
          mesh = std::move(file.mesh);
        } else if (m.contains("gltf")) {
          file = readGltfFile(resolve(r.string(m["gltf"], f + ".gltf")));
          mesh = std::move(file.mesh);
        } else if (m.contains("sphere")) {
          const json& sp = m["sphere"];
          r.onlyKeys(sp, f + ".sphere", {"center", "radius", "segments"});
          const glm::vec3 c =
              sp.contains("center") ? r.vec3(sp["center"], f + ".sphere.center") : glm::vec3(0.0f);
          const double radius =
              sp.contains("radius") ? r.number(sp["radius"], f + ".sphere.radius") : 1.0;
          const double seg =
              sp.contains("segments") ? r.number(sp["segments"], f + ".sphere.segments") : 64.0;
          if (!(radius > 0)) r.fail(f + ".sphere.radius", "must be > 0");
          if (!(seg >= 4 && seg <= 4096) || seg != std::floor(seg))
            r.fail(f + ".sphere.segments", "must be an integer within 4..4096");
          mesh = makeSphere(c, float(radius), int(seg));
        } else {
          r.fail(f, "needs one of \"obj\", \"gltf\" or \"sphere\"");
        }
      } catch (const Error& e) {
        if (std::string(e.what()).rfind(r.label, 0) == 0) throw;
        r.fail(f, e.what());
      }
      const float scale = m.contains("scale") ? float(r.number(m["scale"], f + ".scale")) : 1.0f;
      const glm::vec3 t =
          m.contains("translate") ? r.vec3(m["translate"], f + ".translate") : glm::vec3(0.0f);
      if (!(scale > 0.0f)) r.fail(f + ".scale", "must be > 0");
      for (auto& p : mesh.positions) {
        p = scale * p + t;
        if (!(std::abs(p.x) <= kMaxSceneCoordinate && std::abs(p.y) <= kMaxSceneCoordinate &&
              std::abs(p.z) <= kMaxSceneCoordinate))
          r.fail(f, "a vertex lies beyond the ray caster's range (|x| <= 1e18) once scaled and "
                    "moved");
      }
      const std::string matName =
          m.contains("material") ? r.string(m["material"], f + ".material") : "default";
      const auto it = materialIndex.find(matName);
      if (it == materialIndex.end())
        r.fail(f + ".material", "unknown material \"" + matName + "\"");
      mesh.material = it->second;
      if (faces == FaceOrientation::Flip) flipFaces(mesh, m.contains("obj"));
      mesh.name = f;
      for (const char* key : {"obj", "gltf"})
        if (m.contains(key)) mesh.name += " (" + m[key].get<std::string>() + ")";
      for (const std::string& what : file.ignored)
        s.loadWarnings.push_back(mesh.name + ": " + what + " is ignored");
      // The file's materials, unless the entry names one for all of it.
      if (!m.contains("material") && !file.materials.empty()) {
        const int base = int(s.materials.size());
        for (Material mat : file.materials) {
          mat.name = mesh.name + " " + mat.name;
          s.materials.push_back(mat);
        }
        splits.push_back({s.meshes.size(), std::move(file.triangleMaterial), base});
      }
      bool fileLights = true;
      if (m.contains("file_lights")) {
        if (!m["file_lights"].is_boolean()) r.fail(f + ".file_lights", "must be true or false");
        fileLights = m["file_lights"].get<bool>();
      }
      const double defaultRadius =
          m.contains("point_light_radius")
              ? r.number(m["point_light_radius"], f + ".point_light_radius")
              : kDefaultPointLightRadius;
      if (!(defaultRadius > 0)) r.fail(f + ".point_light_radius", "must be > 0");
      const double lightScale =
          m.contains("light_scale") ? r.number(m["light_scale"], f + ".light_scale") : 1.0;
      if (!(lightScale >= 0)) r.fail(f + ".light_scale", "must be >= 0");
      if (fileLights) addFileLights(file, mesh.name, scale, t, defaultRadius, lightScale);
      if (file.camera && !cameraGiven && !cameraFromFile) {
        Camera c = *file.camera;
        c.position = scale * c.position + t;
        c.target = scale * c.target + t;
        c.nearPlane *= scale;
        c.farPlane *= scale;
        s.camera = c;
        cameraFromFile = true;
      }
      orientations.push_back({faces, m.contains("obj")});
      s.meshes.push_back(std::move(mesh));
    }
  }

  // KHR_lights_punctual, in photometric units, to radiometric ones at 683 lm/W (the luminous
  // efficacy that defines the candela; docs/conventions.md), times the entry's light_scale. A
  // point light of I candela is then a radiant intensity I/683, a sphere of radius r and uniform
  // radiance L = (I/683) / (pi r^2): a sphere's intensity is L times its projected area pi r^2, so
  // at distance d it gives E = (I/683) cos(theta) / d^2, the point light's. A directional light
  // of E lux is a directional term of colour E/683 times its colour.
  void addFileLights(const MeshFile& file, const std::string& from, float scale, const glm::vec3& t,
                     double defaultRadius, double lightScale) {
    for (const auto& p : file.pointLights) {
      SphericalLightSource l;
      l.position = scale * p.position + t;
      const double radius = p.radius > 0 ? scale * p.radius : defaultRadius;
      l.radius = float(radius);
      const double k =
          lightScale * p.intensity / kLumensPerWatt / (3.141592653589793 * radius * radius);
      for (int c = 0; c < 3; ++c) {
        const double L = k * p.color[c];
        if (!(L <= kFloatMax))
          r.fail(from, p.name + ": its radiance overflows float (intensity over pi r^2)");
        l.radiance[c] = float(L);
      }
      s.sphericalLights.push_back(l);
    }
    for (const auto& d : file.directionalLights) {
      EnvironmentSource src;
      src.kind = EnvironmentSource::Kind::Directional;
      src.direction = d.towardLight;
      src.color = glm::vec3(glm::dvec3(d.color) * (lightScale * d.intensity / kLumensPerWatt));
      fileDirectionalLights.push_back(src);
    }
  }

  // The files' directional lights join the environment once it is parsed.
  void addFileDirectionalLights() {
    for (EnvironmentSource& src : fileDirectionalLights) {
      const ShRgb term =
          directionalLight(kEnvironmentDetailOrder, src.direction, glm::dvec3(src.color));
      if (s.environment.order == 0) s.environment = ShRgb(s.shOrder);
      s.environment += withOrder(term, s.shOrder);
      if (s.environmentDetail.order == 0) s.environmentDetail = ShRgb(kEnvironmentDetailOrder);
      s.environmentDetail += term;
      s.environmentSources.push_back(std::move(src));
    }
    fileDirectionalLights.clear();
  }

  // A file mesh whose triangles carry several materials becomes one mesh per material (after
  // orientation, which looks at the file's mesh whole), each with only the vertices it uses.
  void splitByMaterial() {
    std::vector<Mesh> out;
    std::size_t next = 0;
    for (std::size_t k = 0; k < s.meshes.size(); ++k) {
      Mesh& whole = s.meshes[k];
      if (next >= splits.size() || splits[next].mesh != k) {
        out.push_back(std::move(whole));
        continue;
      }
      const Split& split = splits[next++];
      std::vector<int> order; // material ids in order of first use
      for (int id : split.triangleMaterial)
        if (std::find(order.begin(), order.end(), id) == order.end()) order.push_back(id);
      for (int id : order) {
        Mesh part;
        part.material = id >= 0 ? split.materialBase + id : whole.material;
        part.name =
            whole.name + " [" +
            (id >= 0 ? s.materials[std::size_t(part.material)].name : std::string("no material")) +
            "]";
        std::vector<std::uint32_t> remap(whole.positions.size(), UINT32_MAX);
        for (std::size_t t = 0; t < split.triangleMaterial.size(); ++t) {
          if (split.triangleMaterial[t] != id) continue;
          for (int c = 0; c < 3; ++c) {
            const std::uint32_t v = whole.indices[3 * t + std::size_t(c)];
            if (remap[v] == UINT32_MAX) {
              remap[v] = std::uint32_t(part.positions.size());
              part.positions.push_back(whole.positions[v]);
              part.normals.push_back(whole.normals[v]);
              if (!whole.texcoords.empty()) part.texcoords.push_back(whole.texcoords[v]);
            }
            part.indices.push_back(remap[v]);
          }
        }
        out.push_back(std::move(part));
      }
    }
    s.meshes = std::move(out);
    splits.clear();
  }

  void sphericalLights(const json& v) {
    if (!v.is_array()) r.fail("spherical_lights", "must be an array");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const json& l = v[i];
      const std::string f = "spherical_lights[" + std::to_string(i) + "]";
      r.onlyKeys(l, f, {"position", "radius", "radiance", "shade_direct", "drawn"});
      SphericalLightSource src;
      src.position = r.vec3(l.value("position", json()), f + ".position");
      src.radius = float(r.number(l.value("radius", json()), f + ".radius"));
      if (src.radius < 0) r.fail(f + ".radius", "must be >= 0");
      src.radiance = r.light(l.value("radiance", json()), f + ".radiance");
      if (l.contains("shade_direct")) {
        if (!l["shade_direct"].is_boolean()) r.fail(f + ".shade_direct", "must be true or false");
        src.shadeDirect = l["shade_direct"].get<bool>();
      }
      if (l.contains("drawn")) {
        const std::string drawn = r.string(l["drawn"], f + ".drawn");
        if (drawn != "probes" && drawn != "per-pixel")
          r.fail(f + ".drawn", "must be \"probes\" or \"per-pixel\", got \"" + drawn + "\"");
        src.inProbes = drawn == "probes";
      }
      s.sphericalLights.push_back(src);
    }
  }

  // One term of "environment" as given (a map, a coefficient file or an analytic light); the disc
  // lights a coefficient file carries go to discsFromCoeffs.
  EnvironmentSource environmentSource(const json& e, const std::string& f) {
    EnvironmentSource src;
    using Kind = EnvironmentSource::Kind;
    r.oneKind(e, f, {"map", "coeffs", "directional", "disc", "hemisphere"});
    if (e.contains("map")) {
      EnvMap m = loadEnvMap(resolve(r.string(e["map"], f + ".map")));
      src.kind = m.layout == EnvLayout::LatLong ? Kind::LatLongMap : Kind::CubeMap;
      if (src.kind == Kind::LatLongMap)
        src.latLong = std::make_shared<const Image>(std::move(m.latLong));
      else
        src.cube = std::make_shared<const CubeMap>(std::move(m.cube));
    } else if (e.contains("coeffs")) {
      src.kind = Kind::Coefficients;
      CoeffsFile file = loadCoeffsFile(resolve(r.string(e["coeffs"], f + ".coeffs")));
      src.coefficients = toConvention(file.coeffs, ShConvention::CondonShortley);
      discsFromCoeffs = std::move(file.lights); // an extracted sun comes with its residual
    } else if (e.contains("directional")) {
      const json& d = e["directional"];
      r.onlyKeys(d, f + ".directional", {"dir", "color"});
      src.kind = Kind::Directional;
      src.direction =
          unitDirection(glm::dvec3(r.vec3(d.value("dir", json()), f + ".directional.dir")), "dir");
      if (d.contains("color")) src.color = r.light(d["color"], f + ".directional.color");
    } else if (e.contains("disc")) {
      const json& d = e["disc"];
      r.onlyKeys(d, f + ".disc", {"dir", "half_angle", "color"});
      src.kind = Kind::Disc;
      src.direction =
          unitDirection(glm::dvec3(r.vec3(d.value("dir", json()), f + ".disc.dir")), "dir");
      src.halfAngle = r.number(d.value("half_angle", json()), f + ".disc.half_angle");
      if (d.contains("color")) src.color = r.light(d["color"], f + ".disc.color");
    } else if (e.contains("hemisphere")) {
      const json& h = e["hemisphere"];
      r.onlyKeys(h, f + ".hemisphere", {"up", "sky", "ground"});
      src.kind = Kind::Hemisphere;
      if (h.contains("up"))
        src.direction = unitDirection(glm::dvec3(r.vec3(h["up"], f + ".hemisphere.up")), "up");
      src.sky = r.light(h.value("sky", json()), f + ".hemisphere.sky");
      src.ground = r.light(h.value("ground", json()), f + ".hemisphere.ground");
    } else {
      r.fail(f, "needs one of \"map\", \"coeffs\", \"directional\", \"disc\", \"hemisphere\"");
    }
    return src;
  }

  static ShRgb project(const EnvironmentSource& src, int order) {
    using Kind = EnvironmentSource::Kind;
    switch (src.kind) {
    case Kind::LatLongMap:
      return projectLatLong(*src.latLong, order);
    case Kind::CubeMap:
      return projectCubeMap(*src.cube, order);
    case Kind::Coefficients:
      return withOrder(src.coefficients, order);
    case Kind::Directional:
      return directionalLight(order, src.direction, src.color);
    case Kind::Disc:
      return discLight(order, src.direction, src.halfAngle, src.color);
    case Kind::Hemisphere:
      return hemisphereLight(order, src.direction, src.sky, src.ground);
    }
    return ShRgb(order);
  }

  void environment(const json& v) {
    if (!v.is_array())
      r.fail("environment",
             "must be an array of terms (map, coeffs, directional, disc, hemisphere)");
    // Every term is projected at this order: kept whole for the bake (environmentDetail) and
    // truncated to sh_order for the SH renderers.
    const int order = kEnvironmentDetailOrder;
    ShRgb sum(order);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const json& e = v[i];
      const std::string f = "environment[" + std::to_string(i) + "]";
      r.onlyKeys(e, f,
                 {"map", "coeffs", "directional", "disc", "hemisphere", "intensity", "rotation"});
      const double intensity =
          e.contains("intensity") ? r.number(e["intensity"], f + ".intensity") : 1.0;
      if (intensity < 0) r.fail(f + ".intensity", "must be >= 0 (light is never negative)");
      const glm::dmat3 R =
          e.contains("rotation") ? rotation(e["rotation"], f + ".rotation") : glm::dmat3(1.0);
      ShRgb term(order);
      try {
        discsFromCoeffs.clear();
        EnvironmentSource src = environmentSource(e, f);
        src.intensity = intensity;
        src.rotation = R;
        term = project(src, order);
        s.environmentSources.push_back(std::move(src));
        for (const DiscLightFit& d : discsFromCoeffs) {
          EnvironmentSource disc;
          disc.kind = EnvironmentSource::Kind::Disc;
          disc.direction = d.direction;
          disc.halfAngle = d.halfAngle;
          disc.color = d.radiance;
          disc.intensity = intensity;
          disc.rotation = R;
          term += project(disc, order);
          s.environmentSources.push_back(std::move(disc));
        }
        if (e.contains("rotation")) term = rotate(term, R); // projected in the term's own frame
      } catch (const Error& ex) {
        if (std::string(ex.what()).rfind(r.label, 0) == 0) throw;
        r.fail(f, ex.what());
      }
      term *= intensity;
      sum += term;
      for (const auto& c : sum.coeffs)
        if (!(std::abs(c.x) <= kFloatMax && std::abs(c.y) <= kFloatMax &&
              std::abs(c.z) <= kFloatMax))
          r.fail(f, "its light overflows float range (intensity times colour or map values too "
                    "large)");
    }
    s.environment = withOrder(sum, s.shOrder);
    s.environmentDetail = sum;
  }

  void probeSamples(const json& v) {
    if (!v.is_array()) r.fail("probe_samples", "must be an array");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const json& p = v[i];
      const std::string f = "probe_samples[" + std::to_string(i) + "]";
      r.onlyKeys(p, f, {"position"});
      s.probeSamples.push_back(
          probeSampleFromLights(s, r.vec3(p.value("position", json()), f + ".position")));
    }
  }

  void volume(const json& v) {
    r.onlyKeys(v, "volume", {"min", "max", "dims", "spacing", "order"});
    VolumeGrid g;
    g.boundsMin = glm::dvec3(r.vec3(v.value("min", json()), "volume.min"));
    g.boundsMax = glm::dvec3(r.vec3(v.value("max", json()), "volume.max"));
    const double order = v.contains("order") ? r.number(v["order"], "volume.order") : 3.0;
    // The shaders evaluate orders 2-5 (as sh_order); docs/volume.md says the same.
    if (!(order >= 2 && order <= 5) || order != std::floor(order))
      r.fail("volume.order", "must be an integer within 2..5");
    g.order = int(order);
    if (v.contains("dims") == v.contains("spacing"))
      r.fail("volume", "needs exactly one of \"dims\" or \"spacing\"");
    if (v.contains("dims")) {
      const glm::vec3 d = r.vec3(v["dims"], "volume.dims");
      for (int a = 0; a < 3; ++a) {
        if (!(d[a] >= 1 && d[a] <= 1e6) || d[a] != std::floor(d[a]))
          r.fail("volume.dims", "must be integers within 1..1000000");
        g.dims[a] = int(d[a]);
      }
    } else {
      const double sp = r.number(v["spacing"], "volume.spacing");
      if (!(sp > 0)) r.fail("volume.spacing", "must be > 0");
      for (int a = 0; a < 3; ++a) {
        const double cells = std::ceil((g.boundsMax[a] - g.boundsMin[a]) / sp - 1e-9);
        if (!(cells >= 0 && cells < 1e6)) r.fail("volume.spacing", "gives too many probes");
        g.dims[a] = int(cells) + 1;
      }
    }
    try {
      checkGrid(g);
    } catch (const Error& e) {
      r.fail("volume", e.what());
    }
    const char* axisName[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      // Embree refuses rays whose origin has a coordinate beyond 1.844e18 (FLT_LARGE in its
      // RayK::valid); probes are ray origins.
      for (const auto& [bound, field] :
           {std::pair{g.boundsMin[a], "volume.min"}, std::pair{g.boundsMax[a], "volume.max"}})
        if (!(std::abs(bound) <= kMaxSceneCoordinate))
          r.fail(field, std::string(axisName[a]) + " = " + shortNumber(bound) +
                            " is beyond the ray caster's range (|x| <= 1e18)");
      if (g.dims[a] < 2) continue;
      const double extent = g.boundsMax[a] - g.boundsMin[a];
      if (!(extent > 0))
        r.fail("volume.max", std::string(axisName[a]) + " equals volume.min's with " +
                                 std::to_string(g.dims[a]) +
                                 " probes on that axis: give the box an extent, or 1 probe");
      // Probes are float positions: spacing below ~100 float steps at the box's coordinates makes
      // neighbours coincide or drift (float has 2^-23 relative precision).
      const double spacing = extent / (g.dims[a] - 1);
      const double magnitude = std::max(std::abs(g.boundsMin[a]), std::abs(g.boundsMax[a]));
      if (spacing < kMinRelativeSpacing * magnitude)
        r.fail("volume", "the probe spacing " + shortNumber(spacing) + " on " + axisName[a] +
                             " is below float precision at coordinates of " +
                             shortNumber(magnitude) + " (at least " +
                             shortNumber(kMinRelativeSpacing) +
                             " of them); move the box nearer the origin or use fewer probes");
    }
    s.volume = g;
  }
};

using KeyParser = void (SceneParser::*)(const json&);
const std::pair<const char*, KeyParser> kSceneKeys[] = {
    {"sh_order", &SceneParser::shOrder},
    {"camera", &SceneParser::camera},
    {"background", &SceneParser::background},
    {"materials", &SceneParser::materials},
    {"meshes", &SceneParser::meshes},
    {"spherical_lights", &SceneParser::sphericalLights},
    {"environment", &SceneParser::environment},
    {"environment_window", &SceneParser::environmentWindow},
    {"probe_samples", &SceneParser::probeSamples},
    {"volume", &SceneParser::volume},
};

} // namespace

Scene parseScene(const std::string& text, const std::string& baseDir, const std::string& label) {
  SceneParser parser{Reader{label}, baseDir, Scene{}, {{"default", 0}}, {}, {}};
  json j;
  try {
    j = detail::parseStrictJson(text);
  } catch (const json::exception& e) {
    throw Error(label + ": malformed JSON: " + e.what());
  } catch (const Error& e) {
    throw Error(label + ": " + e.what());
  }
  if (!j.is_object()) parser.r.fail("scene", "must be an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const auto& [key, parse] : kSceneKeys) known = known || it.key() == key;
    if (!known) parser.r.fail("scene." + it.key(), "unknown field");
  }
  for (const auto& [key, parse] : kSceneKeys)
    if (j.contains(key)) (parser.*parse)(j[key]);
  parser.addFileDirectionalLights();
  parser.orientClosedMeshes();
  parser.splitByMaterial();
  try {
    validateScene(parser.s);
  } catch (const Error& e) {
    throw Error(label + ": " + e.what());
  }
  return std::move(parser.s);
}

Scene loadScene(const std::string& path) {
  requireRegularFile(path, "scene");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseScene(ss.str(), fs::path(path).parent_path().string(),
                    fs::path(path).filename().string());
}

} // namespace prtlight::io
