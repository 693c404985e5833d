// `prtlight render`: render a scene file offscreen (docs/scene.md).
#include "commands.hpp"

#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/gl/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/scene_io.hpp>

#include <cmath>
#include <iostream>

#include "cli_util.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  std::string size;
  std::string out;
  std::string input;
  std::string backend = "auto";
  double exposure = 0.0;
};

} // namespace

Subcommand addRender(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* renderCmd = app.add_subcommand("render", "render a scene file offscreen (docs/scene.md)");
  renderCmd->add_option("scene", o.input, "scene JSON file")->required();
  renderCmd->add_option("--backend", o.backend, "auto|egl|egl-gpu|osmesa|cpu")->default_str("auto");
  renderCmd->add_option("--size", o.size, "output size WxH")->default_str("512x512");
  renderCmd->add_option("--exposure", o.exposure, "8-bit outputs only: scale by 2^exposure");
  addOut(renderCmd, o.out, true);
  return {renderCmd, [stored] {
            Options& a = *stored;
            int w = 512, h = 512;
            if (!a.size.empty()) parseSize(a.size, w, h);
            if (a.backend != "cpu") gl::parseBackend(a.backend); // validate before loading anything
            const Scene scene = io::loadScene(a.input);
            Image img;
            if (a.backend == "cpu") {
              img = cpu_ref::render(scene, w, h);
            } else {
              std::string log;
              auto context = gl::createContext(gl::parseBackend(a.backend), &log);
              std::cerr << log;
              gl::Renderer renderer(*context);
              img = renderer.render(scene, w, h);
            }
            if (isEightBit(a.out)) {
              const float s = float(std::exp2(a.exposure));
              for (float& v : img.rgb) v *= s;
            }
            io::saveImage(a.out, img);
          }};
}

} // namespace prtlight::cli
