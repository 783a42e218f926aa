#!/usr/bin/env bash
# tests/kernel/gpu-compile.sh — every kernel program compiled for two GPU
# targets by clang's OpenCL C 1.2 front end (the clang PoCL depends on):
# NVIDIA PTX (nvptx64-nvidia-nvcl) and AMD GCN (amdgcn-amd-amdhsa, gfx900).
# PoCL runs the kernels on the CPU here; this checks that the same sources,
# with the options the runtime passes (host/cl/device_scene.c), also build
# for GPUs: no diagnostic with -Werror (CPU-only builtins stay behind their
# guards, kernels/features.h), and no sgrt_ function left declared but not
# defined once the target's optimiser has made its inlining choices (a plain
# C99 `inline` helper that the compiler keeps as a call fails to link on a
# GPU; kernels/features.h), and no double-precision value (GPUs run it at a
# fraction of the float rate, some not at all). Nothing runs: a GPU run needs
# a GPU.
#
#   tests/kernel/gpu-compile.sh CLANG SOURCE_DIR            the check (CTest)
#   tests/kernel/gpu-compile.sh CLANG SOURCE_DIR --report   resource table
#   SGRT_GPU_ACCELS="7" tests/kernel/gpu-compile.sh ...    only these ids
#
# Check: every structure id (0 .. SGRT_ACCEL_COUNT - 1 of layout.h: brute
# force .. kD-tree, then the variants beyond the study) with no feature bit
# at stack depth 24, with SGRT_FEATURE_TRI_ORDER at 32 and with every bit
# (SGRT_FEATURE_*, include/sgrt/layout.h) at 64 (the generic build's), for
# both targets (SGRT_TEST_TIER=full, .ci/run: 6 programs a structure, front and back
# end). The default tier compiles every structure once per target: for PTX
# with every bit, front and back end; for GCN with none, the front end and
# optimiser (the diagnostics, the undefined sgrt_ functions and the doubles
# are seen there), and the back end for the kD-tree only (a traversal stack;
# gfx900's back end takes 12 to 40 s a program, most of the full tier's
# time); the OpenCL builtins linked from libclc (SGRT_LIBCLC_DIR,
# default /usr/lib/clc; Debian's libclc-15, which scripts/test.sh installs)
# when it is there, as a driver links them, else left unlinked. Exit 0: all
# built without a diagnostic, an undefined sgrt_ function or a double; 1: one
# failed (each is listed with the compiler's output); 77: this clang lacks a
# GPU target (CTest reports a skip).
#
# --report (docs/experiments.md "Kernels for GPU targets"; needs libclc): per
# structure and kernel the compiler's resource figures:
# amdgcn gfx900 vector registers, scratch bytes per work-item and occupancy
# (waves per SIMD) from the assembly; for PTX, where ptxas (CUDA) is on
# PATH, sm_90 registers, stack frame and spill bytes (clang 15 emits PTX for
# sm_80 at most; ptxas compiles it for sm_90). Features: SGRT_FEATURE_TRI_ORDER
# for the structures that upload leaf-ordered triangles (LSG, LSG-SAH,
# BVH), none otherwise; stack depth 32. Figures of the compilers' output,
# not measurements of a run.
set -euo pipefail
usage="usage: gpu-compile.sh CLANG SOURCE_DIR [--report]"
clang="${1:?$usage}"
src="${2:?$usage}"
mode="${3:-check}"
nv_target="nvptx64-nvidia-nvcl"
amd_target="amdgcn-amd-amdhsa -mcpu=gfx900 -nogpulib"

if ! command -v "$clang" >/dev/null 2>&1; then
    echo "gpu-compile: no clang at '$clang': skipped" >&2
    exit 77
fi
have="$("$clang" --print-targets 2>/dev/null || true)"
for t in nvptx64 amdgcn; do
    if ! grep -q "^ *$t " <<<"$have"; then
        echo "gpu-compile: $clang has no $t target: skipped" >&2
        exit 77
    fi
done

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export clang src work nv_target amd_target
# every device structure: ids 0 .. SGRT_ACCEL_COUNT - 1 of layout.h
accel_count=$(sed -n 's/^#define SGRT_ACCEL_COUNT \([0-9]*\)u.*/\1/p' "$src/include/sgrt/layout.h")
[ -n "$accel_count" ] || { echo "gpu-compile: no SGRT_ACCEL_COUNT in $src/include/sgrt/layout.h" >&2; exit 2; }
accel_ids=$(seq 0 $((accel_count - 1)))
# SGRT_GPU_ACCELS="7 8": only these ids (a check of one structure's kernels)
accel_ids="${SGRT_GPU_ACCELS:-$accel_ids}"

# The ILSG (SGRT_ACCEL_ILSG) and the ILSG-Q (SGRT_ACCEL_ILSG_Q) read their
# leaf size and class count from build options (host/accel/ilsg.c:
# accel->defines); the defaults' values.
ilsg_id=$(sed -n 's/^#define SGRT_ACCEL_ILSG \([0-9]*\)u.*/\1/p' "$src/include/sgrt/layout.h")
ilsgq_id=$(sed -n 's/^#define SGRT_ACCEL_ILSG_Q \([0-9]*\)u.*/\1/p' "$src/include/sgrt/layout.h")
ilsg_defs="-DSGRT_ILSG_LEAF=8u -DSGRT_ILSG_CLASSES=4u"
# is_ilsg ID: the structure takes ilsg_defs
is_ilsg() { [ "$1" = "$ilsg_id" ] || [ "$1" = "$ilsgq_id" ]; }

# build_one TARGET(nv|amd) ACCEL MASK STACK [EXTRA...]: IR and assembly of
# one program; writes $tag.fail with the reason when it does not build clean.
# TARGET nv-ir or amd-ir: the IR only (front end and optimiser, no back end).
build_one() {
    local t=$1 accel=$2 mask=$3 stack=$4 stage=asm
    shift 4
    case $t in *-ir) stage=ir t=${t%-ir} ;; esac
    local tag="${t}_a${accel}_f${mask}_s${stack}" target
    if [ "$t" = nv ]; then target="$nv_target"; else target="$amd_target"; fi
    local opts=(-x cl -cl-std=CL1.2 -Xclang -finclude-default-header -O2 -Werror -I"$src/kernels"
        -I"$src/include" -DSGRT_FEATURES="${mask}u" -DSGRT_ACCEL="${accel}u" -DSGRT_STACK_SIZE="$stack" "$@")
    local what="${t/nv/nvptx64}"
    what="${what/amd/amdgcn} accel $accel features $mask stack $stack"
    # shellcheck disable=SC2086
    if ! "$clang" -target $target "${opts[@]}" -S -emit-llvm -o "$work/$tag.ll" "$src/kernels/sgrt.cl" \
        >"$work/$tag.log" 2>&1 || [ -s "$work/$tag.log" ]; then
        echo "FAIL $what: the front end" >"$work/$tag.fail"
        return 0
    fi
    if grep -q '^declare .*@sgrt_' "$work/$tag.ll"; then
        {
            echo "FAIL $what: sgrt_ functions declared but not defined (a call the program cannot link):"
            grep '^declare .*@sgrt_' "$work/$tag.ll" | sed 's/(.*//'
        } >"$work/$tag.fail"
        return 0
    fi
    # Both targets support cl_khr_fp64, so an unsuffixed literal (1.0) or a
    # double variable compiles to double arithmetic: 1/2 to 1/64 of the float
    # rate on GPUs, absent on devices without fp64. The kernels use none.
    if grep -q -E '\bdouble\b' "$work/$tag.ll"; then
        {
            echo "FAIL $what: double-precision values in the program (a literal without f?):"
            grep -E '\bdouble\b' "$work/$tag.ll" | head -5
        } >"$work/$tag.fail"
        return 0
    fi
    [ "$stage" = ir ] && return 0
    # shellcheck disable=SC2086
    if ! "$clang" -target $target "${opts[@]}" -S -o "$work/$tag.s" "$src/kernels/sgrt.cl" \
        >"$work/$tag.log" 2>&1 || [ -s "$work/$tag.log" ]; then
        echo "FAIL $what: the back end" >"$work/$tag.fail"
    fi
}
export -f build_one

# run_jobs: build every line of $work/jobs; lists each failure with the
# compiler's output and returns 1 when there was one.
run_jobs() {
    xargs -P "$(nproc)" -L 1 bash -c 'build_one "$@"' _ <"$work/jobs"
    local f status=0
    for f in "$work"/*.fail; do
        [ -e "$f" ] || continue
        status=1
        cat "$f"
        sed 's/^/    /' "${f%.fail}.log" | head -20
    done
    return "$status"
}

clc="${SGRT_LIBCLC_DIR:-/usr/lib/clc}"
nv_clc="-Xclang -mlink-builtin-bitcode -Xclang $clc/nvptx64--nvidiacl.bc -Wno-linker-warnings"
amd_clc="-Xclang -mlink-builtin-bitcode -Xclang $clc/amdgcn--amdhsa.bc -Wno-linker-warnings"
have_clc=0
[ -r "$clc/nvptx64--nvidiacl.bc" ] && [ -r "$clc/amdgcn--amdhsa.bc" ] && have_clc=1

if [ "$mode" = check ]; then
    # With libclc the builtins are linked as a driver links them, and the
    # inliner decides on the program's real sizes (the unlinked build kept
    # other calls: sgrt_sample_cosine only showed up linked).
    nv_x="" amd_x="" with="builtins unlinked (no libclc)"
    if [ "$have_clc" -eq 1 ]; then
        nv_x="$nv_clc" amd_x="$amd_clc" with="libclc builtins linked"
    fi
    full=0
    [ "${SGRT_TEST_TIER:-}" = full ] && full=1
    for t in nv amd; do
        x="$nv_x"
        [ "$t" = amd ] && x="$amd_x"
        for accel in $accel_ids; do
            # the ILSG's shape constants come with its build options (accel->defines)
            xa="$x"
            is_ilsg "$accel" && xa="$ilsg_defs${x:+ $x}"
            # no trailing blank: xargs -L would join the next line to it
            if [ "$full" -eq 1 ]; then
                echo "$t $accel 0x0 24${xa:+ $xa}"
                echo "$t $accel 0x80 32${xa:+ $xa}"
                echo "$t $accel 0xff 64${xa:+ $xa}"
            elif [ "$t" = nv ]; then
                echo "$t $accel 0xff 64${xa:+ $xa}"
            elif [ "$accel" = 6 ]; then
                echo "$t $accel 0x0 24${xa:+ $xa}"
            else
                echo "$t-ir $accel 0x0 24${xa:+ $xa}"
            fi
        done
    done >"$work/jobs"
    run_jobs || exit 1
    tier="full tier"
    [ "$full" -eq 1 ] ||
        tier="default tier: $(grep -c -- '-ir ' "$work/jobs") of them without the back end (SGRT_TEST_TIER=full: $((6 * $(echo "$accel_ids" | wc -w))), all of it)"
    echo "gpu-compile: $(wc -l <"$work/jobs") programs built for nvptx64 and amdgcn (gfx900)," \
        "$with, without a diagnostic, an undefined sgrt_ function or a double; $tier"
    exit 0
fi

if [ "$mode" != --report ]; then
    echo "$usage" >&2
    exit 2
fi
if [ "$have_clc" -eq 0 ]; then
    echo "gpu-compile: --report needs libclc's $clc/nvptx64--nvidiacl.bc and amdgcn--amdhsa.bc" \
        "(apt-get install libclc-15)" >&2
    exit 2
fi
names=(brute sg sg-sah lsg lsg-sah bvh kd sg-sah-b ilsg ilsg-q)
# The feature mask a structure's programs get in the report: leaf-ordered
# triangles for LSG, LSG-SAH, BVH, ILSG and ILSG-Q (host/accel/accel.c), none otherwise.
report_mask() {
    case $1 in 3 | 4 | 5 | "$ilsg_id" | "$ilsgq_id") echo 0x80 ;; *) echo 0x0 ;; esac
}
for accel in $accel_ids; do
    xa=""
    is_ilsg "$accel" && xa="$ilsg_defs "
    echo "nv $accel $(report_mask "$accel") 32 $xa-march=sm_80 $nv_clc"
    echo "amd $accel $(report_mask "$accel") 32 $xa$amd_clc"
done >"$work/jobs"
run_jobs || exit 1
have_ptxas=0
command -v ptxas >/dev/null 2>&1 && have_ptxas=1
printf '| structure | kernel | gfx900 VGPRs | gfx900 scratch B | gfx900 waves/SIMD |'
[ "$have_ptxas" -eq 1 ] && printf ' sm_90 registers | sm_90 stack B | sm_90 spill stores B |'
printf '\n|---|---|---|---|---|'
[ "$have_ptxas" -eq 1 ] && printf -- '---|---|---|'
printf '\n'
for accel in $accel_ids; do
    mask=$(report_mask "$accel")
    amd="$work/amd_a${accel}_f${mask}_s32.s"
    nv="$work/nv_a${accel}_f${mask}_s32.s"
    if [ "$have_ptxas" -eq 1 ] && ! ptxas -v --gpu-name sm_90 "$nv" -o "$work/nv.cubin" >"$work/ptxas.txt" 2>&1; then
        echo "gpu-compile: ptxas failed on ${names[$accel]}'s PTX:" >&2
        sed 's/^/    /' "$work/ptxas.txt" | head -20 >&2
        exit 1
    fi
    for kernel in sgrt_trace sgrt_trace_packet sgrt_raycast sgrt_pathtrace; do
        row=$(awk -v k="$kernel" '
            /^\t\.amdhsa_kernel / { cur = $2 }
            cur == k && /^; NumVgprs:/ { v = $3 }
            cur == k && /^; ScratchSize:/ { s = $3 }
            cur == k && /^; Occupancy:/ { o = $3; cur = "" }
            END { printf "%s | %s | %s", v, s, o }' "$amd")
        printf '| %s | %s | %s |' "${names[$accel]}" "$kernel" "$row"
        if [ "$have_ptxas" -eq 1 ]; then
            awk -v k="$kernel" '
                /Compiling entry function/ { cur = ($0 ~ "\047" k "\047") }
                cur && /bytes stack frame/ { st = $1; sp = $5 }
                cur && /Used [0-9]+ registers/ { r = $5; cur = 0 }
                END { printf " %s | %s | %s |", r, st, sp }' "$work/ptxas.txt"
        fi
        printf '\n'
    done
done
