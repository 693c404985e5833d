// `prtlight irradiance-map`: lat-long irradiance map of an environment map.
#include "commands.hpp"

#include <prtlight/core/error.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/sh/sh.hpp>

#include <cctype>
#include <cmath>
#include <numbers>

#include "cli_images.hpp"

namespace prtlight::cli {

namespace {

struct Options {
  int order = 3;
  std::string window = "none";
  std::string size;
  std::string out;
  std::string input;
  double cutoff = 0.0;
  double exposure = 0.0;
  bool skipNonFinite = false;
};

} // namespace

Subcommand addIrradianceMap(CLI::App& app) {
  auto stored = std::make_shared<Options>();
  Options& o = *stored;
  auto* irrMap = app.add_subcommand("irradiance-map", describe("irradiance-map"));
  irrMap->add_option("envmap", o.input, "environment map, as for project")->required();
  addOrder(irrMap, o.order);
  irrMap->add_option("--size", o.size, "output size WxH")->required();
  irrMap->add_option("--window", o.window, "none|hanning|lanczos|auto")->default_str("none");
  irrMap->add_option("--cutoff", o.cutoff, "window cutoff w (default: the order)");
  irrMap->add_option("--exposure", o.exposure,
                     "8-bit outputs only: show E/pi scaled by 2^exposure");
  irrMap->add_flag("--skip-nonfinite", o.skipNonFinite,
                   "count NaN/Inf texels as zero instead of failing");
  addOut(irrMap, o.out, true);
  return {irrMap, [stored] {
            Options& a = *stored;
            checkOrder(a.order);
            int w, h;
            parseSize(a.size, w, h);
            const WindowKind wk = parseWindowKind(a.window.c_str());
            if (!(std::abs(a.exposure) <= 64))
              throw Error("--exposure must be within -64..64 stops");
            io::checkImageOutputPath(a.out, "-o");
            io::refuseOutputThatIsInput(a.out, {a.input}, "-o");
            Progress progress("reading " + a.input);
            const io::EnvMap env = io::loadEnvMap(a.input);
            progress.stage("projecting");
            const ShRgb coeffs =
                applyWindow(projectEnv(env, a.order, a.skipNonFinite), wk, a.cutoff);
            progress.stage("evaluating " + a.size);
            Image img = irradianceMap(coeffs, w, h);
            progress.stage("writing " + a.out);
            std::string ext = a.out.substr(a.out.find_last_of('.') == std::string::npos
                                               ? a.out.size()
                                               : a.out.find_last_of('.'));
            for (auto& ch : ext) ch = char(std::tolower((unsigned char)ch));
            if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
              const float s = float(std::exp2(a.exposure) / std::numbers::pi);
              for (float& v : img.rgb) v *= s;
            }
            saveResultImage(a.out, img);
          }};
}

} // namespace prtlight::cli
