"""Loads the device EDS files with the python `canopen` package (a standard CANopen tool).

Exit code 77 (reported by CTest as skipped) when the package is not installed.
"""
import pathlib
import sys

try:
    import canopen  # noqa: F401
except ImportError:
    print("SKIP: python package 'canopen' not installed (Debian has no python3-canopen)")
    sys.exit(77)

root = pathlib.Path(sys.argv[1])
expected = {
    "reaction_wheel.eds": (0x2001, 0x2100, 2, 2),
    "thruster_valve.eds": (0x2000, 0x2100, 4, 5),
    "gimbal_motor.eds": (0x2001, 0x2100, 3, 4),
}
for name, (rx_obj, tx_obj, n_rx, n_tx) in expected.items():
    od = canopen.objectdictionary.import_od(str(root / name), node_id=0x11)
    assert rx_obj in od and tx_obj in od, name
    assert od[0x1018][2].default is not None, name
    rx = [i for i in od if 0x1400 <= i <= 0x15FF]
    tx = [i for i in od if 0x1800 <= i <= 0x19FF]
    assert (len(rx), len(tx)) == (n_rx, n_tx), (name, rx, tx)
    assert od[0x1400][1].default & 0x7FF == 0x211, name
    print(f"{name}: {len(list(od))} objects OK")
