#pragma once
// JSON as every prtlight input reads it: a key given twice in one object is an error (nlohmann
// would keep the last one without a word).
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <prtlight/core/error.hpp>

namespace prtlight::io::detail {

// Parses text; throws nlohmann's exception for malformed JSON and Error("duplicate key ...")
// naming the key and the path of the object that holds it twice ("camera", "meshes[1]").
inline nlohmann::json parseStrictJson(const std::string& text) {
  using nlohmann::json;
  struct Level {
    std::set<std::string> keys;
    std::string path;
    bool isObject = true;
    std::size_t items = 0; // an array's elements so far
  };
  std::vector<Level> levels;
  std::string lastKey;
  auto childPath = [&]() -> std::string {
    if (levels.empty()) return "";
    const Level& up = levels.back();
    if (up.isObject) return up.path.empty() ? lastKey : up.path + "." + lastKey;
    return up.path + "[" + std::to_string(up.items) + "]";
  };
  auto countItem = [&] {
    if (!levels.empty() && !levels.back().isObject) ++levels.back().items;
  };
  json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
    case json::parse_event_t::object_start:
    case json::parse_event_t::array_start:
      levels.push_back({{}, childPath(), event == json::parse_event_t::object_start, 0});
      break;
    case json::parse_event_t::object_end:
    case json::parse_event_t::array_end:
      levels.pop_back();
      countItem();
      break;
    case json::parse_event_t::key: {
      lastKey = parsed.get<std::string>();
      Level& object = levels.back();
      if (!object.keys.insert(lastKey).second)
        throw Error("duplicate key \"" + lastKey + "\"" +
                    (object.path.empty() ? "" : " in " + object.path) + ": give each key once");
      break;
    }
    case json::parse_event_t::value:
      countItem();
      break;
    }
    return true;
  };
  return json::parse(text, check);
}

} // namespace prtlight::io::detail
