#!/usr/bin/env bash
# Fast check, without docker, that docker/Dockerfile's build stage is given
# everything the CMake build reads: the image build failed once because the
# Dockerfile did not copy tasks/ after the top-level CMakeLists.txt gained
# add_subdirectory(tasks), and only the slow end-to-end test
# (tests/docker/compose_test.sh) could notice. Run by ctest (DockerBuildContext):
#
#   tests/docker/build_context_test.sh [SOURCE_DIR]    # default: this checkout
#
# (Another revision's tree: `git archive REV | tar -x -C DIR`, then give DIR.)
#
# What the build reads, from the top-level CMakeLists.txt: the file itself,
# CMakePresets.json when there is one, every add_subdirectory(DIR), every
# include(FILE) of a project file, and every top-level path written as
# ${CMAKE_SOURCE_DIR}/..., ${PROJECT_SOURCE_DIR}/... or
# ${CMAKE_CURRENT_SOURCE_DIR}/.... One of these inside `if(VAR)` is not needed
# when the Dockerfile's cmake line sets -DVAR=OFF (tests/, bench/); any other
# condition counts as needed. Each needed path must
#   1. exist,
#   2. be copied to the same place by a COPY of the stage that runs cmake
#      (`COPY tasks/ tasks/`: a folder copied to ./ would lose its name), and
#   3. be in the build context: neither it nor any tracked file under it
#      excluded by .dockerignore (the last matching pattern wins, `!` keeps).
# Also, every COPY from the context, in any stage, must name a path that is in
# it (configs/ for the runtime stage). Not followed: paths that the folders'
# own CMakeLists.txt read elsewhere in the tree (today only web/, and only with
# SINEW_REPORT, which the image turns off; worker/ reads master/cmake/).
set -euo pipefail

dir="${1:-$(dirname "$0")/../..}"
[ -d "$dir" ] || { echo "build_context_test: no such folder: $dir" >&2; exit 2; }
src="$(cd "$dir" && pwd)"
dockerfile="$src/docker/Dockerfile"
ignore="$src/.dockerignore"
top="$src/CMakeLists.txt"
for f in "$dockerfile" "$top"; do
  [ -r "$f" ] || { echo "build_context_test: cannot read $f" >&2; exit 2; }
done

# --- the Dockerfile: one instruction per line, continuations joined, each
# prefixed with its stage's number -------------------------------------------
instructions="$(awk '
  /^[[:space:]]*#/ { next }
  { line = line $0 }
  /\\[[:space:]]*$/ { sub(/\\[[:space:]]*$/, " ", line); next }
  line ~ /^[[:space:]]*$/ { line = ""; next }
  { sub(/^[[:space:]]+/, "", line)
    if (toupper(line) ~ /^FROM[[:space:]]/) stage++
    print stage + 0 "\t" line
    line = "" }
' "$dockerfile")"

# The stage that configures the build, and the -DVAR=VALUE its cmake gets.
build_stage="$(awk -F'\t' 'toupper($2) ~ /^RUN[[:space:]]/ && $2 ~ /cmake[^|&;]* -S/ { print $1; exit }' <<<"$instructions")"
[ -n "$build_stage" ] || { echo "build_context_test: no RUN ... cmake -S ... in $dockerfile" >&2; exit 2; }
cmake_defines="$(awk -F'\t' -v s="$build_stage" '$1 == s && toupper($2) ~ /^RUN[[:space:]]/ && $2 ~ /cmake[^|&;]* -S/' <<<"$instructions" |
  grep -oE -- '-D[A-Za-z_][A-Za-z0-9_]*(:[A-Z]+)?=[^[:space:]]*' | sed -E 's/^-D//; s/:[A-Z]+=/=/' || true)"

# COPY instructions from the build context (not --from=another stage), as
# "STAGE<TAB>DEST<TAB>SOURCE" with ./ and trailing / dropped ("." = the
# context's root, or WORKDIR itself).
norm() { local p="${1#./}"; p="${p%/}"; printf '%s' "${p:-.}"; }
copies=""
while IFS=$'\t' read -r stage line; do
  read -ra words <<<"$line"
  [ ${#words[@]} -gt 0 ] || continue
  [ "$(tr '[:lower:]' '[:upper:]' <<<"${words[0]}")" = COPY ] || continue
  args=()
  for w in "${words[@]:1}"; do
    case "$w" in
      --from=*) args=(); continue 2 ;;
      --*) ;;
      *) args+=("$w") ;;
    esac
  done
  [ ${#args[@]} -ge 2 ] || continue
  dest="$(norm "${args[-1]}")"
  for s in "${args[@]:0:${#args[@]}-1}"; do
    copies+="$stage"$'\t'"$dest"$'\t'"$(norm "$s")"$'\n'
  done
done <<<"$instructions"

# --- what the top-level CMakeLists.txt reads, as "PATH<TAB>WHY<TAB>CONDITIONS"
# (the enclosing if() conditions, separated by ";") --------------------------
needs="$(awk '
  { sub(/#.*/, "") }
  { lc = tolower($0) }
  lc ~ /^[[:space:]]*if[[:space:]]*\(/ {
    c = $0; sub(/^[^(]*\(/, "", c); sub(/\)[^)]*$/, "", c); gsub(/^[[:space:]]+|[[:space:]]+$/, "", c)
    cond[++depth] = c }
  lc ~ /^[[:space:]]*(else|elseif)[[:space:]]*\(/ { cond[depth] = "(else of " cond[depth] ")" }
  lc ~ /^[[:space:]]*endif[[:space:]]*\(/ { depth-- }
  function conds(   i, s) { s = ""; for (i = 1; i <= depth; i++) s = s (i > 1 ? ";" : "") cond[i]; return s }
  lc ~ /^[[:space:]]*add_subdirectory[[:space:]]*\(/ {
    a = $0; sub(/^[^(]*\([[:space:]]*/, "", a); sub(/[[:space:])].*/, "", a)
    sub(/^\$\{(CMAKE_CURRENT_SOURCE_DIR|CMAKE_SOURCE_DIR|PROJECT_SOURCE_DIR)\}\//, "", a)
    print a "\tadd_subdirectory(" a ") in CMakeLists.txt\t" conds(); next }
  lc ~ /^[[:space:]]*include[[:space:]]*\(/ {
    a = $0; sub(/^[^(]*\([[:space:]]*/, "", a); sub(/[[:space:])].*/, "", a)
    sub(/^\$\{(CMAKE_CURRENT_SOURCE_DIR|CMAKE_SOURCE_DIR|PROJECT_SOURCE_DIR)\}\//, "", a)
    if (a ~ /\// || a ~ /\.cmake$/) { print a "\tinclude(" a ") in CMakeLists.txt\t" conds(); next } }
  {
    s = $0
    while (match(s, /\$\{(CMAKE_CURRENT_SOURCE_DIR|CMAKE_SOURCE_DIR|PROJECT_SOURCE_DIR)\}\/[A-Za-z0-9_.+-]+/)) {
      p = substr(s, RSTART, RLENGTH); sub(/^[^}]*\}\//, "", p)
      print p "\t${...}/" p " in CMakeLists.txt\t" conds()
      s = substr(s, RSTART + RLENGTH)
    }
  }
' "$top")"
needs="CMakeLists.txt"$'\t'"the top-level CMakeLists.txt"$'\t'$'\n'"$needs"
if [ -e "$src/CMakePresets.json" ]; then
  needs+=$'\n'"CMakePresets.json"$'\t'"cmake --preset reads it"$'\t'
fi

# An if() condition that the Dockerfile's -DVAR=OFF makes false.
off_in_image() {
  local var="$1" value
  [[ "$var" =~ ^[A-Za-z_][A-Za-z0-9_]*$ ]] || return 1
  value="$(awk -F= -v v="$var" '$1 == v { print $2 }' <<<"$cmake_defines" | tail -n 1)"
  [[ "${value^^}" =~ ^(OFF|0|NO|FALSE|N|IGNORE|NOTFOUND)$ ]]
}

# --- .dockerignore: excluded(PATH...) prints the paths the context leaves out.
excluded() {
  [ -r "$ignore" ] || return 0
  awk -v ignorefile="$ignore" '
    function glob_to_regex(g,   r, i, c) {
      r = ""
      for (i = 1; i <= length(g); i++) {
        c = substr(g, i, 1)
        if (substr(g, i, 3) == "**/") { r = r "(.*/)?"; i += 2 }
        else if (substr(g, i, 2) == "**") { r = r ".*"; i++ }
        else if (c == "*") r = r "[^/]*"
        else if (c == "?") r = r "[^/]"
        else if (c ~ /[.+^$(){}|\\]/) r = r "\\" c
        else r = r c
      }
      return "^" r "$"
    }
    BEGIN {
      while ((getline line < ignorefile) > 0) {
        gsub(/^[[:space:]]+|[[:space:]]+$/, "", line)
        if (line == "" || line ~ /^#/) continue
        neg = (substr(line, 1, 1) == "!"); if (neg) line = substr(line, 2)
        sub(/^\//, "", line); sub(/^\.\//, "", line); sub(/\/+$/, "", line)
        n++; re[n] = glob_to_regex(line); keep[n] = neg
      }
    }
    {
      out = 0
      for (i = 1; i <= n; i++) {
        # A pattern matches the path or any folder above it.
        p = $0; hit = 0
        while (p != "") {
          if (p ~ re[i]) { hit = 1; break }
          if (p !~ /\//) break
          sub(/\/[^\/]*$/, "", p)
        }
        if (hit) out = !keep[i]
      }
      if (out) print
    }
  '
}
# The files under a path that the build context would hold (tracked files
# when SOURCE_DIR is a git checkout, so stray build trees do not count).
files_under() {
  local p="$1"
  if git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git -C "$src" ls-files -- "$p"
  elif [ -d "$src/$p" ]; then
    (cd "$src" && find "$p" -type f)
  fi
}

failed=0
fail() { echo "FAIL $*"; failed=$((failed + 1)); }
in_context() {  # PATH WHAT: fails when PATH is missing or .dockerignore drops it
  local p="$1" what="$2" dropped
  if [ ! -e "$src/$p" ]; then fail "$p ($what): does not exist"; return 1; fi
  dropped="$( { echo "$p"; files_under "$p"; } | excluded)"
  if [ -n "$dropped" ]; then
    fail "$p ($what): .dockerignore keeps it out of the build context (e.g. $(head -n 1 <<<"$dropped"); $(wc -l <<<"$dropped") in all)"
    return 1
  fi
}

# Whether `COPY FROM DEST` (normalised) puts PATH at the same place under
# WORKDIR: the whole context to ./, PATH's folder (or a folder above it) to
# its own name, or a file to its own name or to the folder it is in.
copies_to_same_place() {
  local path="$1" from="$2" dest="$3"
  [ "$from" = . ] && [ "$dest" = . ] && return 0
  [ "$from" = "$path" ] || [ "${path#"$from"/}" != "$path" ] || return 1
  [ "$dest" = "$from" ] && return 0
  if [ -f "$src/$from" ]; then
    [ "$dest" = "$(dirname "$from")" ] && return 0
  fi
  return 1
}

while IFS=$'\t' read -r path why conditions; do
  [ -n "$path" ] || continue
  path="$(norm "$path")"
  skip=""
  IFS=';' read -ra conds <<<"$conditions"
  for c in "${conds[@]}"; do
    if off_in_image "$c"; then skip="$c"; fi
  done
  if [ -n "$skip" ]; then
    echo "skip $path ($why): inside if($skip), and the Dockerfile builds with -D$skip=OFF"
    continue
  fi
  ok=1
  in_context "$path" "$why" || ok=0
  copied=0
  while IFS=$'\t' read -r stage dest from; do
    if [ "$stage" = "$build_stage" ] && copies_to_same_place "$path" "$from" "$dest"; then copied=1; fi
  done <<<"$copies"
  if [ "$copied" -eq 0 ]; then
    if [ -d "$src/$path" ]; then want="COPY $path/ $path/"; else want="COPY $path $(dirname "$path")/"; fi
    fail "$path ($why): the Dockerfile's build stage has no \`$want\`"
    ok=0
  fi
  if [ "$ok" -eq 1 ]; then echo "ok   $path ($why): copied by the build stage, in the context"; fi
done <<<"$needs"

# Everything any stage copies from the context must be in it (`COPY . DEST`
# copies whatever the context holds).
while IFS=$'\t' read -r stage dest from; do
  if [ -z "$from" ] || [ "$from" = . ]; then continue; fi
  if in_context "$from" "COPY in the Dockerfile's stage $stage"; then
    echo "ok   $from (COPY in the Dockerfile's stage $stage): in the context"
  fi
done <<<"$copies"

if [ "$failed" -gt 0 ]; then
  echo "build_context_test: $failed problem(s) in docker/Dockerfile or .dockerignore (see FAIL above)" >&2
  exit 1
fi
echo "build_context_test: the image build gets everything CMakeLists.txt reads"
