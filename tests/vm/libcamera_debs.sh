# shellcheck shell=bash
# Sourced by the libcamera/vimc VM scripts: download Debian packages with
# `apt-get download` (the archive's candidate version, or a pinned one) and
# unpack them with `dpkg -x` into a folder. Nothing is installed on the build
# machine. A stamp per package records the version: a rerun with the same
# candidates downloads nothing; a changed candidate is fetched again. A
# package Debian does not offer fails with a message that names it. One
# apt-cache and one apt-get call per batch (apt is slow to start).
#   deb_fetch_all DEST_DIR STAMP_DIR PKG[:ARCH][=VERSION]...
#   deb_candidate PKG[:ARCH]            prints the candidate version

deb_log() { echo "${deb_tag:-libcamera-debs}: $*" >&2; }
deb_die() { echo "${deb_tag:-libcamera-debs}: ERROR: $*" >&2; exit 2; }
deb_updated=0

# Prints "pkg version" for each name ("pkg -" when there is no candidate).
deb_policy() {
  LC_ALL=C apt-cache policy "$@" 2>/dev/null | awk '
    /^[^ ].*:$/ { if (p != "") print p, (v == "" ? "-" : v); p = substr($0, 1, length($0) - 1); v = ""; next }
    /^  Candidate:/ { v = $2; if (v == "(none)") v = "" }
    END { if (p != "") print p, (v == "" ? "-" : v) }'
}

deb_candidate() {
  local v
  v=$(deb_policy "$1" | awk '{print $2}' | head -n1)
  [ "$v" = "-" ] && v=
  echo "$v"
}

deb_fetch_all() {
  local dest=$1 stamps=$2; shift 2
  mkdir -p "$dest" "$stamps"
  local names=() want=() spec
  for spec in "$@"; do names+=("${spec%%=*}"); if [ "$spec" != "${spec#*=}" ]; then want+=("${spec#*=}"); else want+=(""); fi; done
  # Which ones are not unpacked at their wanted version yet.
  local todo=() i n stamp old
  declare -A cand=()
  local policy
  policy=$(deb_policy "${names[@]}")
  if echo "$policy" | grep -q ' -$' && [ "$deb_updated" -eq 0 ] && [ "$(id -u)" -eq 0 ]; then
    deb_log "no candidate for some packages: refreshing the apt lists (apt-get update)"
    apt-get update -qq >&2 || true
    deb_updated=1
    policy=$(deb_policy "${names[@]}")
  fi
  while read -r n v; do [ -n "$n" ] && cand[$n]=$v; done <<<"$policy"
  for i in "${!names[@]}"; do
    n=${names[$i]}
    local v=${want[$i]}
    [ -n "$v" ] || v=${cand[$n]:-${cand[${n%:*}]:--}}
    stamp="$stamps/${n%%:*}.unpacked"
    old=$(cat "$stamp" 2>/dev/null || true)
    if [ "$v" = "-" ]; then
      [ -n "$old" ] && continue   # offline or no lists: the unpacked copy is still good
      deb_die "Debian package $n has no candidate version (apt-cache policy $n): the archive changed, the package is gone or the arm64 lists are missing (toolchains/bootstrap-debian12.sh)"
    fi
    [ "$old" = "$v" ] && continue
    [ -z "$old" ] || deb_log "${n%%:*}: cached $old, archive has $v: fetching again"
    todo+=("$n=$v")
  done
  [ ${#todo[@]} -gt 0 ] || return 0
  deb_log "downloading ${todo[*]}"
  rm -rf "$stamps/dl" && mkdir -p "$stamps/dl"
  if ! (cd "$stamps/dl" && apt-get download -q "${todo[@]}" >"$stamps/dl.log" 2>&1); then
    grep -E "^E:" "$stamps/dl.log" >&2 || tail -5 "$stamps/dl.log" >&2
    deb_die "apt-get download failed for one of: ${todo[*]} (package or version gone from the archive? network?)"
  fi
  for spec in "${todo[@]}"; do
    n=${spec%%=*}; n=${n%%:*}
    local deb
    deb=$(ls "$stamps/dl/${n}"_*.deb 2>/dev/null | head -n1)
    [ -n "$deb" ] || deb_die "apt-get download $spec left no .deb"
    dpkg -x "$deb" "$dest" || deb_die "dpkg -x $deb failed"
    # Through a temporary name: a stamp is whole, and written after the unpack.
    echo "${spec#*=}" >"$stamps/$n.unpacked.tmp" && mv -f "$stamps/$n.unpacked.tmp" "$stamps/$n.unpacked"
  done
  rm -rf "$stamps/dl" "$stamps/dl.log"
}
