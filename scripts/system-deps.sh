#!/usr/bin/env bash
# The system packages covey's build and tests need, in one place. Idempotent: it checks each
# one by what it provides (a command, a library, a driver file), so a package installed some
# other way counts. As root on Debian it apt-get installs what is missing; otherwise it prints the
# `apt-get install` line and exits 1. Called by scripts/test.sh; named in the README's set-up.
#
#   bash scripts/system-deps.sh [GROUP...]     groups: build gpu python slurm ns3 (default: all)
#
#   build   cmake, libclang-dev, g++   the exact bound's MILP solver (HiGHS, built from source by
#                                       the `highs` crate: cmake builds it, bindgen needs libclang)
#   gpu     mesa-vulkan-drivers        the GPU tests on Mesa's software Vulkan (lavapipe)
#           xvfb                       the window tests under a virtual X server
#           ffmpeg                     `covey render --video x.mp4|x.webm`
#   python  python3-venv               the Python package's tests (a virtual environment)
#   slurm   slurm-wlm, munge           the one-node Slurm cluster test
#   ns3     libns3-dev                 ns-3 3.37, the reference covey's radio is checked against
#                                       (tests/network_ns3.rs; scripts/ns3-reference.sh builds it)
set -euo pipefail

groups=("$@")
[ "${#groups[@]}" -gt 0 ] || groups=(build gpu python slurm ns3)

has_libclang() {
  [ -n "${LIBCLANG_PATH:-}" ] && return 0
  compgen -G '/usr/lib/llvm-*/lib/libclang.so*' >/dev/null ||
    compgen -G '/usr/lib/*-linux-gnu/libclang-*.so*' >/dev/null
}

missing=()
for g in "${groups[@]}"; do
  case "$g" in
    build)
      command -v cmake >/dev/null 2>&1 || missing+=(cmake)
      has_libclang || missing+=(libclang-dev)
      command -v g++ >/dev/null 2>&1 || missing+=(g++)
      ;;
    gpu)
      ls /usr/share/vulkan/icd.d/*.json >/dev/null 2>&1 || missing+=(mesa-vulkan-drivers)
      command -v xvfb-run >/dev/null 2>&1 || missing+=(xvfb)
      command -v ffmpeg >/dev/null 2>&1 || missing+=(ffmpeg)
      ;;
    python)
      python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || missing+=(python3-venv)
      ;;
    slurm)
      command -v slurmctld >/dev/null 2>&1 || missing+=(slurm-wlm)
      command -v munged >/dev/null 2>&1 || missing+=(munge)
      ;;
    ns3)
      [ -e /usr/include/ns3/wifi-module.h ] || missing+=(libns3-dev)
      ;;
    *)
      echo "scripts/system-deps.sh: unknown group \`$g\`: expected build, gpu, python, slurm or ns3" >&2
      exit 2
      ;;
  esac
done

if [ "${#missing[@]}" -eq 0 ]; then
  exit 0
fi
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "scripts/system-deps.sh: installing ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  echo "scripts/system-deps.sh: installed ${missing[*]}" >&2
else
  echo "scripts/system-deps.sh: missing ${missing[*]}; on Debian or Ubuntu:" >&2
  echo "  sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
