"""The JSBSim model generator: aircraft XML and engine XML from a point-mass preset and its airframe.

Moved here from ``scripts/gen_aircraft.py`` (which now calls it) so that the package can also
write models at run time (for a TOML description, ``flighttow.flight.description``). For each
preset NAME it writes, under a JSBSim root's ``aircraft/`` folder::

    aircraft/NAME/NAME.xml                 the airframe (metrics, mass, FCS, aerodynamics, tow point)
    aircraft/NAME/Engines/NAME_engine.xml  turbine engine with the preset's power or thrust schedule
    aircraft/NAME/Engines/direct.xml       the thruster that passes the thrust on
    aircraft/NAME/reset00.xml              an initialisation file (level at 1000 m, C_L 0.8)

The engines sit in the aircraft's own ``Engines/`` folder, where stock JSBSim looks, so
``jsbsim.FGFDMExec(root).load_model("light")`` and ``JSBSim --root=ROOT --aircraft=light`` load
the models without a custom engine path (tests/test_jsbsim_models.py does both).

The equations written into the XML are listed in ``flighttow/flight/airframes.py``; every
dimensional number is written with its SI unit attribute (JSBSim converts M, M2, KG, KG*M2, N
itself). The propeller aircraft's thrust schedule min(1, V_floor / V) with
T_mil = P_max / V_floor gives thrust power F_t V = P_max above V_floor (paper Sec. IV.B.4);
the jet's thrust is T_max (tests/test_jsbsim_models.py checks both at full throttle).
"""

from __future__ import annotations

import math
from pathlib import Path

from ..atmosphere import isa
from ..specs import AIRCRAFT
from ..units import FT, G0
from .powerplant_gen import engine_files, mixture_fcs, propulsion_xml
from .airframes import AIRFRAMES, inertia_kg_m2, ixz_kg_m2, lift_table, roll_damping_table, stall_drag_table

ROOT_DIR = Path(__file__).resolve().parents[2]
"""The repository root, a JSBSim root (its ``aircraft/`` holds the generated presets)."""
AIRCRAFT_DIR = ROOT_DIR / "aircraft"
FUEL_KG = 10.0
"""Fuel in the one tank (part of the preset mass; the bridge freezes fuel so the mass stays put)."""


def _f(x: float) -> str:
    return f"{x:.10g}"


def _table(prop: str, xs, ys, indent: str) -> str:
    rows = "\n".join(f"{indent}    {_f(x):>16} {_f(y):>14}" for x, y in zip(xs, ys))
    return (
        f"{indent}<table>\n{indent}  <independentVar lookup=\"row\">{prop}</independentVar>\n"
        f"{indent}  <tableData>\n{rows}\n{indent}  </tableData>\n{indent}</table>"
    )


def _sum_terms(terms) -> str:
    """<sum> of products (coefficient, property...)."""
    out = []
    for coef, *props in terms:
        ps = "".join(f"<property>{p}</property>" for p in props)
        out.append(f"        <product><value>{_f(coef)}</value>{ps}</product>")
    return "      <sum>\n" + "\n".join(out) + "\n      </sum>"


def _moment_axis(axis: str, ref: str, terms, extra: str = "") -> str:
    return f"""  <axis name="{axis}">
    <function name="aero/moment/{axis.lower()}-flighttow">
     <description>{axis} moment: qbar S {ref} times the coefficient sum</description>
     <product>
      <property>aero/qbar-psf</property>
      <property>metrics/Sw-sqft</property>
      <property>{ref}</property>
{_sum_terms(terms)}{extra}
     </product>
    </function>
  </axis>"""


def _actuator(name: str, cmd: str, out: str, tau_s: float, rate: float, lo: float, hi: float) -> str:
    """A JSBSim actuator (first-order lag 1 / (tau s + 1), rate limit, position clip) or a plain pass."""
    if tau_s <= 0 and rate <= 0:
        return ""
    lag = f"<lag>{_f(1.0 / tau_s)}</lag>" if tau_s > 0 else ""
    rl = f"<rate_limit>{_f(rate)}</rate_limit>" if rate > 0 else ""
    return f"""   <actuator name="{name}">
    <input>{cmd}</input> {lag} {rl}
    <clipto> <min>{_f(lo)}</min> <max>{_f(hi)}</max> </clipto>
    <output>{out}</output>
   </actuator>
"""


def _surface_channel(axis: str, cmd: str, trim: str, pos: str, max_rad: float, tau_s: float, rate: float) -> str:
    """One FCS channel: command + trim (clipped to +-1), scaled to radians, then the actuator."""
    act = _actuator(f"fcs/{axis}-actuator", f"fcs/{axis}-cmd-rad", pos, tau_s, rate, -max_rad, max_rad)
    scaled = f"fcs/{axis}-cmd-rad" if act else pos
    return f"""  <channel name="{axis}">
   <summer name="fcs/{axis}-sum">
    <input>{cmd}</input> <input>{trim}</input>
    <clipto> <min>-1</min> <max>1</max> </clipto>
   </summer>
   <aerosurface_scale name="fcs/{axis}-control">
    <input>fcs/{axis}-sum</input>
    <range> <min>{_f(-max_rad)}</min> <max>{_f(max_rad)}</max> </range>
    <output>{scaled}</output>
   </aerosurface_scale>
{act}  </channel>
"""


def fcs_xml(fr, n_engines: int = 1) -> str:
    """The flight-control system: three surface channels and the throttle servo (module docstring)."""
    er, ar, rr = fr.surface_rate_rad_s
    tau = fr.surface_tau_s
    out = [_surface_channel("elevator", "fcs/elevator-cmd-norm", "fcs/pitch-trim-cmd-norm", "fcs/elevator-pos-rad",
                            fr.elevator_max_rad, tau, er),
           _surface_channel("aileron", "fcs/aileron-cmd-norm", "fcs/roll-trim-cmd-norm", "fcs/left-aileron-pos-rad",
                            fr.aileron_max_rad, tau, ar),
           _surface_channel("rudder", "fcs/rudder-cmd-norm", "fcs/yaw-trim-cmd-norm", "fcs/rudder-pos-rad",
                            fr.rudder_max_rad, tau, rr)]
    thr = _actuator("fcs/throttle-actuator", "fcs/throttle-cmd-norm", "fcs/throttle-pos-norm",
                    fr.throttle_tau_s, fr.throttle_rate_per_s, 0.0, 1.0)
    if thr:
        extra = "".join(f"<output>fcs/throttle-pos-norm[{i}]</output>" for i in range(1, n_engines))
        out.append(f'  <channel name="throttle">\n{thr.replace("</actuator>", extra + "</actuator>")}  </channel>\n')
    out.append(mixture_fcs(fr))
    return f' <flight_control name="flighttow">\n{"".join(out)} </flight_control>'


def _lateral_terms(fr):
    """(roll terms, yaw terms) of the coefficient sums, with the lift-dependent parts (airframes docstring)."""
    bp, br = ("aero/bi2vel", "velocities/p-aero-rad_sec"), ("aero/bi2vel", "velocities/r-aero-rad_sec")
    dcl, dcl2 = "aero/flighttow/dcl", "aero/flighttow/dcl2"
    roll = [(fr.cl_beta, "aero/beta-rad"), (fr.cl_beta_per_cl, dcl, "aero/beta-rad"),
            (fr.cl_p, "aero/flighttow/roll-damping-factor", *bp),
            (fr.cl_r, *br), (fr.cl_r_per_cl, dcl, *br),
            (fr.cl_da, "fcs/left-aileron-pos-rad"), (fr.cl_dr, "fcs/rudder-pos-rad")]
    yaw = [(fr.cn_beta, "aero/beta-rad"), (fr.cn_p, *bp), (fr.cn_p_per_cl, dcl, *bp),
           (fr.cn_r, *br), (fr.cn_r_per_cl2, dcl2, *br),
           (fr.cn_da, "fcs/left-aileron-pos-rad"), (fr.cn_dr, "fcs/rudder-pos-rad")]
    keep = lambda terms: [t for t in terms if t[0] != 0.0]  # noqa: E731
    return keep(roll), keep(yaw)


def _turbine_propulsion(name: str, xcg: float) -> str:
    """The thrust-schedule turbine on a ``direct`` thruster at the CG along body x, and the tank."""
    loc = f"<x>{_f(xcg)}</x> <y>0</y> <z>0</z>"
    return f""" <propulsion>
  <engine file="{name}_engine">
   <feed>0</feed>
   <thruster file="direct">
    <location unit="M"> {loc} </location>
    <orient unit="DEG"> <roll>0</roll> <pitch>0</pitch> <yaw>0</yaw> </orient>
   </thruster>
  </engine>
  <tank type="FUEL">
   <location unit="M"> {loc} </location>
   <capacity unit="KG"> 100 </capacity>
   <contents unit="KG"> {_f(FUEL_KG)} </contents>
  </tank>
 </propulsion>"""


def aircraft_xml(name: str, ac=None, fr=None) -> str:
    """The JSBSim aircraft XML of one preset (or of the spec ``ac`` and airframe ``fr`` given)."""
    ac, fr = ac or AIRCRAFT[name], fr or AIRFRAMES[name]
    m, b, s = ac.mass_kg, ac.span_m, ac.area_m2
    c = ac.mean_chord_m
    ixx, iyy, izz = inertia_kg_m2(m, b, fr)
    ixz = ixz_kg_m2(m, b, fr)
    roll_terms, yaw_terms = _lateral_terms(fr)
    cla = ac.cl_alpha
    ar, rd = roll_damping_table(cla, ac.alpha0_rad, fr)
    cma = -fr.static_margin * cla
    alpha_design = ac.alpha0_rad + fr.cl_design / cla
    cm0 = -cma * alpha_design
    # structural frame (JSBSim): x aft, y right, z up; CG at 40 % of the length, z = 0.
    xcg = 0.4 * fr.length_m
    tx, ty, tz = fr.towpoint_b_m  # body: x fwd, y right, z down
    tow = (xcg - tx, ty, -tz)
    al, cl = lift_table(cla, ac.alpha0_rad, fr)
    asd, cds = stall_drag_table(cla, ac.alpha0_rad, fr)
    kind = "thrust power P_max (propeller aircraft)" if ac.power_limited else "thrust T_max (jet)"
    propulsion = (_turbine_propulsion(name, xcg) if fr.engine_kind == "turbine"
                  else propulsion_xml(name, fr, xcg, FUEL_KG))
    ind = "     "
    loc = lambda x, y, z: f"<x>{_f(x)}</x> <y>{_f(y)}</y> <z>{_f(z)}</z>"  # noqa: E731
    tow_force = lambda fname, frame: f"""  <force name="{fname}" frame="{frame}" unit="LBS">
   <location unit="M"> {loc(*tow)} </location>
   <direction> <x>1</x> <y>0</y> <z>0</z> </direction>
  </force>"""  # noqa: E731
    return f"""<?xml version="1.0"?>
<!-- GENERATED by scripts/gen_aircraft.py from flighttow.specs.AIRCRAFT["{name}"] and
     flighttow.flight.airframes.AIRFRAMES["{name}"]: do not edit, re-run the script. -->
<fdm_config name="{name}" version="2.0" release="ALPHA">
 <fileheader>
  <author>flighttow (generated)</author>
  <description>{ac.notes} {fr.notes} Limit: {kind}.</description>
 </fileheader>

 <metrics>
  <wingarea unit="M2"> {_f(s)} </wingarea>
  <wingspan unit="M"> {_f(b)} </wingspan>
  <chord unit="M"> {_f(c)} </chord>
  <htailarea unit="M2"> 0 </htailarea>
  <htailarm unit="M"> 0 </htailarm>
  <vtailarea unit="M2"> 0 </vtailarea>
  <vtailarm unit="M"> 0 </vtailarm>
  <location name="AERORP" unit="M"> {loc(xcg, 0, 0)} </location>
  <location name="EYEPOINT" unit="M"> {loc(0.15 * fr.length_m, 0, 0.5)} </location>
  <location name="VRP" unit="M"> {loc(0, 0, 0)} </location>
 </metrics>

 <mass_balance>
  <ixx unit="KG*M2"> {_f(ixx)} </ixx>
  <iyy unit="KG*M2"> {_f(iyy)} </iyy>
  <izz unit="KG*M2"> {_f(izz)} </izz>
  <ixy unit="KG*M2"> 0 </ixy>
  <ixz unit="KG*M2"> {_f(-ixz)} </ixz> <!-- JSBSim's ixz is minus the product of x z dm in body axes -->
  <iyz unit="KG*M2"> 0 </iyz>
  <emptywt unit="KG"> {_f(m - FUEL_KG)} </emptywt>
  <location name="CG" unit="M"> {loc(xcg, 0, 0)} </location>
 </mass_balance>

 <ground_reactions/>

{propulsion}

{fcs_xml(fr, len(fr.engines_y_m))}

 <aerodynamics>
  <function name="aero/flighttow/cl">
   <description>C_L(alpha): preset slope {_f(cla)} /rad, linear to C_L {fr.cl_linear_end}, stall peak {fr.cl_stall}</description>
{_table("aero/alpha-rad", al, cl, ind)}
  </function>
  <function name="aero/flighttow/dcl">
   <description>C_L - C_L,design ({_f(fr.cl_design)}): the lift-dependent lateral derivatives</description>
   <sum> <property>aero/flighttow/cl</property> <value>{_f(-fr.cl_design)}</value> </sum>
  </function>
  <function name="aero/flighttow/dcl2">
   <description>C_L^2 - C_L,design^2</description>
   <sum> <product><property>aero/flighttow/cl</property><property>aero/flighttow/cl</property></product> <value>{_f(-fr.cl_design ** 2)}</value> </sum>
  </function>
  <function name="aero/flighttow/roll-damping-factor">
   <description>C_l,p(alpha) / C_l,p: the local lift-curve slope over the linear one (strip theory)</description>
{_table("aero/alpha-rad", ar, rd, ind)}
  </function>
  <function name="aero/flighttow/cd-stall">
   <description>extra post-stall drag</description>
{_table("aero/alpha-rad", asd, cds, ind)}
  </function>

  <axis name="LIFT">
   <function name="aero/force/lift-flighttow">
    <description>qbar S C_L(alpha)</description>
    <product>
     <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property> <property>aero/flighttow/cl</property>
    </product>
   </function>
  </axis>

  <axis name="DRAG">
   <function name="aero/force/drag-flighttow">
    <description>qbar S (C_D0 + K C_L^2 + dC_D,stall + C_D,beta beta^2), C_D0 {_f(ac.cd0)}, K {_f(ac.k_induced)}</description>
    <product>
     <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
     <sum>
      <value>{_f(ac.cd0)}</value>
      <product><value>{_f(ac.k_induced)}</value><property>aero/flighttow/cl</property><property>aero/flighttow/cl</property></product>
      <property>aero/flighttow/cd-stall</property>
      <product><value>{_f(fr.cd_beta)}</value><property>aero/beta-rad</property><property>aero/beta-rad</property></product>
     </sum>
    </product>
   </function>
  </axis>

  <axis name="SIDE">
   <function name="aero/force/side-flighttow">
    <description>qbar S (C_Y,beta beta + C_Y,dr dr)</description>
    <product>
     <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
{_sum_terms([(fr.cy_beta, "aero/beta-rad"), (fr.cy_dr, "fcs/rudder-pos-rad")])}
    </product>
   </function>
  </axis>

{_moment_axis("ROLL", "metrics/bw-ft", roll_terms)}

  <axis name="PITCH">
    <function name="aero/moment/pitch-flighttow">
     <description>qbar S c (C_m0 {_f(cm0)} + C_m,alpha {_f(cma)} alpha + C_m,q q^ + C_m,alphadot alphadot^ + C_m,de de)</description>
     <product>
      <property>aero/qbar-psf</property>
      <property>metrics/Sw-sqft</property>
      <property>metrics/cbarw-ft</property>
      <sum>
        <value>{_f(cm0)}</value>
        <product><value>{_f(cma)}</value><property>aero/alpha-rad</property></product>
        <product><value>{_f(fr.cm_q)}</value><property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property></product>
        <product><value>{_f(fr.cm_alphadot)}</value><property>aero/ci2vel</property><property>aero/alphadot-rad_sec</property></product>
        <product><value>{_f(fr.cm_de)}</value><property>fcs/elevator-pos-rad</property></product>
      </sum>
     </product>
    </function>
  </axis>

{_moment_axis("YAW", "metrics/bw-ft", yaw_terms)}
 </aerodynamics>

 <external_reactions>
  <!-- tow force at the tow point ({fr.towpoint_b_m} m from the CG, body x fwd y right z down);
       applied force = magnitude x (x, y, z) in the frame, not normalised: magnitude 1, lbf -->
{tow_force("tow", "LOCAL")}
{tow_force("tow_body", "BODY")}
 </external_reactions>
</fdm_config>
"""


def engine_xml(name: str, ac=None, fr=None) -> str:
    """The turbine-on-direct-thruster engine of one preset (see the airframes module docstring)."""
    ac, fr = ac or AIRCRAFT[name], fr or AIRFRAMES[name]
    if ac.power_limited:
        tmil_n = ac.power_max_w / fr.v_floor_m_s
        sched = f"""  <function name="MilThrust">
   <description>thrust power P_max = {_f(ac.power_max_w)} W: T = T_mil min(1, V_floor / V), V_floor {_f(fr.v_floor_m_s)} m/s</description>
   <min>
    <value>1</value>
    <quotient>
     <value>{_f(fr.v_floor_m_s)}</value>
     <max> <value>1</value> <product><value>{_f(FT)}</value><property>velocities/vt-fps</property></product> </max>
    </quotient>
   </min>
  </function>"""
    else:
        tmil_n = ac.thrust_max_n
        sched = """  <function name="MilThrust">
   <description>thrust limit independent of speed and altitude (the point-mass model's)</description>
   <value>1</value>
  </function>"""
    return f"""<?xml version="1.0"?>
<!-- GENERATED by scripts/gen_aircraft.py: do not edit. -->
<turbine_engine name="{name}_engine">
  <milthrust unit="N"> {_f(tmil_n)} </milthrust>
  <bypassratio> {_f(90.0 / fr.spool_rate_pct_s - 3.0)} </bypassratio>
  <tsfc> 0 </tsfc>
  <bleed> 0 </bleed>
  <idlen1> 30 </idlen1>
  <idlen2> 60 </idlen2>
  <maxn1> 100 </maxn1>
  <maxn2> 100 </maxn2>
  <n1spinup> 200 </n1spinup>
  <n2spinup> 200 </n2spinup>
  <n1spindown> 200 </n1spindown>
  <n2spindown> 200 </n2spindown>
  <augmented> 0 </augmented>
  <injected> 0 </injected>
  <function name="IdleThrust"> <value>0</value> </function>
{sched}
</turbine_engine>
"""


DIRECT_XML = (
    '<?xml version="1.0"?>\n<!-- GENERATED by scripts/gen_aircraft.py: thrust passed on as computed by the engine -->\n'
    '<direct name="Direct">\n</direct>\n'
)
"""The thruster that passes the engine's thrust on unchanged."""


RESET_ALTITUDE_M = 1000.0
RESET_CL = 0.8
"""The initialisation file ``reset00.xml``: level at 1000 m at the speed of C_L 0.8, engines running."""


def reset_xml(name: str, ac=None) -> str:
    """``reset00.xml``: a JSBSim initialisation file for the ``JSBSim`` command (level, C_L 0.8)."""
    ac = ac or AIRCRAFT[name]
    rho = float(isa(RESET_ALTITUDE_M)[2])
    v = math.sqrt(2.0 * ac.mass_kg * G0 / (rho * ac.area_m2 * RESET_CL))
    return f"""<?xml version="1.0"?>
<!-- GENERATED by flighttow/flight/aircraft_gen.py: level flight at C_L {RESET_CL:g} -->
<initialize name="reset00">
  <latitude unit="DEG"> 45 </latitude>
  <longitude unit="DEG"> 0 </longitude>
  <altitude unit="M"> {_f(RESET_ALTITUDE_M)} </altitude>
  <vt unit="FT/SEC"> {_f(v / FT)} </vt>
  <psi unit="DEG"> 0 </psi>
  <alpha unit="DEG"> {_f(math.degrees(RESET_CL / ac.cl_alpha + ac.alpha0_rad))} </alpha>
  <running> -1 </running>
</initialize>
"""


def model_files(name: str, aircraft_dir, ac=None, fr=None) -> dict:
    """{path: text} of one preset's model folder: ``NAME/NAME.xml`` and ``NAME/Engines/*.xml``.

    The engine and thruster sit in the aircraft's own ``Engines/`` folder, where stock JSBSim
    looks for them (``FGFDMExec(root).load_model(name)`` and the ``JSBSim`` command).
    """
    ac, fr = ac or AIRCRAFT[name], fr or AIRFRAMES[name]
    folder = Path(aircraft_dir) / name
    files = {folder / f"{name}.xml": aircraft_xml(name, ac, fr), folder / "reset00.xml": reset_xml(name, ac)}
    if fr.engine_kind == "turbine":
        files[folder / "Engines" / f"{name}_engine.xml"] = engine_xml(name, ac, fr)
        files[folder / "Engines" / "direct.xml"] = DIRECT_XML
    else:
        files.update({folder / "Engines" / fn: text for fn, text in engine_files(name, ac, fr).items()})
    return files


def outputs(aircraft_dir=AIRCRAFT_DIR) -> dict:
    """{path: text} of every generated file of the three presets under ``aircraft_dir``."""
    files = {}
    for name in AIRCRAFT:
        files.update(model_files(name, aircraft_dir))
    return files


