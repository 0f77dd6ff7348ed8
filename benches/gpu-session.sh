#!/usr/bin/env bash
# One-shot device benchmark (issue 15, item 8): on a machine with a GPU and no network, from the
# frfsweep binary alone (no cargo, no Python needed), run the bilinear and the full nonlinear
# bench maps at 4,096 to 1,048,576 variants on the GPU engine and on this host's CPU cores, check
# every GPU run against the CPU f64 run of the same size, and write
#   OUTDIR/gpu-session.json   (hand-built JSON)
#   OUTDIR/gpu-session.md     (the same as a markdown table)
#   OUTDIR/logs/              (every command's output, the scaled sweep files, compare tables)
#   OUTDIR/runs/              (the run directories)
#
#   bash benches/gpu-session.sh OUTDIR            # full: about 8 minutes at most
#   QUICK=1 bash benches/gpu-session.sh OUTDIR    # 256 and 1,024 variants, 10,000 steps (CI)
#
# Binary: $FRFSWEEP, else ./frfsweep, target/dist/frfsweep, target/release/frfsweep (relative to
# the repository root). The maps are copies of sweeps/bench-bilinear-map.toml and
# sweeps/bench-nonlinear-map.toml with the two grid axes' steps scaled (32 x 128 amplitudes x
# frequencies = 4,096 variants; 128 x 512; 256 x 1,024; 512 x 2,048 = 1,048,576), over the same
# ranges, with the same car, road, time step and windows (100,000 RK4 steps per variant); only
# `formats` is cut to npy (the arrays compare reads). QUICK=1 also shortens the two windows from
# 12.5 s to 1.25 s each (10,000 steps), the only change of what is simulated, and says so.
#
# Time budget: BUDGET_S (default 450 s; QUICK 240 s) for everything. Before each run the time it
# would take is predicted from the same map and engine at the size before (linear in variants);
# a run that would not fit in what is left, less CUDA_RESERVE_S (default 60 s, kept for the
# CUDA peer when CuPy imports, else 0), is skipped and recorded "skipped: time budget"; a run that overruns anyway is killed
# (`timeout`) at the budget. The CPU engine runs only up to CPU_MAX_VARIANTS (default 262,144;
# the 1M GPU runs then have no CPU reference and say so). Sizes go smallest first, both maps at
# each size, so a tight budget cuts the largest sizes of both.
#
# Checks: `frfsweep compare GPU_RUN CPU_RUN --rtol $COMPARE_RTOL --atol $COMPARE_ATOL` (defaults
# 1e-3 and 1e-9; the GPU integrates in f32, the CPU in f64). A comparison passes when every
# array's median relative difference is <= $PARITY_MEDIAN (default 1e-4, the GPU parity bar) and
# no array is missing, reshaped or NaN in one run only; compare's own element-wise verdict at
# rtol/atol is recorded beside it (contact cells may differ more in f32, as between CPU f32 and
# f64) but does not fail the session.
#
# Environment: QUICK=1; ALLOW_NO_GPU=1 (no adapter: run the CPU side, record the GPU side as
# skipped, exit 0); GPU_BATCH_SIZE / CPU_BATCH_SIZE (pass --batch-size; default: the engine's
# own choice); SIZES (e.g. "32x128 128x512"); BUDGET_S; CUDA_RESERVE_S; CPU_MAX_VARIANTS; NO_CUDA=1.
# The CUDA peer (benches/cuda_bilinear.py) runs when `python3 -c "import cupy"` works.
# Exit status: 0 on success; 1 when a comparison or the CUDA peer's check fails or a run fails;
# 2 on usage errors, no binary, or no GPU adapter (unless ALLOW_NO_GPU=1).

set -uo pipefail

if [ $# -ne 1 ] || [ "${1:-}" = "-h" ] || [ "${1:-}" = "--help" ]; then
    sed -n '2,/^$/s/^# \{0,1\}//p' "$0" >&2
    echo "usage: [QUICK=1] bash benches/gpu-session.sh OUTDIR" >&2
    exit 2
fi

die() { echo "gpu-session: $*" >&2; exit 2; }
now() { date +%s.%N; }
# awk does the arithmetic: no bc on a bare machine.
calc() { awk "BEGIN { printf \"%.6g\", $* }"; }
# A JSON string (quotes, backslashes and control characters escaped).
jstr() { printf '"%s"' "$(printf '%s' "$1" | sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' -e 's/\t/\\t/g' | tr -d '\000-\010\013-\037' | awk 'NR > 1 { printf "\\n" } { printf "%s", $0 }')"; }
# A number for JSON, or null.
jnum() { if [[ "${1:-}" =~ ^-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?$ ]]; then printf '%s' "$1"; else printf 'null'; fi; }

mkdir -p "$1" || die "cannot create $1"
OUTDIR="$(cd "$1" && pwd)"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
START="$(now)"
QUICK="${QUICK:-0}"
[ "$QUICK" = 1 ] && DEFAULT_BUDGET=240 || DEFAULT_BUDGET=450
BUDGET_S="${BUDGET_S:-$DEFAULT_BUDGET}"
CPU_MAX_VARIANTS="${CPU_MAX_VARIANTS:-262144}"
PARITY_MEDIAN="${PARITY_MEDIAN:-1e-4}"
COMPARE_RTOL="${COMPARE_RTOL:-1e-3}"
COMPARE_ATOL="${COMPARE_ATOL:-1e-9}"
if [ "$QUICK" = 1 ]; then
    SIZES="${SIZES:-8x32 16x64}"
    WINDOW_S=1.25   # settle_time and measure_time: 10,000 steps instead of 100,000
else
    SIZES="${SIZES:-32x128 128x512 256x1024 512x2048}"
    WINDOW_S=""
fi
MAPS="bench-bilinear-map bench-nonlinear-map"

# The binary, made absolute before leaving the caller's directory.
BIN=""
if [ -n "${FRFSWEEP:-}" ]; then
    [ -x "$FRFSWEEP" ] || die "FRFSWEEP=$FRFSWEEP is not an executable"
    BIN="$(cd "$(dirname "$FRFSWEEP")" && pwd)/$(basename "$FRFSWEEP")"
else
    for c in ./frfsweep target/dist/frfsweep target/release/frfsweep; do
        if [ -x "$ROOT/$c" ]; then BIN="$ROOT/$c"; break; fi
    done
fi
[ -n "$BIN" ] || die "no frfsweep binary: set FRFSWEEP, or build one (cargo build --profile dist)"
cd "$ROOT" || die "cannot enter $ROOT"
for m in $MAPS; do [ -f "sweeps/$m.toml" ] || die "sweeps/$m.toml missing (run from a checkout)"; done

LOGS="$OUTDIR/logs"; RUNS="$OUTDIR/runs"
rm -rf "$LOGS" "$RUNS"
mkdir -p "$LOGS" "$RUNS"
[ -n "${XDG_RUNTIME_DIR:-}" ] || { XDG_RUNTIME_DIR="$(mktemp -d)"; chmod 700 "$XDG_RUNTIME_DIR"; export XDG_RUNTIME_DIR; }
TIMEV=0; /usr/bin/time -v true >/dev/null 2>&1 && TIMEV=1
HAVE_TIMEOUT=0; command -v timeout >/dev/null 2>&1 && HAVE_TIMEOUT=1
NPROC="$(nproc 2>/dev/null || getconf _NPROCESSORS_ONLN)"
CPU_MODEL="$(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //')"
FAILURES=()
# The CUDA peer: decided once, so its reserve is kept only when it will run.
HAVE_CUPY=0
if [ "${NO_CUDA:-0}" != 1 ] && command -v python3 >/dev/null 2>&1 && python3 -c "import cupy" >/dev/null 2>&1; then HAVE_CUPY=1; fi
[ "$HAVE_CUPY" = 1 ] && CUDA_RESERVE_S="${CUDA_RESERVE_S:-60}" || CUDA_RESERVE_S=0

elapsed() { calc "$(now) - $START"; }
say() { echo "gpu-session [$(printf '%6.1f' "$(elapsed)") s] $*"; }

# ---- the adapter -------------------------------------------------------------------------------
"$BIN" devices >"$LOGS/devices.txt" 2>&1
DEVICES_RC=$?
ADAPTERS=()
while IFS= read -r line; do
    # `devices` starts with the CPU and its instruction sets ("CPU ...", indented lines): not
    # an adapter.
    case "$line" in ""|" "*|"no GPU adapter"*|"CPU "*) ;; *) ADAPTERS+=("$line") ;; esac
done <"$LOGS/devices.txt"
HAVE_GPU=1
if [ "$DEVICES_RC" -ne 0 ] || [ "${#ADAPTERS[@]}" -eq 0 ]; then
    HAVE_GPU=0
    if [ "${ALLOW_NO_GPU:-0}" != 1 ]; then
        cat "$LOGS/devices.txt" >&2
        die "no GPU adapter (frfsweep devices, exit $DEVICES_RC; see $LOGS/devices.txt): install the Vulkan loader and driver, or set ALLOW_NO_GPU=1 for the CPU side only"
    fi
    say "no GPU adapter: GPU runs skipped (ALLOW_NO_GPU=1)"
else
    say "adapter: ${ADAPTERS[0]}"
fi
say "binary $BIN; $NPROC CPUs ($CPU_MODEL); budget ${BUDGET_S} s; sizes $SIZES"

# ---- the scaled sweep files --------------------------------------------------------------------
# scale_map MAP NA NF -> prints the path of a copy with the amplitude axis at NA steps and the
# frequency axis at NF (and the windows at WINDOW_S when set); fails when a pattern is missing.
scale_map() {
    local src="sweeps/$1.toml" dst="$LOGS/$1-$2x$3.toml"
    {
        echo "# generated by benches/gpu-session.sh from $src: grid axes at $2 x $3 steps${WINDOW_S:+, windows $WINDOW_S s}, npy only"
        awk -v na="$2" -v nf="$3" -v win="$WINDOW_S" '
            /^\[\[axis\]\]/ { ax = "" }
            /^\[/ && !/^\[\[axis\]\]/ { ax = "" }
            /^parameter *= *"excitation\.amplitude"/ { ax = "a" }
            /^parameter *= *"excitation\.frequency"/ { ax = "f" }
            ax == "a" && /^log_range.*steps *= *[0-9]+/ { sub(/steps *= *[0-9]+/, "steps = " na); a++ }
            ax == "f" && /^log_range.*steps *= *[0-9]+/ { sub(/steps *= *[0-9]+/, "steps = " nf); f++ }
            win != "" && /^(settle_time|measure_time) *=/ { sub(/= *[0-9.eE+-]+/, "= " win); w++ }
            /^formats *=/ { $0 = "formats = [\"npy\"]"; fm++ }
            { print }
            END { if (a != 1 || f != 1 || fm != 1 || (win != "" && w != 2)) { print "scale_map: axis/window/formats line not found exactly once" > "/dev/stderr"; exit 3 } }
        ' "$src"
    } >"$dst" || return 1
    # No `frfsweep check` here: the run validates the file itself, and at 1M variants check
    # alone takes 10-14 s and 0.7-1 GB (2-core VM), which the budget is better spent on.
    echo "$dst"
}

# ---- runs --------------------------------------------------------------------------------------
RUN_JSON=()      # one JSON object per run
CMP_JSON=()      # one per comparison
MD_ROWS=()       # markdown rows
declare -A LAST_S LAST_N PREV_S PREV_N CMP_TEXT

# mf_field FILE KEY: a top-level value of a pretty-printed manifest.json (two-space indent).
mf_field() { grep -m1 "^  \"$2\": " "$1" 2>/dev/null | sed -e 's/^[^:]*: //' -e 's/,$//' -e 's/^"//' -e 's/"$//'; }

# run_one MAP NA NF ENGINE TOML -> sets RUN_STATUS, RUN_DIR
run_one() {
    local map="$1" na="$2" nf="$3" engine="$4" toml="$5"
    local n=$((na * nf)) key="$1-$4" tag="$1-$((na * nf))-$4"
    local dir="$RUNS/$tag" log="$LOGS/$tag.log" tfile="$LOGS/$tag.time"
    local status="" wall="" rss="" rc="" batch_arg=() pred="" left
    RUN_DIR="$dir"
    left="$(calc "$BUDGET_S - $(elapsed) - ${CUDA_RESERVE_S:-0}")"
    if [ "$engine" = gpu ] && [ "$HAVE_GPU" = 0 ]; then
        status="skipped: no GPU adapter"
    elif [ "$engine" = cpu ] && [ "$n" -gt "$CPU_MAX_VARIANTS" ]; then
        status="skipped: CPU capped at $CPU_MAX_VARIANTS variants"
    else
        if [ -n "${PREV_S[$key]:-}" ]; then
            # Two sizes done: affine (a fixed cost plus a cost per variant, neither negative).
            pred="$(awk -v t1="${PREV_S[$key]}" -v n1="${PREV_N[$key]}" -v t2="${LAST_S[$key]}" -v n2="${LAST_N[$key]}" -v n="$n" \
                'BEGIN { s = (t2 - t1) / (n2 - n1); if (s < 0) s = 0; p = t2 + s * (n - n2); if (p < t2) p = t2; printf "%.3g", p }')"
        elif [ -n "${LAST_S[$key]:-}" ]; then
            # One size done: proportional to the variants (pessimistic where a fixed cost dominates).
            pred="$(calc "${LAST_S[$key]} * $n / ${LAST_N[$key]}")"
        fi
        if awk "BEGIN { exit !($left < 1 || (\"$pred\" != \"\" && ${pred:-0} > $left)) }"; then
            status="skipped: time budget"
        fi
    fi
    if [ -z "$status" ]; then
        [ "$engine" = gpu ] && [ -n "${GPU_BATCH_SIZE:-}" ] && batch_arg=(--batch-size "$GPU_BATCH_SIZE")
        [ "$engine" = cpu ] && [ -n "${CPU_BATCH_SIZE:-}" ] && batch_arg=(--batch-size "$CPU_BATCH_SIZE")
        local cmd=("$BIN" run "$toml" --engine "$engine" --out "$dir" "${batch_arg[@]}")
        [ "$TIMEV" = 1 ] && cmd=(/usr/bin/time -v -o "$tfile" "${cmd[@]}")
        [ "$HAVE_TIMEOUT" = 1 ] && cmd=(timeout -s KILL "$(awk "BEGIN { printf \"%d\", $left + 1 }")" "${cmd[@]}")
        rm -rf "$dir"
        say "$map $n variants, --engine $engine${pred:+ (predicted ${pred} s)}"
        echo "+ ${cmd[*]}" >"$log"
        local t0 t1
        t0="$(now)"
        "${cmd[@]}" >>"$log" 2>&1 </dev/null
        rc=$?
        t1="$(now)"
        wall="$(calc "$t1 - $t0")"
        if [ "$rc" -eq 0 ] && [ "$(mf_field "$dir/manifest.json" status)" = complete ]; then
            status=ok
            PREV_S[$key]="${LAST_S[$key]:-}"; PREV_N[$key]="${LAST_N[$key]:-}"
            LAST_S[$key]="$wall"; LAST_N[$key]="$n"
            [ -n "${PREV_S[$key]}" ] || unset "PREV_S[$key]"
        elif [ "$rc" -eq 137 ] && [ "$HAVE_TIMEOUT" = 1 ]; then
            status="skipped: time budget (killed after $wall s)"
        else
            status="failed (exit $rc; see logs/$tag.log)"
            FAILURES+=("$map $n --engine $engine: exit $rc")
            tail -5 "$log" >&2
        fi
        [ "$TIMEV" = 1 ] && rss="$(grep -m1 'Maximum resident set size' "$tfile" 2>/dev/null | awk '{ print $NF }')"
    fi
    RUN_STATUS="$status"
    local mf="$dir/manifest.json" ename="" vsteps="" rate="" integ="" total="" kern="" wrate="" bsize="${batch_arg[1]:-}"
    if [ "$status" = ok ]; then
        ename="$(mf_field "$mf" engine)"
        vsteps="$(mf_field "$mf" variant_steps)"
        rate="$(mf_field "$mf" variant_steps_per_second)"
        integ="$(mf_field "$mf" integrate_seconds)"
        total="$(mf_field "$mf" total_seconds)"
        kern="$(mf_field "$mf" gpu_kernel_seconds)"
        bsize="$(mf_field "$mf" batch_size)"
        wrate="$(calc "$vsteps / $wall")"
    fi
    RUN_JSON+=("$(printf '{"map": %s, "grid": [%d, %d], "variants": %d, "engine": %s, "engine_name": %s, "status": %s, "whole_process_s": %s, "integrate_s": %s, "manifest_total_s": %s, "variant_steps": %s, "variant_steps_per_s": %s, "whole_process_variant_steps_per_s": %s, "kernel_s": %s, "peak_rss_kib": %s, "batch_size": %s, "log": %s}' \
        "$(jstr "$map")" "$na" "$nf" "$n" "$(jstr "$engine")" "$( [ -n "$ename" ] && jstr "$ename" || echo null)" "$(jstr "$status")" \
        "$(jnum "$wall")" "$(jnum "$integ")" "$(jnum "$total")" "$(jnum "$vsteps")" "$(jnum "$rate")" "$(jnum "$wrate")" \
        "$(jnum "$kern")" "$(jnum "$rss")" "$(jnum "$bsize")" "$(jstr "logs/$tag.log")")")
    local fmt_rss="—"; [ -n "$rss" ] && fmt_rss="$(awk -v k="$rss" 'BEGIN { printf "%.1f MiB", k / 1024 }')"
    if [ "$status" = ok ]; then
        MD_ROWS+=("| $map | $n | $engine: $ename | $(printf '%.2f' "$wall") | $(printf '%.3g' "$rate") ($(printf '%.3g' "$wrate") whole process) | ${kern:-—} | $fmt_rss | @CMP:$map-$n-$engine@ |")
    else
        MD_ROWS+=("| $map | $n | $engine | — | — | — | — | $status |")
    fi
}

# compare_pair MAP N GPU_DIR CPU_DIR
compare_pair() {
    local map="$1" n="$2" log="$LOGS/compare-$1-$2.txt" rc verdict summary arrays
    "$BIN" compare "$3" "$4" --rtol "$COMPARE_RTOL" --atol "$COMPARE_ATOL" >"$log" 2>&1
    rc=$?
    # Array lines (frfsweep compare's table): name, kind, values, max |a-b|, max rel, median rel
    # ("-" when no value is compared), over, non-finite cells that differ, worst at; then the
    # verdict.
    arrays="$(awk -v bar="$PARITY_MEDIAN" '
        $1 ~ /\.npy$/ && NF >= 8 {
            nanmis = ($8 + 0 > 0) ? 1 : 0
            med = $6; mx = $5; ma = $4
            bad = (med ~ /inf|nan/ || (med != "-" && med + 0 > bar + 0) || nanmis) ? 1 : 0
            printf "%s{\"array\": \"%s\", \"kind\": \"%s\", \"values\": %d, \"max_abs\": %s, \"max_rel\": %s, \"median_rel\": %s, \"over_rtol\": %d, \"nonfinite_differing\": %d, \"median_pass\": %s}", sep, $1, $2, $3, (ma ~ /inf|nan|-/ ? "null" : ma), (mx ~ /inf|nan|^-$/ ? "null" : mx), (med ~ /inf|nan|^-$/ ? "null" : med), $7, $8, bad ? "false" : "true"
            sep = ", "
        }' "$log")"
    median_ok="$(awk -v bar="$PARITY_MEDIAN" '
        $1 ~ /\.npy$/ && NF >= 8 { if ($6 ~ /inf|nan/ || ($6 != "-" && $6 + 0 > bar + 0) || $8 + 0 > 0) f++ }
        /in one run only$|^shape differs/ { f++ }
        /^(PASS|FAIL):/ { seen = 1 }
        END { print (f || !seen) ? 0 : 1 }' "$log")"
    summary="$(awk '
        $1 ~ /\.npy$/ && NF >= 8 && $1 !~ /^axis_/ {
            if ($6 != "-" && ($6 + 0 > med || $6 ~ /inf|nan/)) med = $6 + 0
            if ($5 + 0 > mx || $5 ~ /inf|nan/) { mx = $5 + 0; where = $1 }
            over += $7
        }
        END { printf "worst median rel %.2g, max rel %.2g (%s), %d values over rtol", med, mx, where, over }' "$log")"
    local elementwise=false; [ "$rc" -eq 0 ] && elementwise=true
    if [ "$median_ok" = 1 ]; then verdict=pass; else verdict=fail; FAILURES+=("compare $map $n: median relative difference above $PARITY_MEDIAN, or arrays differ (logs/compare-$map-$n.txt)"); fi
    CMP_TEXT["$map-$n-gpu"]="$verdict: $summary"
    CMP_JSON+=("$(printf '{"map": %s, "variants": %d, "gpu_run": %s, "cpu_run": %s, "pass": %s, "rule": %s, "elementwise_pass": %s, "summary": %s, "arrays": [%s], "log": %s}' \
        "$(jstr "$map")" "$n" "$(jstr "runs/$(basename "$3")")" "$(jstr "runs/$(basename "$4")")" \
        "$([ "$verdict" = pass ] && echo true || echo false)" \
        "$(jstr "every array's median relative difference <= $PARITY_MEDIAN, no array missing, reshaped or NaN in one run only")" \
        "$elementwise" "$(jstr "$summary")" "$arrays" "$(jstr "logs/compare-$map-$n.txt")")")
    say "compare $map $n: $verdict ($summary; compare at rtol $COMPARE_RTOL: $([ "$rc" -eq 0 ] && echo PASS || echo FAIL))"
}

FIRST_BILINEAR_CPU=""
for size in $SIZES; do
    na="${size%x*}"; nf="${size#*x}"
    for map in $MAPS; do
        toml="$(scale_map "$map" "$na" "$nf")" || { FAILURES+=("$map $size: could not make the sweep file"); continue; }
        run_one "$map" "$na" "$nf" gpu "$toml"; gst="$RUN_STATUS"; gdir="$RUN_DIR"
        run_one "$map" "$na" "$nf" cpu "$toml"; cst="$RUN_STATUS"; cdir="$RUN_DIR"
        if [ "$map" = bench-bilinear-map ] && [ "$cst" = ok ] && [ -z "$FIRST_BILINEAR_CPU" ]; then FIRST_BILINEAR_CPU="$cdir"; fi
        if [ "$gst" = ok ] && [ "$cst" = ok ]; then
            compare_pair "$map" "$((na * nf))" "$gdir" "$cdir"
        elif [ "$gst" = ok ]; then
            CMP_TEXT["$map-$((na * nf))-gpu"]="no CPU run at this size ($cst)"
        fi
    done
done

# ---- the CUDA peer -----------------------------------------------------------------------------
CUDA_JSON=null
CUDA_MD=()
if [ "${NO_CUDA:-0}" = 1 ]; then
    CUDA_JSON='{"status": "skipped: NO_CUDA=1"}'
elif ! command -v python3 >/dev/null 2>&1; then
    CUDA_JSON='{"status": "skipped: no python3"}'
elif [ "$HAVE_CUPY" = 0 ]; then
    CUDA_JSON='{"status": "skipped: cupy not importable"}'
elif [ -z "$FIRST_BILINEAR_CPU" ]; then
    CUDA_JSON='{"status": "skipped: no CPU run of the bilinear map to check against"}'
else
    left="$(calc "$BUDGET_S - $(elapsed)")"
    grids="$(echo "$SIZES" | tr ' ' ',')"
    say "CUDA peer: benches/cuda_bilinear.py (checked against $(basename "$FIRST_BILINEAR_CPU"); $left s left)"
    cuda_cmd=(python3 benches/cuda_bilinear.py --run "$FIRST_BILINEAR_CPU" --grids "$grids" --budget "$left" --json "$LOGS/cuda.json")
    [ "$HAVE_TIMEOUT" = 1 ] && cuda_cmd=(timeout -s KILL "$(awk "BEGIN { printf \"%d\", $left + 5 }")" "${cuda_cmd[@]}")
    PYTHONUNBUFFERED=1 "${cuda_cmd[@]}" >"$LOGS/cuda.log" 2>&1
    crc=$?
    cat "$LOGS/cuda.log"
    if [ -s "$LOGS/cuda.json" ]; then CUDA_JSON="$(cat "$LOGS/cuda.json")"; else CUDA_JSON="$(printf '{"status": %s}' "$(jstr "failed (exit $crc; see logs/cuda.log)")")"; fi
    if [ "$crc" -ne 0 ]; then FAILURES+=("CUDA peer: exit $crc (logs/cuda.log)"); fi
    # Markdown rows from the log's size lines (the JSON is for machines; no JSON parser here).
    check_line="$(grep -m1 -E '^(PASS|FAIL): CUDA kernel' "$LOGS/cuda.log")"
    cuda_dev="$(grep -m1 '^device: ' "$LOGS/cuda.log" | sed -e 's/^device: //' -e 's/ (.*//')"
    while IFS= read -r l; do
        case "$l" in
            *"variants: kernel"*)
                v="$(echo "$l" | sed -E 's/^[0-9]+x[0-9]+ = ([0-9]+) variants.*/\1/')"
                best="$(echo "$l" | sed -E 's/.*best ([0-9.e+-]+) variant-steps.*/\1/')"
                ks="$(echo "$l" | sed -E 's/.*kernel ([^s]*) s, best.*/\1/')"
                CUDA_MD+=("| bench-bilinear-map | $v | CUDA kernel (CuPy, $cuda_dev), f32 | — | $best (kernel only) | $ks | — | ${check_line%%:*} (check at $(basename "$FIRST_BILINEAR_CPU" | sed 's/bench-bilinear-map-//')) |") ;;
            *skipped*)
                CUDA_MD+=("| bench-bilinear-map | ${l%%:*} | CUDA kernel (CuPy), f32 | — | — | — | — | ${l#*: } |") ;;
        esac
    done <"$LOGS/cuda.log"
fi

# ---- the report --------------------------------------------------------------------------------
ELAPSED="$(elapsed)"
RESULT=pass; [ "${#FAILURES[@]}" -gt 0 ] && RESULT=fail
join() { local IFS=","; echo "$*"; }
FAIL_JSON=(); for f in "${FAILURES[@]}"; do FAIL_JSON+=("$(jstr "$f")"); done
ADAPTER_JSON=(); for a in "${ADAPTERS[@]}"; do ADAPTER_JSON+=("$(jstr "$a")"); done
SIZES_JSON=(); for s in $SIZES; do SIZES_JSON+=("[${s%x*}, ${s#*x}]"); done
GIT_COMMIT="$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || true)"
DURATION_NOTE="100,000 RK4 steps per variant (the bench maps as committed)"
[ -n "$WINDOW_S" ] && DURATION_NOTE="QUICK: settle_time and measure_time $WINDOW_S s each (10,000 RK4 steps per variant), not the bench maps' 12.5 s"
{
    echo "{"
    echo "  \"schema\": \"frfsweep gpu-session 1\","
    echo "  \"date\": $(jstr "$(date -u +%Y-%m-%dT%H:%M:%SZ)"),"
    echo "  \"quick\": $([ "$QUICK" = 1 ] && echo true || echo false),"
    echo "  \"result\": \"$RESULT\","
    echo "  \"failures\": [$(join "${FAIL_JSON[@]}")],"
    echo "  \"elapsed_s\": $(jnum "$ELAPSED"),"
    echo "  \"budget_s\": $(jnum "$BUDGET_S"),"
    echo "  \"host\": {\"cpus\": $(jnum "$NPROC"), \"cpu_model\": $(jstr "$CPU_MODEL"), \"kernel\": $(jstr "$(uname -sr)")},"
    echo "  \"binary\": {\"path\": $(jstr "$BIN"), \"bytes\": $(jnum "$(wc -c <"$BIN" | tr -d ' ')"), \"version\": $(jstr "$("$BIN" --version 2>/dev/null)"), \"git_commit\": $( [ -n "$GIT_COMMIT" ] && jstr "$GIT_COMMIT" || echo null)},"
    echo "  \"adapters\": [$(join "${ADAPTER_JSON[@]}")],"
    echo "  \"devices_log\": \"logs/devices.txt\","
    echo "  \"sizes\": [$(join "${SIZES_JSON[@]}")],"
    echo "  \"duration\": $(jstr "$DURATION_NOTE"),"
    echo "  \"cpu_max_variants\": $CPU_MAX_VARIANTS,"
    echo "  \"tolerance\": {\"parity_median_rel\": $PARITY_MEDIAN, \"compare_rtol\": $COMPARE_RTOL, \"compare_atol\": $COMPARE_ATOL, \"note\": \"GPU f32 against CPU f64; a comparison passes on the medians; compare's element-wise verdict is recorded, not enforced\"},"
    echo "  \"runs\": ["
    for i in "${!RUN_JSON[@]}"; do printf '    %s%s\n' "${RUN_JSON[$i]}" "$([ "$i" -lt $((${#RUN_JSON[@]} - 1)) ] && echo ,)"; done
    echo "  ],"
    echo "  \"comparisons\": ["
    for i in "${!CMP_JSON[@]}"; do printf '    %s%s\n' "${CMP_JSON[$i]}" "$([ "$i" -lt $((${#CMP_JSON[@]} - 1)) ] && echo ,)"; done
    echo "  ],"
    echo "  \"cuda_peer\": $CUDA_JSON"
    echo "}"
} >"$OUTDIR/gpu-session.json"

{
    echo "# frfsweep GPU session ($(date -u +%Y-%m-%dT%H:%M:%SZ))"
    echo
    echo "- adapter: ${ADAPTERS[0]:-none}"
    echo "- host: $NPROC CPUs, $CPU_MODEL; binary $(basename "$BIN") ($(wc -c <"$BIN" | tr -d ' ') bytes${GIT_COMMIT:+, $GIT_COMMIT})"
    echo "- $DURATION_NOTE; CPU engine up to $CPU_MAX_VARIANTS variants; budget $BUDGET_S s, took $(printf '%.0f' "$ELAPSED") s"
    echo "- variant-steps/s: the manifest's (over the integration) and, in brackets, over the whole process; kernel s: the manifest's gpu_kernel_seconds where it has one"
    echo "- compare: GPU (f32) against CPU (f64) at the same size; pass = every array's median relative difference <= $PARITY_MEDIAN"
    echo "- result: **$RESULT**$([ "${#FAILURES[@]}" -gt 0 ] && printf ' (%s)' "$(IFS=';'; echo "${FAILURES[*]}")")"
    echo
    echo "| map | variants | engine | whole process (s) | variant-steps/s | kernel (s) | peak RSS | compare |"
    echo "|---|---:|---|---:|---:|---:|---:|---|"
    for r in "${MD_ROWS[@]}"; do
        if [[ "$r" =~ @CMP:([^@]*)@ ]]; then
            k="${BASH_REMATCH[1]}"
            if [[ "$k" == *-gpu ]]; then c="${CMP_TEXT[$k]:-—}"; else c="(reference)"; fi
            r="${r/@CMP:$k@/$c}"
        fi
        echo "$r"
    done
    for r in "${CUDA_MD[@]}"; do echo "$r"; done
    [ "${#CUDA_MD[@]}" -eq 0 ] && echo && echo "CUDA peer: $(printf '%s' "$CUDA_JSON" | sed -n 's/.*"status": "\([^"]*\)".*/\1/p' | head -1)"
} >"$OUTDIR/gpu-session.md"

say "wrote $OUTDIR/gpu-session.json and gpu-session.md: $RESULT"
if [ "$RESULT" != pass ]; then
    printf 'gpu-session: FAIL: %s\n' "${FAILURES[@]}" >&2
    exit 1
fi
