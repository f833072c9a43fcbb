# shellcheck shell=bash
# Sourced by the scripts that fill the VM cache (fetch_debian.sh,
# vimc_build.sh): `ctest -L vm -j2` starts several VM tests at once, and two
# of them fetching into the same cache would extract one another's
# half-downloaded packages. Each script holds an exclusive flock(1) on a
# lock file in the cache for as long as it runs (the lock goes with the
# process, also when it is killed), so one fetches and the others wait and
# then find its stamps.
#   vm_cache_lock CACHE_DIR NAME     lock CACHE_DIR/.NAME.lock until exit
# AARVIS_VM_LOCK_TIMEOUT: seconds to wait (default 1500; CTest's own
# per-test timeout usually ends a stuck wait first).
vm_cache_lock() {
  local lock=$1/.$2.lock
  command -v flock >/dev/null \
    || { echo "vm-cache: ERROR: flock not found: install util-linux" >&2; exit 2; }
  exec 9>"$lock" || { echo "vm-cache: ERROR: cannot open $lock" >&2; exit 2; }
  if ! flock -n 9; then
    echo "vm-cache: $2: another VM test is filling $1; waiting for it" >&2
    flock -w "${AARVIS_VM_LOCK_TIMEOUT:-1500}" 9 \
      || { echo "vm-cache: ERROR: $2: $lock still held after ${AARVIS_VM_LOCK_TIMEOUT:-1500} s" >&2; exit 2; }
  fi
}

# Writes VALUE to FILE through a temporary name, so a reader (or a run
# killed half-way) never sees a partial stamp.
vm_write_stamp() {
  printf '%s\n' "$2" >"$1.tmp.$$" && mv -f "$1.tmp.$$" "$1"
}
