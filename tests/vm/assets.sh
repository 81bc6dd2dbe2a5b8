#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Fetch and build what the driver tests need into DIR (default build/vm):
# the Debian kernel and its modules (unpacked, not installed), busybox, a
# gpio-sim module built out of tree (no Debian kernel ships gpio-sim), and
# v4l2loopback from Debian's DKMS source (a camera device a test can feed).
# Downloads are cached in DIR/deb; rerunning only rebuilds what is missing.
set -e
dir=${1:-build/vm}
mkdir -p "$dir/deb" && dir=$(cd "$dir" && pwd)
log() { echo "vm-assets: $*" >&2; }
fetch() { # package [version]: download into deb/ unless there
  pkg=$1; ver=$2
  ls "$dir/deb/${pkg}_"*.deb >/dev/null 2>&1 && return 0
  ( cd "$dir/deb" && apt-get download -q -o APT::Sandbox::User=root "${pkg}${ver:+=$ver}" >/dev/null ) || {
    log "cannot download $pkg${ver:+ $ver} (apt-get update? network?)"; exit 1; }
}
# The image package the metapackage points at, and its exact version.
kpkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
[ -n "$kpkg" ] || { log "apt-cache knows no linux-image-amd64 (run apt-get update)"; exit 1; }
kver=${kpkg#linux-image-}
kdeb=$(apt-cache show "$kpkg" | awk '/^Version:/ {print $2; exit}')
echo "$kver" > "$dir/kver"
fetch "$kpkg"; fetch "linux-headers-$kver" "$kdeb"
fetch "linux-headers-${kver%-amd64}-common" "$kdeb"; fetch linux-kbuild-6.1 "$kdeb"
fetch linux-source-6.1 "$kdeb"; fetch busybox-static; fetch v4l2loopback-dkms
if [ ! -f "$dir/root/boot/vmlinuz-$kver" ]; then
  log "unpacking $kpkg"
  rm -rf "$dir/root" && mkdir -p "$dir/root"
  for p in "$kpkg" "linux-headers-$kver" "linux-headers-${kver%-amd64}-common" linux-kbuild-6.1 busybox-static; do
    dpkg -x "$dir/deb/${p}_"*.deb "$dir/root"
  done
fi
kb="$dir/root/usr/src/linux-headers-$kver"
# The headers' Makefile includes the common tree by absolute path.
sed -i "s|include /usr/src/|include $dir/root/usr/src/|" "$kb/Makefile"
[ -L "$kb/scripts" ] && ln -sfn "$dir/root/usr/lib/linux-kbuild-6.1/scripts" "$kb/scripts"
[ -L "$kb/tools" ] && ln -sfn "$dir/root/usr/lib/linux-kbuild-6.1/tools" "$kb/tools"
if [ ! -f "$dir/gpio-sim/gpio-sim.ko" ]; then
  log "building gpio-sim for $kver"
  rm -rf "$dir/gpio-sim" && mkdir -p "$dir/gpio-sim"
  tarball=$(dpkg -c "$dir/deb/linux-source-6.1_"*.deb | awk '/linux-source-6.1.tar.xz/ {print $6}')
  [ -f "$dir/linux-source.tar.xz" ] || dpkg --fsys-tarfile "$dir/deb/linux-source-6.1_"*.deb | tar -xO ".${tarball#.}" > "$dir/linux-source.tar.xz"
  tar -xJf "$dir/linux-source.tar.xz" -C "$dir/gpio-sim" --strip-components=3 --wildcards \
    '*/drivers/gpio/gpio-sim.c' '*/drivers/gpio/gpiolib.h' '*/kernel/irq/irq_sim.c'
  # irq_to_desc is not exported: its one use in irq_sim.c only needs the irq number.
  sed -i 's/handle_simple_irq(irq_to_desc(irqnum))/generic_handle_irq(irqnum)/' "$dir/gpio-sim/irq_sim.c"
  grep -q generic_handle_irq "$dir/gpio-sim/irq_sim.c" || { log "irq_sim.c patch did not apply"; exit 1; }
  printf 'obj-m := gpio-sim-all.o\ngpio-sim-all-y := gpio-sim.o irq_sim.o\nccflags-y := -DCONFIG_IRQ_SIM=1\n' > "$dir/gpio-sim/Kbuild"
  make -s -C "$kb" M="$dir/gpio-sim" modules >&2
  mv "$dir/gpio-sim/gpio-sim-all.ko" "$dir/gpio-sim/gpio-sim.ko"
fi
if [ ! -f "$dir/v4l2loopback/v4l2loopback.ko" ]; then
  log "building v4l2loopback for $kver"
  rm -rf "$dir/v4l2loopback" && mkdir -p "$dir/v4l2loopback/pkg"
  dpkg -x "$dir/deb/v4l2loopback-dkms_"*.deb "$dir/v4l2loopback/pkg"
  cp "$dir/v4l2loopback/pkg/usr/src/v4l2loopback-"*/v4l2loopback*.[ch] "$dir/v4l2loopback/"
  echo 'obj-m := v4l2loopback.o' > "$dir/v4l2loopback/Kbuild"
  make -s -C "$kb" M="$dir/v4l2loopback" modules >&2
fi
log "ready: kernel $kver in $dir"
