"""Render rerun recordings with the real rerun viewer under Xvfb and save PNG screenshots.

    python scripts/screenshot_rrd.py RECORDING.rrd --out shot.png [--window-size 1600x1000]
    python scripts/screenshot_rrd.py --docs [--docs-dir docs/img]

The first form opens RECORDING.rrd in the viewer that ships in the rerun-sdk wheel (the
``rerun`` command) on a virtual X display (``xvfb-run``), with software Vulkan (Mesa's lavapipe),
lets it take its own screenshot of the default blueprint (``--screenshot-to``), then scales the
image to the window size (the viewer renders at twice it) and stores it as a 256-colour PNG
(docs artefacts stay under ``--max-kb``). The viewer opens a file at its start, so a screenshot
shows the recording's first instant with its whole-record plots.

``--docs`` makes the recordings shown in README.md and docs/records.md and their screenshots:
a 120 s flight of the light aircraft (``flighttow simulate --aircraft light --duration 120
--rrd ... --tlog ...``), the replay of that flight's tlog (``flighttow replay ... --rrd ...``) and
the equilibrium of the flight's commanded orbit (``flighttow equilibrium ... --rrd ...``), written
to ``flight.png``, ``replay.png`` and ``equilibrium.png`` in ``--docs-dir``.

Needs the Debian packages ``xvfb`` and ``mesa-vulkan-drivers``
(``apt-get update && apt-get install -y xvfb mesa-vulkan-drivers``); the map view asks
tile.openstreetmap.org for its background and stays blank but for the tracks offline.
Bad input is one line on stderr and exit status 2; a viewer failure exit status 1.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


class UsageError(Exception):
    """Bad input: one line, exit 2."""


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--window-size = {text!r}: give WIDTHxHEIGHT in pixels, e.g. 1600x1000") from None
    if not (320 <= w <= 4096 and 240 <= h <= 4096):
        raise UsageError(f"--window-size = {text!r} is out of range: width 320..4096, height 240..4096 pixels")
    return w, h


def _tools() -> tuple[str, str]:
    xvfb, viewer = shutil.which("xvfb-run"), shutil.which("rerun")
    if xvfb is None:
        raise UsageError("xvfb-run not found: apt-get update && apt-get install -y xvfb mesa-vulkan-drivers")
    if viewer is None:
        raise UsageError("the rerun viewer is not on PATH: pip install rerun-sdk (the wheel ships it)")
    return xvfb, viewer


def screenshot(rrd, out, *, window=(1600, 1000), max_kb: float = 500.0, timeout_s: float = 300.0) -> dict:
    """Screenshot ``rrd`` in the real viewer to ``out`` (PNG); returns {path, width, height, bytes}."""
    from PIL import Image

    rrd, out = Path(rrd), Path(out)
    if not rrd.is_file():
        raise UsageError(f"RECORDING: {rrd} is not a file")
    xvfb, viewer = _tools()
    w, h = window
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "raw.png"
        cmd = [xvfb, "-a", "-s", f"-screen 0 {w}x{h}x24", viewer, str(rrd), "--screenshot-to", str(raw),
               "--window-size", f"{w}x{h}"]
        env = dict(os.environ, WGPU_BACKEND="vulkan")
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, env=env)
        if res.returncode != 0 or not raw.exists():
            tail = (res.stderr or res.stdout).strip().splitlines()[-1:] or ["no output"]
            raise RuntimeError(f"the viewer failed on {rrd} (exit {res.returncode}): {tail[0]}")
        img = Image.open(raw).convert("RGB")
    if img.size != (w, h):
        img = img.resize((w, h), Image.LANCZOS)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(out, optimize=True)
    size = out.stat().st_size
    if size > max_kb * 1024:
        print(f"screenshot_rrd: warning: {out} is {size / 1024:.0f} KB, above --max-kb {max_kb:g}", file=sys.stderr)
    return {"path": str(out), "width": w, "height": h, "bytes": size}


def _flighttow(*args: str) -> dict:
    """Run ``python -m flighttow.cli ARGS --json`` with this checkout first on the path."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    res = subprocess.run([sys.executable, "-m", "flighttow.cli", *args, "--json"], capture_output=True, text=True,
                         env=env, cwd=ROOT)
    if res.returncode != 0:
        raise RuntimeError(f"flighttow {' '.join(args)} failed: {res.stderr.strip().splitlines()[-1:]}")
    return json.loads(res.stdout)


def docs(out_dir, *, window=(1600, 1000), max_kb: float = 500.0) -> list:
    """Make the flight, replay and equilibrium recordings and their screenshots (module docstring)."""
    out_dir = Path(out_dir)
    shots = []
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        sim = _flighttow("simulate", "--aircraft", "light", "--duration", "120", "--rrd", str(t / "flight.rrd"),
                         "--tlog", str(t / "flight.tlog"), "--out", str(t / "simulate"))
        _flighttow("replay", str(t / "flight.tlog"), "--rrd", str(t / "replay.rrd"))
        c = sim["commanded"]
        _flighttow("equilibrium", "--radius", f"{c['radius_m']:.6g}", "--omega", f"{c['omega_rad_s']:.6g}",
                   "--diameter-mm", f"{c['diameter_mm']:.6g}", "--rrd", str(t / "equilibrium.rrd"))
        for name in ("flight", "replay", "equilibrium"):
            shots.append(screenshot(t / f"{name}.rrd", out_dir / f"{name}.png", window=window, max_kb=max_kb))
    return shots


def main(argv=None) -> int:
    """Command line (module docstring); returns the exit status."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rrd", nargs="?", metavar="RECORDING.rrd", help="the recording to render")
    p.add_argument("--out", metavar="PNG", help="screenshot file (default: RECORDING with .png)")
    p.add_argument("--docs", action="store_true", help="make the documentation's recordings and screenshots")
    p.add_argument("--docs-dir", default=str(ROOT / "docs" / "img"), metavar="DIR", help="where --docs writes")
    p.add_argument("--window-size", default="1600x1000", metavar="WxH", help="viewer window and PNG size, pixels")
    p.add_argument("--max-kb", type=float, default=500.0, metavar="KB", help="warn above this PNG size")
    args = p.parse_args(argv)
    try:
        window = _size(args.window_size)
        if args.docs:
            out = docs(args.docs_dir, window=window, max_kb=args.max_kb)
        elif args.rrd:
            out = [screenshot(args.rrd, args.out or Path(args.rrd).with_suffix(".png"), window=window,
                              max_kb=args.max_kb)]
        else:
            raise UsageError("give RECORDING.rrd or --docs")
    except UsageError as exc:
        print(f"screenshot_rrd: {exc}", file=sys.stderr)
        return 2
    except (RuntimeError, subprocess.TimeoutExpired) as exc:
        print(f"screenshot_rrd: {exc}", file=sys.stderr)
        return 1
    for s in out:
        print(f"{s['path']}: {s['width']}x{s['height']}, {s['bytes'] / 1024:.0f} KB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
