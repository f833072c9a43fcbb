# shellcheck shell=sh
# Guest script of the libcamera VM test (run by the initramfs /init):
# loads the out-of-tree vimc module, marks the media and video devices as
# initialised for libcamera's udev enumerator (there is no udevd), then runs
# the check program against vimc's "Sensor B" through Debian's libcamera.
secs=$(sed -n 's/.*aarvis.seconds=\([0-9]*\).*/\1/p' /proc/cmdline); secs=${secs:-5}
if insmod /lib/modules/vimc.ko; then
  echo "AARVIS-VM: PASS vimc_load: $(grep -c . /proc/modules) modules"
else
  echo "AARVIS-VM: FAIL vimc_load: insmod vimc.ko"; exit 1
fi
# vimc registers its media graph at module init; give udev-less devtmpfs a moment.
i=0
while [ ! -e /dev/media0 ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
mkdir -p /run/udev/data /dev/shm
mount -t tmpfs shm /dev/shm
for d in /sys/dev/char/*; do : >"/run/udev/data/c${d##*/}"; done
echo "AARVIS-GUEST: $(ls /dev/media* /dev/video* /dev/v4l-subdev* 2>/dev/null | tr '\n' ' ')"
export LIBCAMERA_LOG_LEVELS='*:WARN' LTTNG_UST_REGISTER_TIMEOUT=0 HOME=/tmp
# Last phase: unbind vimc while streaming (device lost).
export AARVIS_VIMC_UNBIND=/sys/bus/platform/drivers/vimc/unbind
/usr/bin/libcamera_vm_check "$secs" "Sensor B" 640 480 BGR888
