"""``simulate --mavlink``: telemetry streamed over loopback UDP while the flight runs."""

import threading
import time

import pytest

pytest.importorskip("pymavlink")


def test_simulate_streams_live_mavlink(tmp_path):
    from pymavlink import mavutil

    from flighttow.cli import main

    port = 14587
    rx = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}")
    got = {}
    stop = threading.Event()

    def listen():
        deadline = time.time() + 120
        while not stop.is_set() and time.time() < deadline:
            m = rx.recv_match(blocking=True, timeout=0.5)
            if m is not None:
                got.setdefault(m.get_type(), []).append(m)

    th = threading.Thread(target=listen, daemon=True)
    th.start()
    code = main(["simulate", "--aircraft", "light", "--duration", "20", "--masses", "50", "--tlog", str(tmp_path / "f.tlog"),
                 "--mavlink", f"udpout:127.0.0.1:{port}", "--pace", "0", "--out", str(tmp_path), "--json"])
    time.sleep(1.0)
    stop.set()
    th.join(timeout=5)
    assert code == 0
    assert len(got.get("HEARTBEAT", [])) >= 15  # 1 Hz over 20 s
    pos = got["GLOBAL_POSITION_INT"]
    assert len(pos) >= 150  # 10 Hz
    # the aircraft is on its ~229 m orbit at ~2.87 km: altitude in mm, speed in cm/s
    assert all(2.8e6 < p.alt < 2.95e6 for p in pos)
    speeds = [((p.vx**2 + p.vy**2) ** 0.5) / 100 for p in pos]
    assert min(speeds) > 50 and max(speeds) < 57
    names = {m.name for m in got.get("NAMED_VALUE_FLOAT", [])}
    assert {"tow_tens", "drg_rad", "drg_alt"} <= names
    tens = [m.value for m in got["NAMED_VALUE_FLOAT"] if m.name == "tow_tens"]
    assert all(100 < t < 200 for t in tens)
    # issue 11: the live stream and the tlog carry one message set at one set of rates
    from collections import Counter

    from flighttow.records import mavlink

    file = mavlink.read_tlog(tmp_path / "f.tlog").counts()
    live = Counter({k: len(v) for k, v in got.items()})
    for name in ("GLOBAL_POSITION_INT", "ATTITUDE", "VFR_HUD", "HEARTBEAT", "SYS_STATUS", "STATUSTEXT"):
        assert abs(live[name] - file[name]) <= 0.02 * file[name], (name, live[name], file[name])
    assert {"tow_arm_x", "tow_arm_y", "tow_arm_z"} <= names
    assert all(-3.1416 <= m.yaw <= 3.1416 for m in got["ATTITUDE"])
