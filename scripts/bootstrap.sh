#!/usr/bin/env bash
# Fresh-machine set-up: installs what is missing (Debian packages), builds lpm, then either runs
# the main example (`example`) or the fast test suite (`test`). Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-example}
build=${LPM_BUILD_DIR:-build}

packages=(build-essential cmake pkg-config libsundials-dev libeigen3-dev libsuitesparse-dev libhdf5-dev zlib1g-dev
          catch2 libtomlplusplus-dev libcli11-dev libnanoflann-dev libfmt-dev libbenchmark-dev libxml2-utils
          python3-numpy python3-h5py python3-matplotlib python3-meshio)
# ParaView (pvpython) only for the optional `paraview` test label: LPM_WITH_PARAVIEW=1.
[ "${LPM_WITH_PARAVIEW:-0}" = 1 ] && packages+=(paraview python3-paraview)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}"
fi

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$(nproc)"

case "$what" in
  example)
    out=output/gaussian_pulse_1d
    "$build/src/app/lpm" run problems/gaussian_pulse_1d.toml --output "$out" --overwrite
    "$build/src/app/lpm" reference problems/gaussian_pulse_1d.toml --output "$out/reference.csv"
    /usr/bin/python3 scripts/plot_snapshot.py "$out" --field pressure --reference "$out/reference.csv" \
      --output "$out/pressure.png"
    echo "wrote $out/ (snapshots, snapshots.xmf, summary.json, reference.csv, pressure.png)"
    ;;
  test)
    # Tests run side by side; the lpm runs inside script tests share the cores, so one thread each.
    OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE ctest --test-dir "$build" -LE slow --output-on-failure -j "$(nproc)"
    ;;
  *)
    echo "usage: $0 [example|test]" >&2
    exit 2
    ;;
esac
