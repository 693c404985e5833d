#!/usr/bin/env bash
# Mutation test of the lighting path (run by hand, not in CI: about a minute a mutation on 2 cores).
# Each mutation below is a small change a real bug could make (a factor of 0.95 on A_2, a flipped
# sign, a radius 5 % off, ...). For each: apply it to the source, rebuild the test binaries
# incrementally in build-mutation/, run the suite (less the install, demo, viewer and CLI tests),
# and record whether some test failed ("killed") or all passed ("SURVIVED"). The source is restored
# after every mutation, and on exit. Writes the table to stdout and <build>/mutations.md.
#   bash scripts/mutation-test.sh            # all mutations
#   bash scripts/mutation-test.sh 3 8        # only mutations 3 and 8
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
build=${MUTATION_BUILD:-build-mutation} # MUTATION_BUILD=build reuses the main build folder
[ -f $build/CMakeCache.txt ] || cmake -S . -B $build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DPRTLIGHT_BUILD_BENCH=OFF >/dev/null

# file | text to find (exactly once) | replacement | what a bug like this would be
mutations=(
  "lighting/src/irradiance.cpp|    const double a = clampedCosineFactor(l);|    const double a = clampedCosineFactor(l) * (l == 2 ? 0.95 : 1.0);|A_2 x 0.95 in convolveIrradiance"
  "lighting/src/irradiance.cpp|    const double a = clampedCosineFactor(l);|    const double a = clampedCosineFactor(l) * (l == 1 ? 0.97 : 1.0);|band 1 x 0.97 in convolveIrradiance"
  "gpu/src/shading_blocks.cpp|b.lights.add(l.position, l.radius, l.radiance);|b.lights.add(l.position, l.radius, 0.98f * l.radiance);|light radiance x 0.98 in the block"
  "gpu/src/shading_blocks.cpp|b.lights.add(l.position, l.radius, l.radiance);|b.lights.add(l.position, 1.05f * l.radius, l.radiance);|light radius x 1.05 in the block"
  "gpu/src/shading_blocks.cpp|toConvention(scene.environment, ShConvention::CondonShortley)|toConvention(scene.environment, ShConvention::NoCondonShortley)|environment converted to the wrong sign convention"
  "gpu/src/shading_blocks.cpp|out.gradX[i] = vec4(a * s.gradient[3 * i + 0]);|out.gradX[i] = vec4(s.gradient[3 * i + 0]);|probe x-gradient without A_l"
  "gpu/src/shading_blocks.cpp|for (int i = 0; i < n; ++i) b.environment.set(i|for (int i = 0; i < n - 1; ++i) b.environment.set(i|last environment coefficient dropped"
  "sh/internal/sh_bands.hpp|o(1, S(-0.4886025119029199) * y);|o(1, S(0.4886025119029199) * y);|sign of y_1^-1 flipped (CPU and generated GLSL)"
  "sh/internal/sh_bands.hpp|S(0.9461746957575601) * z2 - S(0.31539156525252005)|S(0.9461746957575601) * z2 - S(0.30539156525252005)|a band-2 constant mistyped"
  "gpu/generator/generate_glsl.cpp|literal(double(float(prtlight::clampedCosineFactor(l))))|literal(double(float(prtlight::clampedCosineFactor(l) * (l == 1 ? 1.02 : 1.0))))|GLSL A_1 x 1.02 (generated table only)"
  "gpu/src/shading.cpp|cosTau = std::sqrt(d2 - r * r) * invD;|cosTau = std::sqrt(d2 - 0.9f * r * r) * invD;|CPU twin: spherical light tau off"
  "gpu/shaders/spherical_light.glsl|cosTau = sqrt(d2 - r * r) * invD;|cosTau = sqrt(d2 - 0.9 * r * r) * invD;|GLSL: spherical light tau off"
  "gpu/shaders/irradiance.glsl|for (int i = 0; i < PRT_SH_COEFFS; ++i) e +=|for (int i = 0; i < PRT_SH_COEFFS - 1; ++i) e +=|GLSL: environment sum stops one short"
  "gpu/shaders/mesh_frag.glsl|vec3 c = albedo * (1.0 / PRT_PI) * e|vec3 c = albedo * (0.99 / PRT_PI) * e|GLSL: albedo/pi x 0.99"
  "gpu/src/shading.cpp|1.0f / (glm::dot(d, d) + kProbeWeightEpsilon)|1.0f / (glm::dot(d, d) + 0.1f)|CPU twin: probe blend epsilon"
  "lighting/src/lights.cpp|return std::asin(radius / dist);|return std::asin(0.98 * radius / dist);|sphereLight (double): sin tau = 0.98 r/d"
  "lighting/src/lights.cpp|out += zonalToRgb(order, z.data(), -u, ground);|out += zonalToRgb(order, z.data(), -u, 0.9 * ground);|hemisphere light: ground x 0.9"
  "lighting/src/lights.cpp|discZonalFromCos(order, std::cos(halfAngle), z.data());|discZonalFromCos(order, std::cos(1.03 * halfAngle), z.data());|disc light: half-angle x 1.03"
  "lighting/src/envmap.cpp|const float weight = float(latLongPixelSolidAngle(width, height, row));|const float weight = 0.98f * float(latLongPixelSolidAngle(width, height, row));|lat-long projection: solid angle x 0.98"
  "gpu/src/volume_texture.cpp|c -= grad * pos[axis];|c -= 0.99 * grad * pos[axis];|volume texture packing: c off by 1 % of the gradient term"
  "volume/src/volume.cpp|if (!v.valid[idx[c]]) w[c] = 0.0;|(void)idx;|volume lookup: invalid probes keep their weight"
  "bake/src/bake.cpp|    L[c] += albedo * e[c] / kPi;|    L[c] += 0.95 * albedo * e[c] / kPi;|bake: bounced radiance x 0.95"
  "sh/src/rotation.cpp|const double c1 = std::cos(angle), s1 = std::sin(angle);|const double c1 = std::cos(angle), s1 = -std::sin(angle);|rotation about z in the wrong direction"
  "lighting/src/lights.cpp|  const float u = sinSquaredHalf(tau); // 1 - cos tau|  const float u = sinSquaredHalf(1.03f * tau); // 1 - cos tau|discLightFast portable (float): half-angle x 1.03"
  "lighting/src/lights.cpp|  const float u = sinSquaredHalf(tau);|  const float u = sinSquaredHalf(1.03f * tau);|discLightFast AVX-512 order 3: half-angle x 1.03"
  "lighting/src/lights.cpp|    cosTau = std::sqrt(d2 - r2) * invD;|    cosTau = std::sqrt(d2 - 0.9f * r2) * invD;|sphereLightFast portable (float): tau off"
  "lighting/src/lights.cpp|  const float u = ratio / (2.0f * (1.0f + std::sqrt(1.0f - ratio)));|  const float u = ratio / (2.0f * (1.0f + std::sqrt(1.0f - 0.9f * ratio)));|sphereLightFast AVX-512 order 3: tau off"
  "sh/src/rotation_avx512.cpp|t.sineFlip[r][lane] = m > 0 ?|t.sineFlip[r][lane] = m < 0 ?|AVX-512 rotation: z-turn sines of the wrong sign"
  "lighting/src/envmap.cpp|sums[3 * shIndex(l, -m) + ch] -= bl * horizontalSum(fs[m][ch]);|sums[3 * shIndex(l, -m) + ch] += bl * horizontalSum(fs[m][ch]);|fused lat-long kernel (AVX-512): sine sums of the wrong sign"
  "lighting/src/envmap.cpp|sums[3 * shIndex(l, -m) + ch] -= bl * fs[3 * m + ch];|sums[3 * shIndex(l, -m) + ch] += bl * fs[3 * m + ch];|fused lat-long kernel (portable): sine sums of the wrong sign"
  "volume/src/volume.cpp|    const float h = float(kGradientBlendWeight) * wc;|    const float h = 0.9f * float(kGradientBlendWeight) * wc;|volume lookup fast path: gradient step x 0.9"
  "bake/src/bake.cpp|  blocked *= -cs.solidAngle / n;|  blocked *= -0.9 * cs.solidAngle / n;|bake: a partly hidden light's blocked part x 0.9"
  "gpu/src/shading.cpp|oneMinusCos = sinSq / (1.0f + cosTau);|oneMinusCos = 1.0f - cosTau;|CPU twin: spherical light band 0 from 1 - cos tau (small caps cancel)"
  "gpu/shaders/spherical_light.glsl|oneMinusCos = sinSq / (1.0 + cosTau);|oneMinusCos = 1.0 - cosTau;|GLSL: spherical light band 0 from 1 - cos tau (small caps cancel)"
  "lighting/src/irradiance.cpp|    cutoff = in.order;|    cutoff = 1.1 * in.order;|default window cutoff 10 % wide (applyWindow without a cutoff)"
  "io/src/scene_io.cpp|          lightScale * p.intensity / kLumensPerWatt / (3.141592653589793 * radius * radius);|          1.02 * lightScale * p.intensity / kLumensPerWatt / (3.141592653589793 * radius * radius);|glTF point light 2 % too bright"
  "io/src/scene_io.cpp|(metalTextured ? 1.0 : 1.0 - metallic)|(1.0)|glTF albedo ignores metallicFactor"
  "io/src/texture_io.cpp|metalness[i] = metal.rgba[i * 4 + 2];|metalness[i] = metal.rgba[i * 4 + 1];|glTF metalness read from the green (roughness) channel"
  "io/src/texture_io.cpp|image.rgba[i * 4 + 3] *= std::clamp(value[i], 0.0f, 1.0f);|image.rgba[i * 4 + 3] *= 1.0f;|OBJ map_d ignored"
  "io/src/scene_io.cpp|      mat.alpha = mtl.dissolve;|      mat.alpha = 1.0f;|OBJ d ignored"
  "io/src/scene_io.cpp|if (mat.emissionTexture && mat.emission == glm::vec3(0.0f)) mat.emission = glm::vec3(1.0f);|(void)0;|OBJ map_Ke without Ke emits nothing"
  "cpu_ref/src/renderer.cpp|if (t.radiancePerAlbedo) g.radiance[k] *=|if (false) g.radiance[k] *=|cpu_ref: per-albedo vertex radiance not multiplied by the albedo"
  "gpu/shaders/mesh_frag.glsl|(uRadiancePerAlbedo ? albedo : vec3(1.0)) * vRadiance|(uRadiancePerAlbedo ? uAlbedo : vec3(1.0)) * vRadiance|GLSL: per-albedo vertex radiance without the texture"
  "bake/src/bake.cpp|    if (content == VolumeContent::SkyAndIndirect) addSky(skyWithoutDirectTerms, d, y, L);|    if (content == VolumeContent::SkyAndIndirect) addSky(sky, d, y, L);|sky-indirect volume keeps the sun's direct light"
  "io/src/threejs_grid.cpp|  out.boxMin = g.boundsMin - 0.5 * cell;|  out.boxMin = g.boundsMin - 0.45 * cell;|three.js grid box: not half a cell beyond the probes"
  "io/src/threejs_grid.cpp|      const int k = std::clamp(slice - kThreeJsGridPadding, 0, nz - 1); // padding copies the edge|      const int k = std::clamp(slice, 0, nz - 1); // padding copies the edge|three.js atlas: slices shifted by the padding"
  "io/src/threejs_grid.cpp|toConvention(v.probe(p), ShConvention::NoCondonShortley)|toConvention(v.probe(p), ShConvention::CondonShortley)|three.js grid in prtlight's sign convention"
  "scene/src/scene.cpp|  return worst <= 1e-9 * largest ? detail : env;|  return env;|bake sees the sky at the shading order only"
  "tools/commands/export.cpp|c = rotate(c, glm::dmat3(0, 0, 1, 0, 1, 0, -1, 0, 0));|c = rotate(c, glm::dmat3(0, 0, -1, 0, 1, 0, 1, 0, 0));|cmgen placement turned the wrong way"
)

selected=("$@")

# Every entry must apply (its text found exactly once) before anything is built: an entry whose
# line has moved would otherwise report nothing and look like a pass.
stale=0
for k in "${!mutations[@]}"; do
  IFS='|' read -r file find replace what <<< "${mutations[$k]}"
  if ! python3 - "$file" "$find" <<'PY'
import sys
path, find = sys.argv[1:3]
sys.exit(0 if open(path).read().count(find) == 1 else 1)
PY
  then
    echo "mutation $((k + 1)) ($what): its text is not found exactly once in $file" >&2
    stale=$((stale + 1))
  fi
done
if [ "$stale" -gt 0 ]; then
  echo "$stale mutation entries do not apply; update them to the current source" >&2
  exit 1
fi
backup=$build/mutation-backup
mkdir -p "$backup"
current=""
restore() { if [ -n "$current" ]; then cp "$backup/file" "$current"; current=""; fi; }
trap restore EXIT

report=$build/mutations.md
{
  echo "| # | mutation | file | result | first failing test |"
  echo "|---|---|---|---|---|"
} > "$report"
killed=0
total=0
for k in "${!mutations[@]}"; do
  n=$((k + 1))
  if [ ${#selected[@]} -gt 0 ] && [[ ! " ${selected[*]} " =~ " $n " ]]; then continue; fi
  IFS='|' read -r file find replace what <<< "${mutations[$k]}"
  cp "$file" "$backup/file"
  current=$file
  if ! python3 - "$file" "$find" "$replace" <<'PY'
import sys
path, find, replace = sys.argv[1:4]
text = open(path).read()
if text.count(find) != 1:
    sys.exit(f"mutation text found {text.count(find)} times in {path}")
open(path, "w").write(text.replace(find, replace))
PY
  then
    echo "| $n | $what | \`$file\` | NOT APPLIED (text not found once) | |" >> "$report"
    restore
    continue
  fi
  total=$((total + 1))
  result="SURVIVED"
  first=""
  if ! cmake --build $build --parallel "$(nproc)" --target prtlight_test_binaries >$build/mutation-build.log 2>&1; then
    result="killed (build)"
  else
    log=$build/mutation-$n.log
    if ! ctest --test-dir $build --parallel "$(nproc)" --timeout 600 \
        -E 'install_consumer|demo_main_job|viewer_under_xvfb|^Cli\.' >"$log" 2>&1; then
      result="killed"
      first=$(grep -m1 -E '^\s+[0-9]+ - .*\((Failed|SEGFAULT|Subprocess aborted|Timeout)\)' "$log" |
        sed -E 's/^\s+[0-9]+ - ([^ ]+).*/\1/')
    fi
  fi
  [ "$result" != "SURVIVED" ] && killed=$((killed + 1))
  echo "| $n | $what | \`$file\` | $result | \`$first\` |" >> "$report"
  echo "mutation $n ($what): $result $first" >&2
  restore
done
cmake --build $build --parallel "$(nproc)" --target prtlight_test_binaries >/dev/null 2>&1 || true
echo >> "$report"
echo "Killed $killed of $total mutations." >> "$report"
cat "$report"
