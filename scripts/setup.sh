#!/usr/bin/env bash
# One-shot, idempotent set-up for a fresh Debian machine (run as root) or a
# developer checkout: system libraries, the mosquitto broker, a virtualenv in
# .venv and missionkit installed into it with every extra the tests use.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
need_apt=()
have_deb() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

if command -v dpkg-query >/dev/null 2>&1; then
    # libusb for pymavlink's serial back-ends, libgomp1 and libgl1 for Open3D,
    # mosquitto for the link tests (they start their own broker on loopback),
    # GStreamer for the RTSP camera test, Chromium to check `missionkit report` pages.
    for pkg in libusb-1.0-0 libgomp1 libgl1 mosquitto python3-gi gir1.2-gst-rtsp-server-1.0 gir1.2-gst-plugins-base-1.0 gstreamer1.0-plugins-base gstreamer1.0-plugins-good python3-gst-1.0 chromium; do
        have_deb "$pkg" || need_apt+=("$pkg")
    done
    "$PY" -m venv --help >/dev/null 2>&1 || need_apt+=(python3-venv)
    if [ ${#need_apt[@]} -gt 0 ]; then
        if [ "$(id -u)" = 0 ]; then
            echo "setup: installing ${need_apt[*]}"
            export DEBIAN_FRONTEND=noninteractive
            apt-get update -qq
            apt-get install -y -qq --no-install-recommends "${need_apt[@]}" >/dev/null
            # The Debian package enables a broker on port 1883; tests start their own.
            systemctl disable --now mosquitto >/dev/null 2>&1 || true
        else
            echo "setup: please install: ${need_apt[*]} (needs root)" >&2
        fi
    fi
fi

if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv"
    "$PY" -m venv .venv
fi

# pip warns about package folders this machine's pip configuration names but lacks;
# drop that noise, keep pip's own exit status.
pip_quiet() {
    .venv/bin/python -m pip "$@" 2>&1 | { grep -v "^WARNING: Location 'file:" || true; }
    return "${PIPESTATUS[0]}"
}

stamp=.venv/.missionkit-installed
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
    echo "setup: installing missionkit and its extras into .venv"
    pip_quiet install -q --upgrade pip >/dev/null
    pip_quiet install -q -e ".[perception,plots,liveview,logs,cluster,dev]"
    # MAVProxy, a real ground station, for the MAVLink tests. Its declared
    # dependencies would replace the headless OpenCV with the GUI build and pull in
    # VTK; the console ground station needs only these.
    pip_quiet install -q pyserial defusedxml pynmeagps
    pip_quiet install -q --no-deps "MAVProxy>=1.8.75"
    echo "$want" > "$stamp"
fi
