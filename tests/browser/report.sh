#!/usr/bin/env bash
# Headless-Chromium test of the HTML ride report (issues 5 and 15): the report loads without
# script errors, every static figure renders (non-zero size, with drawn lines), every interactive
# chart along the road draws every series in a colour of its own with the legend off the data,
# zooming one chart zooms the others (the page's #selftest), it asks for nothing over the
# network, and a screenshot of the page and one of each figure are kept as artefacts (the figures'
# pixels are checked by crates/ridelab-cli/tests/cli/browser.rs).
#
#   tests/browser/report.sh RIDELAB_BINARY OUT_DIR
#
# When chromium is missing, installs Debian's `chromium` package and the packages it depends on
# (no recommended packages, nothing unrelated upgraded) with apt-get, which needs root and the Debian
# package registry; it says so on stderr first. Set RIDELAB_SKIP_BROWSER=1 to skip instead.
set -euo pipefail
bin=${1:?usage: report.sh RIDELAB_BINARY OUT_DIR}
out=${2:?usage: report.sh RIDELAB_BINARY OUT_DIR}
if [ -n "${RIDELAB_SKIP_BROWSER:-}" ]; then
    echo "report.sh: SKIPPED: RIDELAB_SKIP_BROWSER is set; the HTML report was not checked in a browser" >&2
    exit 0
fi
mkdir -p "$out"
if ! command -v chromium >/dev/null 2>&1; then
    install=(apt-get install -y -q --no-install-recommends chromium)
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
        {
            echo "report.sh: chromium is not installed, and this script installs it only as root on Debian"
            echo "  (with: apt-get update && ${install[*]})."
            echo "  Install chromium yourself, run the tests as root, or set RIDELAB_SKIP_BROWSER=1 to skip"
            echo "  the browser test."
        } >&2
        exit 1
    fi
    {
        echo "report.sh: chromium is not installed. Installing Debian's chromium package and its"
        echo "  dependencies as root: apt-get update (refreshes the package lists), then"
        echo "  ${install[*]}"
        echo "  (no recommended packages; no unrelated package is upgraded). Log: $out/apt.log."
        echo "  To skip the browser test instead, set RIDELAB_SKIP_BROWSER=1."
    } >&2
    apt-get update -q >"$out/apt.log" 2>&1 || {
        echo "report.sh: apt-get update failed (see $out/apt.log); set RIDELAB_SKIP_BROWSER=1 to skip" >&2
        exit 1
    }
    # Say exactly which packages will be installed or upgraded: apt-get's own plan, simulated.
    if ! sim=$(apt-get install -s --no-install-recommends chromium 2>>"$out/apt.log"); then
        echo "report.sh: apt-get cannot install chromium (see $out/apt.log); set RIDELAB_SKIP_BROWSER=1 to skip" >&2
        exit 1
    fi
    new=$(sed -n 's/^Inst \([^ ]*\) (.*/\1/p' <<<"$sim" | tr '\n' ' ')
    upgraded=$(sed -n 's/^Inst \([^ ]*\) \[.*/\1/p' <<<"$sim" | tr '\n' ' ')
    echo "report.sh: new packages: ${new:-none}" >&2
    echo "report.sh: upgraded because chromium needs newer versions: ${upgraded:-none}" >&2
    DEBIAN_FRONTEND=noninteractive "${install[@]}" >>"$out/apt.log" 2>&1 || {
        echo "report.sh: could not install chromium (see $out/apt.log); set RIDELAB_SKIP_BROWSER=1 to skip" >&2
        exit 1
    }
    command -v chromium >/dev/null 2>&1 || {
        echo "report.sh: apt-get installed chromium but it is not on the PATH (see $out/apt.log)" >&2
        exit 1
    }
fi
report="$out/report.html"
"$bin" ride planar-12dof-iso5982 --road class:C,seed=4,length=300,spacing=0.025 --speed 60,90,120 \
    --contact point,average,cams --segment 100 --report "$report" >"$out/ride.txt"
expected=$(grep -c '<figure class="plot">' "$report")
[ "$expected" -ge 3 ] || { echo "report.sh: only $expected static figures in the report" >&2; exit 1; }
charts=$(grep -o '<div class="chart" data-chart="[0-9]*"' "$report" | wc -l)
[ "$charts" -ge 6 ] || { echo "report.sh: only $charts interactive charts in the report" >&2; exit 1; }
# Self-contained: no external resource may be requested (the SVG namespace is not a request).
if grep -Eo '(src|href)="[^"#][^"]*"' "$report" | grep -v '^href="data:' >"$out/external.txt"; then
    echo "report.sh: the report refers to external resources:" >&2
    cat "$out/external.txt" >&2
    exit 1
fi
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
# The network off for the page: every host name unresolvable, every proxied request to a closed
# port (the page must open and draw without either).
flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
    --disable-component-update --disable-sync --user-data-dir="$profile" --enable-logging=stderr --v=0
    "--host-resolver-rules=MAP * ~NOTFOUND" --proxy-server=http://127.0.0.1:9)
url="file://$(cd "$(dirname "$report")" && pwd)/$(basename "$report")"
timeout 120 chromium "${flags[@]}" --virtual-time-budget=10000 --dump-dom "$url" >"$out/report.dom.html" 2>"$out/chromium.log"
rendered=$(grep -o 'data-plots-rendered="[^"]*"' "$out/report.dom.html" | head -1)
errors=$(grep -o 'data-errors="[^"]*"' "$out/report.dom.html" | head -1)
if [ "$rendered" != "data-plots-rendered=\"$expected\"" ] || [ "$errors" != 'data-errors="0"' ]; then
    echo "report.sh: expected $expected rendered plots and no errors, got $rendered $errors" >&2
    exit 1
fi
if grep -E 'Uncaught|CONSOLE.*(Error|error)' "$out/chromium.log" >&2; then
    echo "report.sh: script errors in the browser log" >&2
    exit 1
fi
# The interactive charts: every series of every chart drew pixels of its colour, the series of a
# chart differ in colour, no legend over the plotted area (the page's own checks, on <body>).
drawn=$(grep -o 'data-charts-drawn="[^"]*"' "$out/report.dom.html" | head -1)
hygiene=$(grep -o 'data-hygiene="[^"]*"' "$out/report.dom.html" | head -1)
if [ "$drawn" != "data-charts-drawn=\"$charts\"" ] || [ "$hygiene" != 'data-hygiene="ok"' ]; then
    echo "report.sh: expected $charts charts with every series drawn and hygiene ok, got $drawn $hygiene" >&2
    grep -o 'data-series-drawn="[^"]*"' "$out/report.dom.html" >&2 || true
    exit 1
fi
# Linked along the road: zooming the first chart (the page's #selftest) sets the same range on all,
# and panning it (shift + drag) and zooming it with the wheel (synthetic events) move them all.
timeout 120 chromium "${flags[@]}" --virtual-time-budget=10000 --dump-dom "$url#selftest" >"$out/selftest.dom.html" \
    2>>"$out/chromium.log"
linked=$(grep -o 'data-linked="[^"]*"' "$out/selftest.dom.html" | head -1)
if [ "$linked" != 'data-linked="ok"' ]; then
    echo "report.sh: zooming one chart did not zoom the others: $linked" >&2
    exit 1
fi
panned=$(grep -o 'data-panned="[^"]*"' "$out/selftest.dom.html" | head -1)
wheeled=$(grep -o 'data-wheeled="[^"]*"' "$out/selftest.dom.html" | head -1)
if [ "$panned" != 'data-panned="ok"' ] || [ "$wheeled" != 'data-wheeled="ok"' ]; then
    echo "report.sh: panning one chart (shift + drag) or zooming it with the wheel did not move it and the others: $panned $wheeled" >&2
    exit 1
fi
timeout 120 chromium "${flags[@]}" --hide-scrollbars --window-size=1100,5000 --screenshot="$out/report.png" "$url" \
    >>"$out/chromium.log" 2>&1
[ -s "$out/report.png" ] || { echo "report.sh: no screenshot" >&2; exit 1; }
# The batch report (`ridelab report`) of a small batch: every chart draws every series.
cat >"$out/batch.toml" <<'TOML'
vehicles = ["planar-12dof-iso5982"]
speeds_kmh = [60, 90]
contacts = ["point", "cams"]
[[synthetic]]
class = "C"
count = 8
length_m = 100
spacing_m = 0.025
seed = 5
TOML
rm -rf "$out/batch"
"$bin" batch "$out/batch.toml" --out "$out/batch" >"$out/batch.txt" 2>&1
"$bin" report "$out/batch" --out "$out/batch-report.html" 2>>"$out/batch.txt"
batch_charts=$(grep -o '<div class="chart" data-chart="[0-9]*"' "$out/batch-report.html" | wc -l)
burl="file://$(cd "$out" && pwd)/batch-report.html"
timeout 120 chromium "${flags[@]}" --virtual-time-budget=10000 --dump-dom "$burl" >"$out/batch.dom.html" 2>>"$out/chromium.log"
bdrawn=$(grep -o 'data-charts-drawn="[^"]*"' "$out/batch.dom.html" | head -1)
bhygiene=$(grep -o 'data-hygiene="[^"]*"' "$out/batch.dom.html" | head -1)
berrors=$(grep -o 'data-errors="[^"]*"' "$out/batch.dom.html" | head -1)
if [ "$batch_charts" -lt 4 ] || [ "$bdrawn" != "data-charts-drawn=\"$batch_charts\"" ] \
    || [ "$bhygiene" != 'data-hygiene="ok"' ] || [ "$berrors" != 'data-errors="0"' ]; then
    echo "report.sh: batch report: expected $batch_charts charts drawn, hygiene ok, no errors; got $bdrawn $bhygiene $berrors" >&2
    exit 1
fi
# A screenshot per figure (each static figure and each interactive chart of both pages, shown
# alone by the page's #figure=K), with the page's account of where each one's plotting areas,
# legends and series lie (#figures); tests/cli/browser.rs checks the pixels. The window is the
# same for both, and wide enough for the charts' full width.
figures="$out/figures"
rm -rf "$figures"
mkdir -p "$figures"
window=(--window-size=1100,1600 --hide-scrollbars --force-device-scale-factor=1)
shoot() {
    local page_url=$1 name=$2 n k
    timeout 120 chromium "${flags[@]}" "${window[@]}" --virtual-time-budget=10000 --dump-dom "$page_url#figures" \
        >"$figures/$name.dom.html" 2>>"$out/chromium.log"
    grep -o 'data-figures="[^"]*"' "$figures/$name.dom.html" | head -1 | sed -e 's/^data-figures="//' -e 's/"$//' \
        -e 's/&quot;/"/g' -e 's/&amp;/\&/g' >"$figures/$name.json"
    n=$(grep -o '"kind"' "$figures/$name.json" | wc -l)
    [ "$n" -ge 1 ] || { echo "report.sh: the $name page gave no figure geometry (#figures)" >&2; exit 1; }
    for ((k = 0; k < n; k++)); do
        timeout 120 chromium "${flags[@]}" "${window[@]}" --virtual-time-budget=10000 \
            --screenshot="$figures/$name-$k.png" "$page_url#figure=$k" >>"$out/chromium.log" 2>&1
        [ -s "$figures/$name-$k.png" ] || { echo "report.sh: no screenshot of $name figure $k" >&2; exit 1; }
    done
    echo "$n"
}
ride_figures=$(shoot "$url" ride)
batch_figures=$(shoot "$burl" batch)
size=$(wc -c <"$report")
echo "report.sh: $expected of $expected static plots rendered, $charts of $charts interactive charts drawn and linked, no errors; $size bytes; the batch report's $batch_charts charts drawn; screenshot $out/report.png; $ride_figures + $batch_figures figure screenshots in $figures"
