#!/usr/bin/env bash
# The sample viewer as a user runs it: under xvfb-run for a few frames with a screenshot, which must
# not be blank and must match `prtlight render` of the same scene and view; and without a display,
# one clear error line and exit 1.
# Usage: viewer_xvfb.sh VIEWER CLI SCENE
set -euo pipefail
viewer=$1 cli=$2 scene=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

set +e
env -u DISPLAY -u WAYLAND_DISPLAY "$viewer" "$scene" >"$dir/out" 2>"$dir/err"
code=$?
set -e
[ "$code" -eq 1 ] || { echo "no-display run exited $code, expected 1"; exit 1; }
grep -q "no display" "$dir/err" || { echo "no-display message missing:"; cat "$dir/err"; exit 1; }

xvfb-run -a -s "-screen 0 1024x768x24" "$viewer" "$scene" --frames 5 --size 320x240 --hide-ui --no-light-spheres \
  --screenshot "$dir/window.png"
"$cli" render "$scene" --size 320x240 -o "$dir/offscreen.png" # the scene's exposure, as the viewer's default

# Not blank: a mean over 5 % of full scale.
mean=$(oiiotool "$dir/window.png" --printstats | awk '/Stats Avg/ {print ($3 + $4 + $5) / 3}')
awk -v m="$mean" 'BEGIN { exit !(m > 0.05 * 255) }' || { echo "screenshot is blank (mean $mean of 255)"; exit 1; }
# Agreement: no more than 0.5 % of pixels differ by over 3/255, none by over 8/255.
oiiotool "$dir/window.png" "$dir/offscreen.png" --fail 0.0118 --failpercent 0.5 --hardfail 0.0314 --diff \
  || { echo "window and offscreen render differ"; exit 1; }
# Spherical lights are drawn as spheres unless --no-light-spheres: the window must change.
xvfb-run -a -s "-screen 0 1024x768x24" "$viewer" "$scene" --frames 2 --size 320x240 --hide-ui \
  --screenshot "$dir/window_lights.png"
if oiiotool "$dir/window.png" "$dir/window_lights.png" --fail 0.0118 --failpercent 0.1 --diff >/dev/null 2>&1; then
  echo "the spherical lights were not drawn as spheres"; exit 1
fi
# --offscreen honours --frames (N frames, their mean time printed) and --probe-view (the overlay
# painted in: the image must differ from the plain one).
"$viewer" "$scene" --offscreen --frames 3 --size 320x240 --screenshot "$dir/off_plain.png" >"$dir/frames"
grep -q "3 offscreen frame(s)" "$dir/frames" || { echo "--offscreen ignored --frames:"; cat "$dir/frames"; exit 1; }
"$viewer" "$scene" --offscreen --probe-view --size 320x240 --screenshot "$dir/off_probes.png" >/dev/null
if oiiotool "$dir/off_plain.png" "$dir/off_probes.png" --fail 0.0118 --failpercent 0.5 --diff >/dev/null 2>&1; then
  echo "--offscreen ignored --probe-view (the images agree)"; exit 1
fi
# --surface-transfer (at face 8, a quarter of the default's rays): the bunny lit by its relit
# per-vertex transfer; the window draws what the
# offscreen path draws, and the self-shadowing shows against the unshadowed sky per pixel.
"$viewer" "$scene" --offscreen --surface-transfer --surface-face 8 --no-light-spheres --size 320x240 \
  --screenshot "$dir/off_surfaces.png" >/dev/null
xvfb-run -a -s "-screen 0 1024x768x24" "$viewer" "$scene" --surface-transfer --surface-face 8 --frames 3 --size 320x240 \
  --hide-ui --no-light-spheres --screenshot "$dir/window_surfaces.png"
oiiotool "$dir/window_surfaces.png" "$dir/off_surfaces.png" --fail 0.0118 --failpercent 0.5 --hardfail 0.0314 --diff \
  || { echo "window and offscreen differ with --surface-transfer"; exit 1; }
if oiiotool "$dir/window_surfaces.png" "$dir/window.png" --fail 0.0118 --failpercent 0.5 --diff >/dev/null 2>&1; then
  echo "--surface-transfer changed nothing (no self-shadowing seen)"; exit 1
fi
# --sun-as-light: sunset's sun split off and lit as a light far away. Unshadowed, the frame is the
# map's own within the gate (the split keeps the light; a sun in the wrong direction fails it).
# With --surface-transfer its shadow ray gives a sharp shadow where the sun was a soft SH lobe:
# the frames differ, and their red means (sunset's sun is red: radiance 2694, 414, 0) agree to
# 1.5 % (measured 0.2 %; dropping the sun's surface term takes 3.7 % away).
"$viewer" "$scene" --offscreen --map sunset --no-light-spheres --size 320x240 --screenshot "$dir/sunset.png" >/dev/null
"$viewer" "$scene" --offscreen --map sunset --sun-as-light --no-light-spheres --size 320x240 \
  --screenshot "$dir/sunset_sun.png" >/dev/null
oiiotool "$dir/sunset.png" "$dir/sunset_sun.png" --fail 0.0118 --failpercent 0.5 --hardfail 0.0314 --diff \
  || { echo "--sun-as-light changed the unshadowed frame"; exit 1; }
"$viewer" "$scene" --offscreen --map sunset --surface-transfer --surface-face 8 --no-light-spheres --size 320x240 \
  --screenshot "$dir/sunset_surfaces.png" >/dev/null
"$viewer" "$scene" --offscreen --map sunset --sun-as-light --surface-transfer --surface-face 8 --no-light-spheres \
  --size 320x240 --screenshot "$dir/sunset_sun_surfaces.png" >/dev/null
if oiiotool "$dir/sunset_surfaces.png" "$dir/sunset_sun_surfaces.png" --fail 0.0118 --failpercent 0.5 --diff >/dev/null 2>&1; then
  echo "--sun-as-light --surface-transfer shows no sun shadow"; exit 1
fi
redMean() { oiiotool "$1" --printstats | awk '/Stats Avg/ {print $3}'; }
soft=$(redMean "$dir/sunset_surfaces.png") sharp=$(redMean "$dir/sunset_sun_surfaces.png")
awk -v a="$soft" -v b="$sharp" 'BEGIN { exit !(b > 0.985 * a && b < 1.015 * a) }' \
  || { echo "the sun's surface light lost or gained energy (red mean $sharp against $soft)"; exit 1; }
echo "viewer screenshot: mean $mean/255, matches the offscreen render; lights drawn as spheres; --offscreen honours --frames and --probe-view; --surface-transfer draws the same in the window and offscreen; --sun-as-light keeps the light and casts its shadow"
