"""One MAVLink message set for the tlog and the live stream (issue 11, deliverable 6).

References: pymavlink's decoder and its dialect's enums (the MAVLink spec's ranges: ATTITUDE
yaw in [-pi, pi]; SYS_STATUS health a superset-of-present convention with GEOFENCE healthy, as
the ArduPlane SITL log in ../shared/data reports it), and the bulk writer ``record_packets``
for the same states, which the streamed encoder must match message for message.
"""

import math
from collections import Counter

import numpy as np
import pytest

pytest.importorskip("pymavlink")

from pymavlink.dialects.v20 import ardupilotmega as m2  # noqa: E402

from flighttow.geodesy import LocalFrame  # noqa: E402
from flighttow.records import mavlink  # noqa: E402
from flighttow.records.synthetic import orbit_record  # noqa: E402


def _decode(packets):
    mav = m2.MAVLink(None)
    return [(t, mav.decode(bytearray(b))) for t, b in packets]


def _stream(rec, settings=None):
    """The record's states pushed one at a time, as the flight loop does."""
    st = mavlink.TelemetryStream(LocalFrame(rec.lat0_deg, rec.lon0_deg, rec.h0_m), start_unix_s=1.7e9,
                                 lever_arm_b_m=(-0.5, 0.0, 0.5), settings=settings)
    tension = np.linalg.norm(rec.tow_force_enu_n, axis=1)
    out = []
    for k in range(rec.n_samples):
        out += st.push(float(rec.t_s[k]), pos_enu_m=rec.pos_enu_m[k], vel_enu_m_s=rec.vel_enu_m_s[k],
                       euler_rad=rec.euler_rad[k] + np.array([0.0, 0.0, 2 * np.pi]),  # a 0..4 pi yaw, as JSBSim gives
                       rates_b_rad_s=rec.rates_b_rad_s[k], airspeed_m_s=float(rec.airspeed_m_s[k]),
                       throttle=float(rec.throttle[k]), tension_n=float(tension[k]), drogue_enu_m=rec.drogue_enu_m[k])
    return _decode(out)


def test_stream_and_file_carry_the_same_messages_at_the_same_rates():
    rec = orbit_record(duration_s=30.0, rate_hz=30.0)
    rec.towpoint_enu_m = rec.pos_enu_m + np.array([0.0, 0.0, -0.5])
    rec.meta["settings"] = {"length_m": 3000.0, "diameter_m": 0.0013}
    live = _stream(rec, settings=rec.meta["settings"])
    file = _decode(mavlink.record_packets(rec, rate_hz=10.0, start_unix_s=1.7e9))
    count = lambda msgs: Counter(m.get_type() for _, m in msgs)  # noqa: E731
    assert count(live) == count(file)
    n = lambda msgs, name: Counter(m.name for _, m in msgs if m.get_type() == "NAMED_VALUE_FLOAT")[name]  # noqa: E731
    for name in ("tow_tens", "drg_rad", "tow_arm_x"):
        assert n(live, name) == n(file, name) > 0
    # rates: positions 10 Hz, VFR_HUD 5 Hz, HEARTBEAT 1 Hz over 0..30 s
    c = count(live)
    assert c["GLOBAL_POSITION_INT"] == 301 and c["VFR_HUD"] == 151 and c["HEARTBEAT"] == 31
    # the settings go first, as STATUSTEXT (severity DEBUG)
    texts = [m.text for _, m in live if m.get_type() == "STATUSTEXT"]
    assert texts == ["ft:length_m=3000.0", "ft:diameter_m=0.0013"]
    assert all(m.severity == m2.MAV_SEVERITY_DEBUG for _, m in live if m.get_type() == "STATUSTEXT")


def test_angles_and_sys_status_as_the_spec_and_ardupilot_give_them():
    rec = orbit_record(duration_s=20.0, rate_hz=30.0, radius_m=100.0, drogue_radius_m=20.0)
    live = _stream(rec)
    yaw = np.array([m.yaw for _, m in live if m.get_type() == "ATTITUDE"])
    assert np.all((-math.pi <= yaw) & (yaw <= math.pi)) and np.ptp(yaw) > 6.0  # the whole circle, wrapped
    sys_status = [m for _, m in live if m.get_type() == "SYS_STATUS"]
    s = sys_status[0]
    assert s.onboard_control_sensors_health & m2.MAV_SYS_STATUS_GEOFENCE  # no fence breach
    assert s.onboard_control_sensors_present & ~s.onboard_control_sensors_health == 0  # all present ones healthy
    for bit in (m2.MAV_SYS_STATUS_SENSOR_3D_GYRO, m2.MAV_SYS_STATUS_SENSOR_GPS, m2.MAV_SYS_STATUS_AHRS):
        assert s.onboard_control_sensors_enabled & bit


def test_batched_encoding_gives_the_same_bytes_as_one_state_at_a_time():
    """The tlog-only path encodes 50 samples at once: byte for byte what ``push`` makes."""
    rec = orbit_record(duration_s=12.0, rate_hz=10.0)
    frame = LocalFrame(rec.lat0_deg, rec.lon0_deg, rec.h0_m)
    tension = np.linalg.norm(rec.tow_force_enu_n, axis=1)
    state = dict(pos_enu_m=rec.pos_enu_m, vel_enu_m_s=rec.vel_enu_m_s, euler_rad=rec.euler_rad,
                 rates_b_rad_s=rec.rates_b_rad_s, airspeed_m_s=rec.airspeed_m_s, throttle=rec.throttle,
                 tension_n=tension, drogue_enu_m=rec.drogue_enu_m)
    one = mavlink.TelemetryStream(frame, start_unix_s=1.7e9, lever_arm_b_m=(0.1, 0.0, 0.2), settings={"masses": 20})
    a = [p for k in range(rec.n_samples) for p in one.push(float(rec.t_s[k]), **{n: v[k] for n, v in state.items()})]
    many = mavlink.TelemetryStream(frame, start_unix_s=1.7e9, lever_arm_b_m=(0.1, 0.0, 0.2), settings={"masses": 20})
    b = []
    for s0 in range(0, rec.n_samples, 50):
        sl = slice(s0, s0 + 50)
        for t in rec.t_s[sl]:
            assert many.due(float(t))
            many.take(float(t))
        b += many.encode(rec.t_s[sl], **{n: v[sl] for n, v in state.items()})
    assert a == b and len(a) > 121
