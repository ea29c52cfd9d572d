#!/usr/bin/env bash
# Builds and looks at both viewers, installing what a fresh machine lacks first:
#   (a) the native `mdlview` under Xvfb, a screenshot of the screen it fills, twice: running the
#       preset itself, and opening the MCAP recording `mdlsim run --record` writes of it;
#   (b) the WASM page built by trunk, served on 127.0.0.1 and opened in headless Chromium;
#   (c) one truth in the browser: the page runs each scenario of crates/viewer/tests/data (and
#       opens its recording) with `?figures`, and every figure it shows must be the one
#       `mdlsim run --json` prints for the same scenario and seed; a misspelt preset and a failed
#       fetch must show their errors; while the stress scenario runs in the page's mission worker
#       no task may hold the page's thread for a second; and Cancel stops it.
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
# The page's files, and a POST to /report/NAME (the page's `?figures=report/NAME`) saved as
# $reports/NAME.
reports=$(mktemp -d)
scratch+=("$reports")
cat >"$reports/serve.py" <<'PY'
import functools, http.server, os, sys
port, root, reports = int(sys.argv[1]), sys.argv[2], sys.argv[3]
class Handler(http.server.SimpleHTTPRequestHandler):
    def do_POST(self):
        name = os.path.basename(self.path.split("?")[0])
        body = self.rfile.read(int(self.headers.get("Content-Length", 0)))
        if not self.path.startswith("/report/") or not name:
            self.send_response(404); self.end_headers(); return
        with open(os.path.join(reports, name + ".part"), "wb") as f:
            f.write(body)
        os.replace(os.path.join(reports, name + ".part"), os.path.join(reports, name))
        self.send_response(204); self.end_headers()
http.server.ThreadingHTTPServer(("127.0.0.1", port),
    functools.partial(Handler, directory=root)).serve_forever()
PY
python3 "$reports/serve.py" "$port" "$dist" "$reports" >"$out/http.log" 2>&1 &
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
# Virtual time does not wait for the mission worker, which runs in real time beside the page's
# virtual clock: the screenshot could catch the page still waiting (it did, once in three runs).
# So here the page runs the mission on its own thread (`worker=0`), as it did before the worker;
# (c) below runs missions in the worker, in real time, until the page reports.
timeout 300 "$browser" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader \
  --disable-quic --no-first-run --disable-background-networking --disable-component-update \
  --disable-sync --user-data-dir="$profile" --window-size="$width,$height" \
  --virtual-time-budget=30000 --screenshot="$web" "http://127.0.0.1:$port/index.html?worker=0#$preset" \
  >"$out/chromium.log" 2>&1 || { cat "$out/chromium.log" >&2; exit 1; }
check_picture "$web" "web screenshot"
took "headless Chromium and screenshot"

step "(c) one truth in the browser: the page's figures against mdlsim run --json"
# The page with QUERY, in headless Chromium in real time (no virtual time: the long-task numbers
# must be real), until it posts its report NAME (or LIMIT seconds pass); the report is
# $reports/NAME.
page_report() {
  local query=$1 name=$2 limit=${3:-120} chrome
  local profile
  profile=$(mktemp -d)
  scratch+=("$profile")
  "$browser" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader --disable-quic \
    --no-first-run --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$profile" --window-size="$width,$height" --enable-logging=stderr --v=0 \
    "http://127.0.0.1:$port/index.html?$query" >"$out/chromium-$name.log" 2>&1 &
  chrome=$!
  pids+=($chrome)
  for _ in $(seq 1 $((limit * 4))); do
    [ -s "$reports/$name" ] && break
    sleep 0.25
  done
  kill "$chrome" 2>/dev/null || true
  wait "$chrome" 2>/dev/null || true
  if [ ! -s "$reports/$name" ]; then
    echo "FAIL: the page ?$query reported nothing in $limit s; its console:" >&2
    grep -F 'CONSOLE' "$out/chromium-$name.log" | tail -20 >&2
    exit 1
  fi
}
# Compares the page's report (its figures, each with the JSON pointer of the same figure in
# `mdlsim run --json`) with the CLI's JSON: prints one line per difference and a summary; exits
# non-zero on any difference, a page error or no figures.
cat >"$reports/compare.py" <<'PY'
import json, sys
report, cli, what = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
def at(value, pointer):
    for part in pointer.split("/")[1:]:
        part = part.replace("~1", "/").replace("~0", "~")
        if isinstance(value, list) and part.isdigit() and int(part) < len(value):
            value = value[int(part)]
        elif isinstance(value, dict) and part in value:
            value = value[part]
        else:
            raise KeyError(pointer)
    return value
if report["error"] is not None or not report["figures"]:
    sys.exit(f"FAIL: {what}: the page shows no figures: {report['error']}")
differences = []
for f in report["figures"]:
    try:
        theirs = at(cli, f["cli"])
    except KeyError:
        differences.append(f"{f['name']}: `run --json` has no {f['cli']}")
        continue
    if f["length"]:
        theirs = len(theirs) if isinstance(theirs, list) else None
    # JSON numbers parse to the same double on both sides: equality is bit for bit.
    if f["value"] != theirs:
        differences.append(f"{f['name']}: the page shows {f['value']!r}, `run --json` has {theirs!r}")
tasks = report.get("long_tasks") or {}
print(f"{what}: {len(report['figures'])} figures, {len(differences)} differences"
      f" (longest task on the page's thread, its start included: {tasks.get('longest_ms')} ms)")
for d in differences:
    print(f"  {d}")
if differences:
    sys.exit(f"FAIL: {what}: the page does not show what `run --json` prints")
PY
truth="$dist/one-truth"
mkdir -p "$truth"
compared=0
for file in crates/viewer/tests/data/*.toml; do
  name=$(basename "$file" .toml)
  seed=$(python3 -c 'import sys, tomllib; print(tomllib.load(open(sys.argv[1], "rb"))["seed"])' "$file")
  cp "$file" "$truth/$name.toml"
  "$target/debug/mdlsim" run "$file" --seed "$seed" --json >"$out/$name.cli.json" 2>"$out/mdlsim-$name.log" ||
    { cat "$out/mdlsim-$name.log" >&2; exit 1; }
  "$target/debug/mdlsim" run "$file" --seed "$seed" --record "$truth/$name.mcap" >"$out/mdlsim-$name.log" 2>&1 ||
    { cat "$out/mdlsim-$name.log" >&2; exit 1; }
  page_report "scenario=one-truth/$name.toml&figures=report/$name" "$name"
  python3 "$reports/compare.py" "$reports/$name" "$out/$name.cli.json" "$name (seed $seed), run in the page"
  page_report "recording=one-truth/$name.mcap&figures=report/$name-recording" "$name-recording"
  python3 "$reports/compare.py" "$reports/$name-recording" "$out/$name.cli.json" "$name, its recording opened in the page"
  compared=$((compared + 2))
done
# What the address names, when it names nothing that can be opened: the error says what to do.
page_report "scenario=exp2-2robot-full&figures=report/misspelt" misspelt 60
page_report "scenario=one-truth/no-such-file.toml&figures=report/missing" missing 60
python3 - "$reports/misspelt" "$reports/missing" <<'PY' || exit 1
import json, sys
for path, want in zip(sys.argv[1:], ["did you mean `exp2-2robots-full`?", "HTTP 404"]):
    error = json.load(open(path))["error"] or ""
    print(f"the page's error: {error}")
    if want not in error:
        sys.exit(f"FAIL: the error does not say {want!r}")
PY
# No freeze: the stress scenario (8 robots, 1000 x 1000 cells; several seconds of mission) runs in
# the mission worker, so from the first frame until the mission is shown no task holds the page's
# thread for a second (on the page's thread it held it for the whole mission, 6 s here).
cp scenarios/stress-8robots-1000.toml "$truth/"
page_report "scenario=one-truth/stress-8robots-1000.toml&timing=report/stress" stress 300
python3 - "$reports/stress" <<'PY' || exit 1
import json, sys
r = json.load(open(sys.argv[1]))
if r["error"]:
    sys.exit(f"FAIL: the stress scenario: {r['error']}")
first, shown = r["first_frame_ms"], r["shown_ms"]
tasks = (r.get("long_tasks") or {}).get("tasks") or []
during = [d for s, d in tasks if first <= s <= shown]
longest = max(during, default=0)
print(f"the stress scenario in the page: the mission shown {(shown - first) / 1000:.1f} s after the"
      f" first frame; the longest task on the page's thread meanwhile {longest} ms"
      f" ({len(during)} over 50 ms); the viewer's own frame at most"
      f" {r['longest_ui_ms_loading']:.0f} ms while it ran, {r['longest_ui_ms_shown']:.0f} ms after")
if longest >= 1000:
    sys.exit("FAIL: the page froze while the mission ran")
PY
# Progress and Cancel: the page presses Cancel once the worker's progress messages have the
# mission clock at 100 s (of the stress scenario's 20,000 s limit); the worker is terminated and
# the page is the viewer again at once.
page_report "scenario=one-truth/stress-8robots-1000.toml&cancel_at=100&timing=report/cancel" cancel 300
python3 - "$reports/cancel" <<'PY' || exit 1
import json, sys
r = json.load(open(sys.argv[1]))
print(f"cancelled in the page: {r['status']}")
if "cancelled_ms" not in r or not r["status"].startswith("Cancelled ") or r["error"]:
    sys.exit("FAIL: the page did not cancel the mission when its clock passed 100 s")
PY
cp "$reports"/[a-z]* "$out/" 2>/dev/null || true
took "one truth in the browser ($compared pages compared, two errors, the stress scenario, a cancel)"

if [ "${UPDATE_SCREENSHOTS:-0}" = 1 ]; then
  cp "$shot" "$root/docs/viewer-native.png"
  cp "$web" "$root/docs/viewer-wasm.png"
  echo "copied the screenshots to docs/"
fi
echo
echo "viewer checks: 8 passed, 0 failed in $((SECONDS - started)) s (screenshots and reports in $out)"
