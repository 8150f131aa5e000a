#!/usr/bin/env bash
# Runs one command of the clone (e.g. `bash scripts/setup.sh test`) inside a fresh minimal
# Debian 12 root, as the README promises it works on a fresh machine:
#   bash scripts/ci-fresh-root.sh COMMAND [ARG]...
# The root is made with `debootstrap --variant=minbase bookworm` from a Debian mirror the host's
# apt already uses, in a temporary folder outside the clone. The working tree, without its build
# and output folders, is copied to /root/tandem inside it; /proc, /dev (bind) and /sys are
# mounted; COMMAND runs there as root through chroot. Everything is unmounted and removed on exit,
# whatever happens. The exit status is COMMAND's.
#
# Where the host cannot make or enter such a root (not root, no debootstrap, no network to the
# mirror, no mount or chroot, e.g. a container without CAP_SYS_ADMIN), one line says why and
# COMMAND runs on the host instead.
#
# TANDEM_CI_DEBIAN_MIRROR overrides the mirror; TANDEM_CI_FRESH_ROOT=0 runs on the host directly.
set -euo pipefail
cd "$(dirname "$0")/.."
top=$(pwd -P)

if [ "$#" -eq 0 ]; then
  echo "usage: scripts/ci-fresh-root.sh COMMAND [ARG]..." >&2
  exit 2
fi

readonly suite=bookworm
readonly inner_dir=/root/tandem
work=""
root=""

say() { echo "ci-fresh-root [$(date -u +%H:%M:%S)]: $*"; }

# Mount points at or below $1, deepest first (the field is octal-escaped, as the kernel writes).
mounts_below() {
  awk -v r="$1" '{ p = $2; gsub(/\\040/, " ", p) } p == r || index(p, r "/") == 1 { print p }' \
    /proc/self/mounts | sort -r
}

remove_work() {
  [ -n "$work" ] && [ -d "$work" ] || return 0
  local m
  while IFS= read -r m; do
    umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || true
  done < <(mounts_below "$work")
  if [ -n "$(mounts_below "$work")" ]; then
    say "could not unmount everything below $work; leaving it in place" >&2
    return 0
  fi
  rm -rf --one-file-system "$work"
  work=""
}

on_exit() {
  local rc=$?
  trap - EXIT
  remove_work
  exit "$rc"
}
trap on_exit EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# The command on the host: where no fresh root can be had, with the reason in one line.
on_host() {
  say "no fresh Debian 12 root on this machine ($1): running \`$cmd_text\` on the host instead"
  remove_work
  local rc=0
  "${cmd[@]}" || rc=$?
  exit "$rc"
}

# The URI of the first enabled Debian source of the host's apt that serves suite $1, in the
# one-line format (sources.list, *.list) or the deb822 one (*.sources).
host_apt_uri() {
  local f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -r "$f" ] || continue
    awk -v s="$1" '$1 == "deb" {
        i = 2
        if ($i ~ /^\[/) { while (i < NF && $i !~ /\]$/) i++; i++ }
        if ($(i + 1) == s) { print $i; exit }
      }' "$f"
  done
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -r "$f" ] || continue
    awk -v s="$1" '
      function flush(   n, k, S, U) {
        if (types ~ /(^| )deb( |$)/ && enabled != "no") {
          n = split(suites, S, " ")
          for (k = 1; k <= n; k++) if (S[k] == s) { split(uris, U, " "); print U[1]; done = 1; exit }
        }
        types = uris = suites = ""; enabled = "yes"
      }
      BEGIN { enabled = "yes" }
      /^[ \t]*$/ { flush(); next }
      /^[ \t]*#/ { next }
      tolower($1) == "types:" { $1 = ""; types = $0 }
      tolower($1) == "uris:" { $1 = ""; uris = $0 }
      tolower($1) == "suites:" { $1 = ""; suites = $0 }
      tolower($1) == "enabled:" { enabled = tolower($2) }
      END { if (!done) flush() }' "$f"
  done
}

cmd=("$@")
cmd_text="$*"

[ "${TANDEM_CI_FRESH_ROOT:-1}" != 0 ] || on_host "TANDEM_CI_FRESH_ROOT=0"
[ "$(id -u)" -eq 0 ] || on_host "not root"
command -v chroot >/dev/null || on_host "no chroot"
if ! command -v debootstrap >/dev/null; then
  command -v apt-get >/dev/null || on_host "no debootstrap and no apt-get to install it"
  say "installing debootstrap on the host"
  export DEBIAN_FRONTEND=noninteractive
  { apt-get install -y --no-install-recommends debootstrap >/dev/null 2>&1 ||
    { apt-get update >/dev/null 2>&1 &&
      apt-get install -y --no-install-recommends debootstrap >/dev/null 2>&1; }; } ||
    on_host "debootstrap cannot be installed"
  command -v debootstrap >/dev/null || on_host "debootstrap cannot be installed"
fi

mirror=${TANDEM_CI_DEBIAN_MIRROR:-$(host_apt_uri "$suite" | head -n 1)}
[ -n "$mirror" ] || on_host "the host's apt uses no Debian mirror for $suite"
updates=$(host_apt_uri "$suite-updates" | head -n 1)
security=$(host_apt_uri "$suite-security" | head -n 1)

# The host's apt network settings (proxy, tolerance of a snapshot's expired Release file) hold
# for the fresh root's apt too, and the proxy for debootstrap.
host_apt_network=$(apt-config dump 2>/dev/null |
  grep -E '^Acquire::(https?::Proxy|Check-Valid-Until|Check-Date) ' || true)
proxy=$(sed -n 's/^Acquire::http::Proxy "\(.*\)";$/\1/p' <<<"$host_apt_network")
if [ -n "$proxy" ] && [ -z "${http_proxy:-}" ]; then export http_proxy=$proxy; fi

work=$(mktemp -d "${TMPDIR:-/tmp}/tandem-fresh-root.XXXXXX")
work=$(cd "$work" && pwd -P)
case "$work/" in "$top"/*) on_host "the temporary folder $work is inside the clone" ;; esac
root=$work/root
start_s=$(date +%s)

# Mounting is tried before the few minutes of debootstrap (a container may refuse it).
mkdir "$work/probe"
mount -t proc proc "$work/probe" 2>/dev/null || on_host "cannot mount /proc, no CAP_SYS_ADMIN?"
umount "$work/probe"
rmdir "$work/probe"

say "debootstrap --variant=minbase $suite into $root from $mirror"
if ! debootstrap --variant=minbase "$suite" "$root" "$mirror" >"$work/debootstrap.log" 2>&1; then
  tail -n 15 "$work/debootstrap.log" | sed 's/^/  debootstrap: /'
  on_host "debootstrap --variant=minbase $suite from $mirror failed"
fi
say "fresh root made in $(($(date +%s) - start_s)) s"

{
  echo "deb $mirror $suite main"
  [ -z "$updates" ] || echo "deb $updates $suite-updates main"
  [ -z "$security" ] || echo "deb $security $suite-security main"
} >"$root/etc/apt/sources.list"
[ -z "$host_apt_network" ] || echo "$host_apt_network" >"$root/etc/apt/apt.conf.d/00host-network"
cp -L /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
# The host's own certificate authorities (a TLS-inspecting proxy's, say) hold in the fresh root
# too: the ca-certificates package that setup.sh installs there adds them to the system store.
if compgen -G "/usr/local/share/ca-certificates/*.crt" >/dev/null; then
  mkdir -p "$root/usr/local/share/ca-certificates"
  cp -L /usr/local/share/ca-certificates/*.crt "$root/usr/local/share/ca-certificates/"
fi
[ -e "$root/etc/hosts" ] || printf '127.0.0.1\tlocalhost\n::1\tlocalhost ip6-localhost\n' \
  >"$root/etc/hosts"

# The working tree as a fresh clone has it: no build or output folders.
mkdir -p "$root$inner_dir"
tar -C "$top" --exclude=./build --exclude='./build-*' --exclude=./out -cf - . |
  tar -C "$root$inner_dir" -xf -

mount -t proc proc "$root/proc" 2>/dev/null || on_host "cannot mount /proc in the fresh root"
mount --bind /dev "$root/dev" 2>/dev/null || on_host "cannot bind-mount /dev in the fresh root"
mount -t sysfs sysfs "$root/sys" 2>/dev/null || on_host "cannot mount /sys in the fresh root"
chroot "$root" /bin/true 2>/dev/null || on_host "cannot chroot into the fresh root"

# A login's environment, not the host's; CI and the TANDEM_* settings pass through.
env_in=(HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
  LANG=C.UTF-8 TERM="${TERM:-dumb}")
[ -z "${CI:-}" ] || env_in+=("CI=$CI")
# Where the host points TLS clients at the system store, so does the fresh root (node reads it).
[ -z "${NODE_EXTRA_CA_CERTS:-}" ] || env_in+=("NODE_EXTRA_CA_CERTS=/etc/ssl/certs/ca-certificates.crt")
while IFS= read -r v; do env_in+=("$v=${!v}"); done < <(compgen -e | grep '^TANDEM_' || true)

say "running \`$cmd_text\` inside the fresh Debian 12 root (in $inner_dir)"
rc=0
chroot "$root" /usr/bin/env -i "${env_in[@]}" /bin/bash -c 'cd "$0" && exec "$@"' \
  "$inner_dir" "${cmd[@]}" || rc=$?
minutes=$((($(date +%s) - start_s + 30) / 60))
if [ "$rc" -eq 0 ]; then
  say "PASSED: \`$cmd_text\` ran and passed inside a fresh minimal Debian 12 root" \
    "(debootstrap --variant=minbase $suite, $minutes min in all)"
else
  say "FAILED: \`$cmd_text\` exited $rc inside a fresh minimal Debian 12 root" \
    "(debootstrap --variant=minbase $suite, $minutes min in all)"
fi
exit "$rc"
