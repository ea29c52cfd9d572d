#!/usr/bin/env bash
# Builds and looks at both viewers, installing what a fresh machine lacks first:
#   (a) the native `mdlview` under Xvfb, a screenshot of the screen it fills, twice: running the
#       preset itself, and opening the MCAP recording `mdlsim run --record` writes of it;
#   (b) the WASM page built by trunk, served on 127.0.0.1 and opened in headless Chromium.
# Each screenshot must show the maps, not a blank or half-drawn window (see check_picture). Exits
# non-zero on any failure and stops every background process it started.
#
#   scripts/test-viewer.sh [OUT_DIR]      screenshots and logs go to OUT_DIR (default: a temporary
#                                         folder)
#   UPDATE_SCREENSHOTS=1                  also copy them to docs/viewer-native.png, docs/viewer-wasm.png
#   VIEWER_PRESET=name                    the preset both viewers open (default exp2-2robots-full)
#   CARGO_TARGET_DIR                      where cargo builds (default: target/ in the clone)
#
# Versions (docs/viewer.md): trunk 0.21.14 (--locked; newer needs a newer rustc) and
# wasm-bindgen-cli matching the wasm-bindgen crate in Cargo.lock (not --locked: a locked
# dependency of it was yanked). Both are installed once per machine, built in CARGO_TARGET_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
out=${1:-$(mktemp -d)}
mkdir -p "$out"
out=$(cd "$out" && pwd)
preset=${VIEWER_PRESET:-exp2-2robots-full}
target=${CARGO_TARGET_DIR:-$root/target}
export CARGO_TARGET_DIR=$target
export PATH="$HOME/.cargo/bin:$PATH"
# The screen both viewers fill: the size of the screenshots in docs/.
width=1280
height=800

started=$SECONDS
lap=$SECONDS
step() { printf '\n== %s\n' "$*"; }
took() {
  echo "-- $1: $((SECONDS - lap)) s"
  lap=$SECONDS
}

pids=()
scratch=()
cleanup() {
  for pid in "${pids[@]}"; do
    kill "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  for d in "${scratch[@]}"; do
    rm -rf "$d"
  done
}
trap cleanup EXIT

step "set-up: Debian packages, the wasm32 target, trunk and wasm-bindgen-cli (each skipped when present)"
packages=(xvfb xauth libgl1-mesa-dri libegl1 libgl1 libegl-mesa0 mesa-vulkan-drivers libvulkan1
  imagemagick chromium fonts-dejavu-core libxkbcommon-x11-0 libxcursor1 libxrandr2 libxi6
  libx11-xcb1)
missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >"$out/apt.log" 2>&1 || { cat "$out/apt.log" >&2; exit 1; }
  took "Debian packages"
fi
rustup target list --installed | grep -qx wasm32-unknown-unknown ||
  rustup target add wasm32-unknown-unknown
if ! trunk --version 2>/dev/null | grep -q '0\.21\.14'; then
  cargo install trunk --version 0.21.14 --locked
  took "cargo install trunk"
fi
bindgen=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if [ -z "$bindgen" ]; then
  echo "FAIL: no wasm-bindgen in Cargo.lock" >&2
  exit 1
fi
if ! wasm-bindgen --version 2>/dev/null | grep -q " $bindgen\$"; then
  cargo install wasm-bindgen-cli --version "$bindgen"
  took "cargo install wasm-bindgen-cli $bindgen"
fi

# Fails unless the screenshot `png` shows the viewer's maps: the side panel's text and controls
# give many distinct colours, no single colour may cover most of the picture (a blank or black
# window does), and the map panels' own colours must each cover a fair area: the local map's
# unknown grey (150,150,150) and free white, and the coverage map's agreeing black and
# disagreeing light green (144,238,144) (src/pictures.rs).
check_picture() {
  local png=$1 what=$2 colours share grey green white total
  colours=$(convert "$png" -format '%k' info:)
  local hist
  hist=$(convert "$png" -format %c histogram:info:-)
  share=$(awk '{ n = $1 + 0; total += n; if (n > top) top = n } END { printf "%.3f", top / total }' <<<"$hist")
  total=$(awk '{ total += $1 + 0 } END { print total }' <<<"$hist")
  count() { grep -F "($1)" <<<"$hist" | awk '{ n += $1 + 0 } END { print n + 0 }'; }
  grey=$(count "150,150,150")
  green=$(count "144,238,144")
  white=$(count "255,255,255")
  echo "$what: $colours distinct colours, the commonest covers $share; of $total pixels" \
    "$grey unknown grey, $white free white, $green disagreeing green"
  # A blank window is one colour over nearly all of it; the viewer with its square maps leaves
  # the panel's background over up to about three quarters of a 1280 x 800 window (three maps in
  # a row beside the statements column), so 0.85 tells the two apart.
  if [ "$colours" -lt 24 ] || awk -v s="$share" 'BEGIN { exit !(s > 0.85) }'; then
    echo "FAIL: $what looks blank ($png)" >&2
    return 1
  fi
  # Each map colour over at least 0.2 % of the picture (about 2,000 pixels at 1280 x 800).
  local least=$((total / 500)) c
  for c in "$grey" "$white" "$green"; do
    if [ "$c" -lt "$least" ]; then
      echo "FAIL: $what does not show the maps (fewer than $least pixels of a map colour) ($png)" >&2
      return 1
    fi
  done
}

step "(a) native viewer under Xvfb"
# `cargo test` builds target/debug/mdlview for the viewer's integration tests; asking for the
# workspace's test build makes it with the very features `make unit` used, so after `make unit` this
# is a no-op (`cargo build -p mdl-viewer` would unify features differently and rebuild, ~1.5 min,
# and a release build would rebuild every dependency).
cargo test --workspace --no-run --quiet
took "cargo test --workspace --no-run (builds mdlview)"
runtime=$(mktemp -d)
scratch+=("$runtime")
chmod 700 "$runtime"
display=""
for n in $(seq 90 99); do
  if [ ! -e "/tmp/.X$n-lock" ] && [ ! -e "/tmp/.X11-unix/X$n" ]; then
    display=":$n"
    break
  fi
done
if [ -z "$display" ]; then
  echo "FAIL: no free X display in :90-:99" >&2
  exit 1
fi
Xvfb "$display" -screen 0 "${width}x${height}x24" +extension GLX +render -noreset \
  >"$out/xvfb.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do
  [ -e "/tmp/.X11-unix/X${display#:}" ] && break
  sleep 0.2
done
# Starts `mdlview ARG`, waits until the window shows its maps (or gives up after 2 min), saves the
# screen as SHOT and closes the viewer again.
native_shot() {
  local arg=$1 shot=$2 what=$3 log="$out/mdlview-$(basename "$2" .png).log" viewer ok=0
  DISPLAY=$display XDG_RUNTIME_DIR=$runtime "$target/debug/mdlview" "$arg" >"$log" 2>&1 &
  viewer=$!
  pids+=($viewer)
  for _ in $(seq 1 60); do
    sleep 2
    if ! kill -0 "$viewer" 2>/dev/null; then
      echo "FAIL: mdlview $arg exited early; its log:" >&2
      cat "$log" >&2
      exit 1
    fi
    DISPLAY=$display import -window root "$shot"
    if check_picture "$shot" "$what" >/dev/null 2>&1; then
      ok=1
      break
    fi
  done
  [ "$ok" -eq 1 ] || { check_picture "$shot" "$what"; cat "$log" >&2; exit 1; }
  # Maps are up; let the last repaints and scores settle, then take the picture that counts.
  sleep 3
  DISPLAY=$display import -window root "$shot"
  check_picture "$shot" "$what" || { cat "$log" >&2; exit 1; }
  kill "$viewer" 2>/dev/null || true
  wait "$viewer" 2>/dev/null || true
}
# The mission runs in the app.
shot="$out/viewer-native.png"
native_shot "$preset" "$shot" "native screenshot"
took "native viewer run and screenshot"
# The same mission recorded by the CLI (target/debug/mdlsim, built for its own tests) and opened
# from the file: the viewer's reader of real recordings, end to end.
recording="$out/$preset.mcap"
"$target/debug/mdlsim" run "$preset" --record "$recording" >"$out/mdlsim-run.log" 2>&1 ||
  { cat "$out/mdlsim-run.log" >&2; exit 1; }
native_shot "$recording" "$out/viewer-native-recording.png" "native screenshot of the recording"
# Below the title and control rows (which name the source), the recording must show exactly what
# the run in the app showed: the same maps, paths, statements, Cov and position errors.
convert "$shot" -crop 1280x705+0+95 +repage "$out/run-body.png"
convert "$out/viewer-native-recording.png" -crop 1280x705+0+95 +repage "$out/recording-body.png"
differ=$(compare -metric AE "$out/run-body.png" "$out/recording-body.png" "$out/run-vs-recording.png" 2>&1 || true)
echo "the recording against the run in the app: $differ pixels differ"
if [ "$differ" != 0 ]; then
  echo "FAIL: the recording does not show what the run showed (differences in $out/run-vs-recording.png)" >&2
  exit 1
fi
took "mdlsim run --record, the recording opened in the native viewer"

step "(b) WASM page: trunk build, served on 127.0.0.1, headless Chromium"
# --offline: trunk uses the wasm-bindgen on PATH and downloads nothing (index.html turns wasm-opt
# off). The release profile: the mission runs in the page, on the browser's one thread.
dist="$target/viewer-dist"
# -D warnings: the page's build is also the lint of the viewer's wasm32-only code (a separate
# wasm32 clippy would build every dependency once more, ~4 min on a fresh machine). Registry
# crates are built with --cap-lints allow, so only this workspace's warnings count.
(cd crates/viewer && RUSTFLAGS="-D warnings" trunk build --release --offline --dist "$dist") >"$out/trunk.log" 2>&1 ||
  { cat "$out/trunk.log" >&2; exit 1; }
took "trunk build --release"
port=""
for p in $(seq 18080 18099); do
  if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
    port=$p
    break
  fi
done
if [ -z "$port" ]; then
  echo "FAIL: no free port in 18080-18099" >&2
  exit 1
fi
python3 -m http.server "$port" --bind 127.0.0.1 --directory "$dist" >"$out/http.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do
  (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && break
  sleep 0.2
done
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "FAIL: no chromium on PATH" >&2
  exit 1
fi
profile=$(mktemp -d)
scratch+=("$profile")
web="$out/viewer-wasm.png"
timeout 300 "$browser" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader \
  --disable-quic --no-first-run --disable-background-networking --disable-component-update \
  --disable-sync --user-data-dir="$profile" --window-size="$width,$height" \
  --virtual-time-budget=30000 --screenshot="$web" "http://127.0.0.1:$port/index.html#$preset" \
  >"$out/chromium.log" 2>&1 || { cat "$out/chromium.log" >&2; exit 1; }
check_picture "$web" "web screenshot"
took "headless Chromium and screenshot"

if [ "${UPDATE_SCREENSHOTS:-0}" = 1 ]; then
  cp "$shot" "$root/docs/viewer-native.png"
  cp "$web" "$root/docs/viewer-wasm.png"
  echo "copied the screenshots to docs/"
fi
echo
echo "viewer checks: 3 passed, 0 failed in $((SECONDS - started)) s (screenshots in $out)"
