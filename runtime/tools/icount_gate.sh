#!/usr/bin/env bash
# Instruction-count gate of the runtime's hot paths (docs/runtime-speed.md).
#
#   runtime/tools/icount_gate.sh          # check: fail if a count exceeds its budget
#   runtime/tools/icount_gate.sh record   # rewrite the budget: measured counts + 10%
#
# Builds runtime/examples/icount.rs in release, runs it under callgrind once per hot path
# (eval, pdf, sample on luts/default/blonde.flut, 1000 calls each), counting only the
# instructions executed inside that path's loop (--toggle-collect), and compares the
# instructions per call with runtime/tools/icount_budget.txt. Instruction counts do not
# depend on the machine's load or clock, so the gate holds on any x86-64 machine with
# valgrind; the 10% headroom absorbs compiler-version differences. It also counts the f32
# Chiang 2016 reference of the benchmarks (benches/reference/chiang16.rs) and prints the
# instruction ratios reference / table (not gated).
set -euo pipefail
cd "$(dirname "$0")/../.."
mode="${1:-check}"
budget=runtime/tools/icount_budget.txt
table=luts/default/blonde.flut
calls=1000
command -v valgrind >/dev/null || { echo "icount gate: valgrind is not installed" >&2; exit 2; }
cargo build --release --quiet -p fiberlut --example icount
bin="${CARGO_TARGET_DIR:-target}/release/examples/icount"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A measured
for f in eval pdf sample eval_batch ref_eval ref_sample; do
  valgrind --tool=callgrind --callgrind-out-file="$tmp/$f.out" --collect-atstart=no \
    --toggle-collect="*::icount_$f" "$bin" "$table" >"$tmp/$f.log" 2>&1 \
    || { cat "$tmp/$f.log" >&2; exit 2; }
  ir=$(awk '/^(summary|totals):/ {print $2; exit}' "$tmp/$f.out")
  [ -n "$ir" ] && [ "$ir" -gt 0 ] || { echo "icount gate: no count for $f" >&2; exit 2; }
  measured[$f]=$((ir / calls))
done
if [ "$mode" = record ]; then
  {
    echo "# Instructions per call (callgrind Ir) budget: measured + 10%; written by"
    echo "# runtime/tools/icount_gate.sh record. Measured: ${measured[eval]} ${measured[pdf]} ${measured[sample]}"
    for f in eval pdf sample; do echo "$f $(( measured[$f] * 11 / 10 ))"; done
  } >"$budget"
  cat "$budget"
  exit 0
fi
status=0
for f in eval pdf sample; do
  b=$(awk -v f="$f" '$1 == f {print $2}' "$budget")
  [ -n "$b" ] || { echo "icount gate: no budget for $f in $budget" >&2; exit 2; }
  if [ "${measured[$f]}" -gt "$b" ]; then
    echo "icount gate: $f ${measured[$f]} instructions/call exceeds the budget $b" >&2
    status=1
  else
    echo "icount gate: $f ${measured[$f]} instructions/call (budget $b)"
  fi
done
echo "icount ratio (reference eval / table): eval $(awk -v a="${measured[ref_eval]}" -v b="${measured[eval]}" 'BEGIN{printf "%.2f", a/b}')x, pdf $(awk -v a="${measured[ref_eval]}" -v b="${measured[pdf]}" 'BEGIN{printf "%.2f", a/b}')x; (reference sample / table sample) $(awk -v a="${measured[ref_sample]}" -v b="${measured[sample]}" 'BEGIN{printf "%.2f", a/b}')x (reference: eval ${measured[ref_eval]}, sample ${measured[ref_sample]} instructions/call; eval_batch ${measured[eval_batch]} per entry)"
exit $status
