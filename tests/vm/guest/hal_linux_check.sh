# Guest script of the hal/linux VM test (run by the initramfs /init).
# Brings up vcan0, checks Debian's candump sees the bus, then runs the
# drivers' check program against vcan and vivid.
echo "AARVIS-GUEST: setting up vcan0"
ip link add dev vcan0 type vcan && ip link set vcan0 up || { echo "AARVIS-VM: FAIL vcan_setup: ip link"; exit 1; }
ls /dev/video* 2>/dev/null | tr '\n' ' '; echo
# Debian's candump (dynamically linked, its libc copied in) sees our traffic.
candump -n 1 -T 3000 vcan0 >/tmp/candump.txt 2>&1 &
sleep 1
cansend vcan0 123#DEADBEEF
wait
if grep -q "123.*DE AD BE EF" /tmp/candump.txt; then
  echo "AARVIS-VM: PASS candump $(cat /tmp/candump.txt)"
else
  echo "AARVIS-VM: FAIL candump: $(cat /tmp/candump.txt)"
fi
/bin/hal_linux_vm_check vcan0 /dev/video0 /dev/video1
