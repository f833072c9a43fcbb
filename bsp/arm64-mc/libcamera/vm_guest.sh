# shellcheck shell=sh
# Guest script of the aarvis-fw-libcamera VM test (run by the initramfs
# /init): vimc (out of tree) as the camera, marked initialised for
# libcamera's udev enumerator (no udevd), vcan0 as the CAN bus, then the
# libcamera firmware variant on the arm64-mc board for a few seconds.
secs=$(sed -n 's/.*aarvis.seconds=\([0-9]*\).*/\1/p' /proc/cmdline); secs=${secs:-5}
insmod /lib/modules/vimc.ko || { echo "AARVIS-VM: FAIL vimc_load"; exit 1; }
i=0
while [ ! -e /dev/media0 ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
mkdir -p /run/udev/data /dev/shm
mount -t tmpfs shm /dev/shm
for d in /sys/dev/char/*; do : >"/run/udev/data/c${d##*/}"; done
ip link add dev vcan0 type vcan && ip link set vcan0 up || { echo "AARVIS-VM: FAIL vcan0"; exit 1; }
export LIBCAMERA_LOG_LEVELS='*:ERROR' LTTNG_UST_REGISTER_TIMEOUT=0 HOME=/tmp
/usr/bin/aarvis-fw-libcamera --board arm64-mc --config /etc/aarvis/config.toml --duration "$secs" --no-rt
rc=$?
echo "AARVIS-VM: FW-EXIT $rc"
exit $rc
