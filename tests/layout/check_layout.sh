#!/usr/bin/env bash
# The shape the project keeps (docs/architecture.md), checked on the built tree:
#   1. libh2rat.so exports its public API only: nothing of h2rat::nn, io, text or onednn;
#   2. no app includes an engine-internal header (apps see include/h2rat/ and apps/common/ only);
#   3. one `enum class AbnormalType` in the tree (the public one);
#   4. no code comment cites an issue number (the code outlives the tracker).
#
#   check_layout.sh SOURCE_DIR LIBH2RAT_SO
set -uo pipefail
src=$1
lib=$2
failed=0
fail() { echo "check_layout: FAIL: $*"; failed=1; }

if ! command -v nm >/dev/null; then fail "nm not found (binutils)"; fi
leaked=$(nm -DC --defined-only "$lib" | grep -E 'h2rat::(nn|io|text|onednn)::' | head -20)
[ -z "$leaked" ] || fail "libh2rat exports internals:"$'\n'"$leaked"
exported=$(nm -DC --defined-only "$lib" | grep -c ' h2rat::' || true)
[ "$exported" -gt 0 ] || fail "libh2rat exports no h2rat:: symbol at all (is $lib the library?)"

internal=$(grep -rnE '#include +"(api|io|nn|text|vision)/' "$src/apps" | head -20)
[ -z "$internal" ] || fail "apps include engine internals:"$'\n'"$internal"

enums=$(grep -rn --include='*.h' --include='*.cpp' -E 'enum +class +AbnormalType\b' "$src/include" "$src/src" "$src/apps" \
        "$src/tests" "$src/bench" "$src/fuzz" 2>/dev/null)
[ "$(printf '%s\n' "$enums" | grep -c .)" -eq 1 ] || fail "expected one enum class AbnormalType, found:"$'\n'"$enums"

issues=$(grep -rniE --include='*.h' --include='*.cpp' --include='*.py' --include='*.sh' --include='*.cmake' \
         --include='CMakeLists.txt' '(#|//|""").*\bissues? ?#?[0-9]+' "$src/include" "$src/src" "$src/apps" "$src/tests" \
         "$src/bench" "$src/fuzz" "$src/tools" "$src/cmake" "$src/models" "$src/CMakeLists.txt" 2>/dev/null | head -20)
[ -z "$issues" ] || fail "comments cite issue numbers:"$'\n'"$issues"

[ $failed -eq 0 ] && echo "check_layout: ok ($exported exported h2rat:: symbols)"
exit $failed
