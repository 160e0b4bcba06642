#!/usr/bin/env bash
# Same answers at every SIMD level this machine can run (issue 26; ci/README.md says what is
# checked where). Uses the binaries `cargo test --workspace` built (nothing is compiled here).
#
# Levels:
#   native        the processor as it is (on an AVX-512 machine: faer's matrix products in
#                 AVX-512, our kernels and faer's pulp kernels in AVX2)
#   scalar        RAILDYN_SIMD=scalar: our kernels scalar, the dependencies native
#   qemu-avx2     qemu-x86_64 -cpu max: AVX2 and FMA, no AVX-512, for every library and glibc
#   qemu-sse4     qemu-x86_64 -cpu Nehalem: no AVX and no FMA, every path scalar
# At each level the steady-curving, eigenvalue, synthesis and vector-lane tests run, and the
# outputs of `raildyn track build`, `simulate`, `curving` and `stability` are compared with the
# native ones: byte for byte where the docs claim the same bits, as stated below otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
# Each level sets its own; an inherited value would pin them all.
unset RAILDYN_SIMD

if ! command -v qemu-x86_64 >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "installing qemu-user (Debian) for the emulated levels"
        apt-get update -qq >/dev/null
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-user >/dev/null
    else
        echo "qemu-x86_64 missing and no apt as root: the emulated levels are skipped" >&2
    fi
fi

# The test executables, by target name, from cargo's own record of the build.
executables=$(cargo test --workspace --locked --no-run --message-format=json |
    python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["profile"]["test"]:
        print(m["package_id"].split("#")[0].rsplit("/", 1)[-1].split("@")[0], m["target"]["name"], m["executable"])
')
exe() { # package target
    local path
    path=$(awk -v p="$1" -v t="$2" '$1 == p && $2 == t { print $3; exit }' <<<"$executables")
    [ -n "$path" ] || { echo "no test executable $1/$2 in the build" >&2; exit 1; }
    echo "$path"
}
bin=target/debug/raildyn
[ -x "$bin" ] || { echo "$bin missing: run cargo test --workspace first" >&2; exit 1; }

# The tests that a level can change: steady curving (faer's SVD and LU), the eigenvalue kernels
# (hqr, lanes), the synthesis (its vector lanes against one component at a time, seeds, the
# normal deviates; not the 40 km variance tests, slow under emulation and level-blind) and the
# simulator's lanes (vectors against scalars), and the level switch itself. (The CLI's tests
# start the binary as a child, which qemu-user would run natively: the binary's outputs are
# compared below instead.)
wheel_spin=$(exe vehicle wheel_spin)
vehicle=$(exe vehicle raildyn_vehicle)
track=$(exe track raildyn_track)
simulation=$(exe simulation raildyn_simulation)
simd=$(exe simd raildyn_simd)
tests=(
    "$wheel_spin"
    "$vehicle"
    "$track lanes_give reseeding ziggurat filtered_noise defects"
    "$simulation model::"
    "$simd"
)

levels=(native scalar)
if command -v qemu-x86_64 >/dev/null 2>&1; then
    levels+=(qemu-avx2 qemu-sse4)
fi
grep -qw avx512f /proc/cpuinfo && native="native (AVX-512)" || native="native (no AVX-512)"
echo "levels: ${levels[*]}; this processor: $native"

run() { # level command...
    local level=$1
    shift
    case $level in
    native) "$@" ;;
    scalar) RAILDYN_SIMD=scalar "$@" ;;
    # RAILDYN_SIMD=avx2 fails if the emulated processor did not show AVX2 to pulp.
    qemu-avx2) RAILDYN_SIMD=avx2 qemu-x86_64 -cpu max "$@" ;;
    qemu-sse4) RAILDYN_SIMD=scalar qemu-x86_64 -cpu Nehalem "$@" ;;
    *) echo "unknown level $level" >&2; return 2 ;;
    esac
}

out=target/simd-levels
rm -rf "$out"
mkdir -p "$out"
F=fixtures
for level in "${levels[@]}"; do
    start=$SECONDS
    for t in "${tests[@]}"; do
        # shellcheck disable=SC2086
        run "$level" $t -q --test-threads 2 >"$out/one.log" 2>&1 ||
            { cat "$out/one.log"; echo "FAILED at $level: $t" >&2; exit 1; }
        if grep -q 'running 0 tests' "$out/one.log"; then
            echo "no test ran at $level: $t (a renamed test?)" >&2
            exit 1
        fi
        cat "$out/one.log" >>"$out/$level-tests.log"
    done
    d=$out/$level
    mkdir -p "$d"
    run "$level" "$bin" track build --layout $F/track/freight-curve-r601.toml --irregularity erri-high \
        --seed 1 --output "$d/track.csv" >/dev/null
    run "$level" "$bin" simulate --vehicle $F/wagons/shimms-y21.toml --layout $F/track/tangent-60m.toml \
        --irregularity erri-high --seed 1 --speed-kmh 100 --output "$d/forces.csv" >/dev/null
    run "$level" "$bin" curving --vehicle $F/vehicles/dlr-mechatronic-rig.toml --radius-m 60 \
        --cant-deficiency-mm 15 --speed-kmh 20 >"$d/curving.txt"
    run "$level" "$bin" curving --vehicle $F/vehicles/dlr-mechatronic-rig.toml --radius-m 60 \
        --cant-deficiency-mm 15 --speed-kmh 10:30:10 --json >"$d/curving.json"
    run "$level" "$bin" stability --vehicle $F/vehicles/iwnicki-roller-rig.toml >"$d/stability.txt"
    echo "$level: tests passed, outputs written ($((SECONDS - start)) s)"
done

# Byte for byte: the synthesis at every level (its coefficients call glibc's exp and tan, whose
# FMA and plain variants could differ in a last bit; on this image they do not, as measured);
# the simulator, whose force lanes are ours but whose creep and contact call glibc's exp, pow and
# atan, at every level that has FMA (glibc takes its non-FMA variants on qemu-sse4, and their
# last bits differ now and then: a run's stick–slip may then diverge, so no comparison there);
# the printed curving and stability reports (six significant digits) at every level.
status=0
same() { # file level...
    local file=$1
    shift
    for level in "$@"; do
        if cmp -s "$out/native/$file" "$out/$level/$file"; then
            echo "same bytes: $file at $level"
        else
            echo "DIFFERS: $file at $level" >&2
            diff "$out/native/$file" "$out/$level/$file" | head -20 >&2 || true
            status=1
        fi
    done
}
others=("${levels[@]:1}")
same track.csv "${others[@]}"
same curving.txt "${others[@]}"
# The JSON's full-precision numbers come from faer's SVD and LU, whose scalar kernels (qemu-sse4)
# round differently from its AVX2 ones: byte for byte with AVX2, within 1e-12 relative without.
close() { # file level
    python3 - "$out/native/$1" "$out/$2/$1" <<'PY' || { echo "DIFFERS beyond 1e-12: $1 at $2" >&2; status=1; }
import json, sys
def walk(a, b, path="$"):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            walk(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert abs(a - b) <= 1e-12 * max(abs(a), abs(b), 1e-300), f"{path}: {a} vs {b}"
    else:
        assert a == b, path
walk(*(json.load(open(f)) for f in sys.argv[1:3]))
PY
    echo "within 1e-12: $1 at $2"
}
with_avx2=()
for level in "${others[@]}"; do
    [ "$level" = qemu-sse4 ] || with_avx2+=("$level")
done
same curving.json "${with_avx2[@]}"
for level in "${others[@]}"; do
    if [ "$level" = qemu-sse4 ]; then close curving.json "$level"; fi
done
same stability.txt "${others[@]}"
same forces.csv "${with_avx2[@]}"
exit $status
