#!/bin/sh
# jawqc developer entry script: one command per task, idempotent, fast on the second run.
#
#   ./dev.sh run      set everything up, then start the service on 127.0.0.1:8000
#   ./dev.sh test     set everything up, then run lint + the whole test suite
#   ./dev.sh setup    only set up (system packages, .venv, the package)
#   ./dev.sh openapi  regenerate openapi.yaml from the app
#   ./dev.sh bench    run the benchmarks (writes figures; see docs/benchmarks.md)
#
# Set-up: installs the Debian packages Open3D needs at import time when missing
# (apt-get; sudo when not root), creates .venv with Python 3.11 and installs the
# package with pinned constraints. The install is skipped when pyproject.toml and
# constraints.txt are unchanged since the last successful install.
set -eu
cd "$(dirname "$0")"

SYS_PKGS="libgl1 libegl1 libgomp1 libusb-1.0-0"
VENV=.venv
STAMP=$VENV/.jawqc-installed

log() { printf 'jawqc: %s\n' "$*" >&2; }

as_root() {
    if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null 2>&1; then sudo "$@"; else
        log "need root to run: $*"; exit 1; fi
}

missing_pkgs() {
    out=""
    for p in "$@"; do
        status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
        case "$status" in *"install ok installed"*) ;; *) out="$out $p" ;; esac
    done
    printf '%s' "$out"
}

apt_install() {
    if ! command -v dpkg-query >/dev/null 2>&1; then
        log "not a Debian system: make sure these are installed: $*"; return 0
    fi
    miss=$(missing_pkgs "$@")
    if [ -n "$miss" ]; then
        log "installing system packages:$miss"
        as_root apt-get update -qq
        # shellcheck disable=SC2086
        DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq --no-install-recommends $miss >/dev/null
    fi
}

find_python() {
    for c in python3.11 python3; do
        if command -v "$c" >/dev/null 2>&1 &&
            "$c" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
            echo "$c"; return 0
        fi
    done
    log "Python 3.11 is required (python3.11 or python3 must be 3.11)"; exit 1
}

setup() {
    apt_install $SYS_PKGS
    py=$(find_python)
    if [ ! -x "$VENV/bin/python" ]; then
        if ! "$py" -c 'import ensurepip, venv' 2>/dev/null; then apt_install python3-venv; fi
        log "creating $VENV"
        "$py" -m venv "$VENV"
    fi
    if [ ! -f "$STAMP" ] || [ pyproject.toml -nt "$STAMP" ] || [ constraints.txt -nt "$STAMP" ]; then
        log "installing jawqc into $VENV (pinned by constraints.txt)"
        "$VENV/bin/python" -m pip install -q --upgrade pip
        "$VENV/bin/python" -m pip install -q -c constraints.txt -e ".[dev]"
        touch "$STAMP"
    fi
}

# The client generator of tests/service/test_generated_client.py lives in its own venv:
# openapi-python-client needs httpx<0.29 while jawqc pins httpx 0.29.0 (constraints.txt).
GEN_VENV=.venv-openapi-client
GEN_REQ=tools/openapi-client-requirements.txt
setup_client_generator() {
    if [ ! -f "$GEN_VENV/.installed" ] || [ "$GEN_REQ" -nt "$GEN_VENV/.installed" ]; then
        log "installing the OpenAPI client generator into $GEN_VENV"
        [ -x "$GEN_VENV/bin/python" ] || "$(find_python)" -m venv "$GEN_VENV"
        "$GEN_VENV/bin/python" -m pip install -q -r "$GEN_REQ"
        touch "$GEN_VENV/.installed"
    fi
}

cmd=${1:-}
[ $# -gt 0 ] && shift
case "$cmd" in
    setup) setup ;;
    run)
        setup
        exec "$VENV/bin/jawqc" serve "$@" ;;
    test)
        setup
        # the operator-page browser test drives Debian's Chromium (never a downloaded browser);
        # the report tests read PDF text with poppler's pdftotext
        apt_install chromium poppler-utils
        setup_client_generator
        # with the generator installed by this script, the generated-client test must run
        export JAWQC_REQUIRE_CLIENT_GENERATOR=1
        "$VENV/bin/ruff" check core service tests benchmarks tools
        "$VENV/bin/ruff" format --check core service tests benchmarks tools
        "$VENV/bin/mypy" core
        "$VENV/bin/lint-imports" --no-cache >/dev/null || "$VENV/bin/lint-imports" --no-cache
        "$VENV/bin/python" tools/check_imports.py
        exec "$VENV/bin/pytest" "$@" ;;
    openapi)
        setup
        exec "$VENV/bin/python" -m service.openapi ;;
    bench)
        setup
        for b in benchmarks/bench_*.py; do log "running $b"; "$VENV/bin/python" "$b"; done ;;
    *)
        sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; [ -z "$cmd" ] || exit 2 ;;
esac
