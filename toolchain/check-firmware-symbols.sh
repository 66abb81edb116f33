#!/usr/bin/env bash
# Firmware symbol check: inspects a static library (or object files) with nm and fails when
# any object in it defines or references a symbol that firmware code must not use:
#   heap        malloc/calloc/realloc/free/aligned allocators, operator new/delete,
#               std::string (always allocates)
#   exceptions  __cxa_throw, __cxa_allocate_exception, __cxa_begin_catch, __gxx_personality,
#               _Unwind_Resume, libstdc++'s std::__throw_* helpers (what std::vector & co.
#               call even under -fno-exceptions)
#   rtti        typeinfo objects and names (_ZTI*, _ZTS*), __dynamic_cast
#   io          stdio (printf family, puts, fopen, fwrite, stdout/stderr, _IO_*), iostream
#               (std::cout/cerr, std::ios_base, std::ostream/istream)
#   clock       clock_gettime, gettimeofday, time(), std::chrono clocks (time comes from hal/)
#
# Usage: check-firmware-symbols.sh [--expect CATEGORY[,CATEGORY...]] NM LIBRARY...
#   without --expect: exit 0 when clean, 1 when a forbidden symbol is found (each one listed
#                     with its object file and demangled name).
#   with --expect:    the inverted check used to prove this script can fail: exit 0 only when
#                     violations of every listed category are found, 1 otherwise.
#   exit 2 on a usage error or when nm fails (never mistaken for a clean library).
set -euo pipefail

usage() {
  echo "usage: $0 [--expect CATEGORY[,CATEGORY...]] NM LIBRARY..." >&2
  exit 2
}

expect=""
if [[ "${1:-}" == "--expect" ]]; then
  [[ $# -ge 2 ]] || usage
  expect="$2"
  shift 2
fi
[[ $# -ge 2 ]] || usage
nm_tool="$1"
shift

# Category <TAB> extended regex over the mangled symbol name (whole name).
rules=$(cat <<'EOF'
heap	(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|pvalloc|strdup|strndup)
heap	_Z(nw|na|dl|da)[a-zA-Z_0-9]*
heap	_ZN[K]?St7__cxx1112basic_string.*|_ZNSs.*|_ZNKSs.*
exceptions	__cxa_(throw|rethrow|allocate_exception|free_exception|begin_catch|end_catch|call_unexpected|bad_cast|bad_typeid)
exceptions	__gxx_personality_[a-z0-9]+|_Unwind_Resume|_Unwind_RaiseException
exceptions	_ZSt[0-9]+__throw_[a-z_]+.*
rtti	_ZTI.*|_ZTS.*|__dynamic_cast
io	(printf|fprintf|sprintf|snprintf|vprintf|vfprintf|vsprintf|vsnprintf|dprintf|puts|fputs|putchar|fputc|putc|fopen|fopen64|fdopen|freopen|fclose|fwrite|fread|fflush|fgets|fgetc|getchar|scanf|fscanf|sscanf|perror|stdin|stdout|stderr)
io	__(printf|fprintf|sprintf|snprintf|vfprintf|vsnprintf|vsprintf)_chk|_IO_.*
io	_ZSt4(cout|cerr|clog|cin)|_ZSt5(wcout|wcerr|wclog|wcin)|_ZNSt8ios_base.*|_ZNKSt8ios_base.*|_ZNS[oi].*|_ZNKS[oi].*|_ZSt16__ostream_insert.*|_ZSt4endl.*|_ZNSt8ios_base4Init.*
clock	(clock_gettime|gettimeofday|time|clock|clock_nanosleep|nanosleep|usleep|sleep)
clock	_ZNSt6chrono[0-9_A-Za-z]*(steady|system|high_resolution)_clock3now.*
EOF
)

# All symbols (defined and undefined) of every object: "archive[object]: name type ...".
if ! listing=$("${nm_tool}" -A -P "$@" 2>&1); then
  echo "check-firmware-symbols: '${nm_tool} -A -P $*' failed:" >&2
  echo "${listing}" >&2
  exit 2
fi

demangle() {
  if command -v c++filt >/dev/null 2>&1; then c++filt "$1"; else echo "$1"; fi
}

# One line per hit: category, object, defines|references, mangled name (symbol version cut).
hits=$(awk -v rules="${rules}" '
  BEGIN {
    n = split(rules, lines, "\n")
    for (i = 1; i <= n; i++) {
      split(lines[i], f, "\t"); cat[i] = f[1]; re[i] = "^(" f[2] ")$"
    }
  }
  NF >= 3 {
    where = $1; sub(/:$/, "", where)
    name = $2; sub(/@.*/, "", name)
    for (i = 1; i <= n; i++)
      if (name ~ re[i]) { print cat[i] "\t" where "\t" ($3 == "U" ? "references" : "defines") "\t" name; break }
  }' <<< "${listing}")

found_categories=" "
violations=0
while IFS=$'\t' read -r category where kind name; do
  [[ -n "${category:-}" ]] || continue
  violations=$((violations + 1))
  found_categories+="${category} "
  printf 'FORBIDDEN %-10s %s %s %s  (%s)\n' "${category}" "${where}" "${kind}" "${name}" \
    "$(demangle "${name}")"
done <<< "${hits}"

if [[ -n "${expect}" ]]; then
  missing=""
  IFS=',' read -r -a wanted <<< "${expect}"
  for c in "${wanted[@]}"; do
    [[ "${found_categories}" == *" ${c} "* ]] || missing+=" ${c}"
  done
  if [[ -n "${missing}" ]]; then
    echo "check-firmware-symbols: EXPECTED violations not found:${missing} (in $*)"
    exit 1
  fi
  echo "check-firmware-symbols: expected violations found (${expect}): the check can fail"
  exit 0
fi

if [[ ${violations} -gt 0 ]]; then
  echo "check-firmware-symbols: FAIL: ${violations} forbidden symbol(s) in $*"
  echo "  Firmware must not allocate, throw, use RTTI, do I/O or read clocks (see README.md)."
  exit 1
fi
echo "check-firmware-symbols: OK: no forbidden symbols in $*"
