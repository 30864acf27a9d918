"""Make the screenshots in docs/: the Rerun viewer on env2 at a step in the middle, the
reactive run's last step (its warnings), and the report pages in headless Chromium.

Run from the repository root::

    python docs/make_screenshots.py            # writes docs/*.png

It plans env2 (Fuzzy-GK and --reactive) and one large MovingAI map, records them to MCAP
and Rerun, opens each .rrd in a headless Rerun viewer (``rerun.experimental.ViewerClient``:
no window, no pointer, so no hover tooltip), moves the time cursor to the step wanted and
saves what the viewer shows; then it writes ``fuzzygk report`` pages and screenshots them
with headless Chromium. Needs a Vulkan driver for the viewer (Debian: mesa-vulkan-drivers,
the software rasterizer will do) and Chromium (Debian: chromium). Only the docs need this;
the tests do not.
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: (name, plan arguments) of the runs recorded.
RUNS = {
    "env2": ["maps/env2.yaml"],
    "env2-reactive": ["maps/env2.yaml", "--reactive"],
    "orz900d": [
        "data/movingai/orz900d.map",
        *("--start", "190", "538", "--goal", "1257", "413"),
        *("--length", "2", "--width", "2", "--max-speed", "3", "--max-acceleration", "1"),
        *("--goal-radius", "5"),
    ],
}


def fuzzygk(*args: str, ok=(0,)) -> None:
    """Run ``fuzzygk ARGS`` from the repository root; an exit status not in ``ok`` fails."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-m", "fuzzygk.cli", *args]
    res = subprocess.run(cmd, cwd=REPO, env=env, stdout=subprocess.DEVNULL)
    if res.returncode not in ok:
        raise SystemExit(f"{' '.join(cmd)}: exit status {res.returncode}")


def record(work: Path) -> dict[str, tuple[Path, Path]]:
    """Plan every run of :data:`RUNS`: name -> (mcap, rrd)."""
    out = {}
    for name, args in RUNS.items():
        mcap, rrd = work / f"{name}.mcap", work / f"{name}.rrd"
        rec = ("--mcap", str(mcap), "--rrd", str(rrd))
        fuzzygk("plan", *args, "--rows", "0", "--no-timings", *rec, ok=(0, 1))  # 1: failed
        out[name] = (mcap, rrd)
    return out


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rerun_screenshot(rrd: Path, png: Path, step: int | None) -> None:
    """What the Rerun viewer shows of ``rrd`` with its time cursor at ``step`` (default:
    the middle step), paused."""
    from rerun.experimental import ViewerClient

    viewer = ViewerClient.spawn(headless=True, port=_free_port(), hide_welcome_screen=True)
    try:
        viewer.open([str(rrd)])
        timeline = _wait_for_steps(viewer)
        at = step if step is not None else (timeline.start + timeline.end) // 2
        viewer.set_time("step", sequence=at, play_state="paused")
        time.sleep(12.0)  # the viewer's start-up notifications fade out
        png.write_bytes(viewer.take_screenshot())
        print(f"{png}: {rrd.name} at step {at}")
    finally:
        viewer.quit()


def _wait_for_steps(viewer, timeout: float = 60.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        state = viewer.get_state()
        if not state.loading and state.recordings:
            for tl in state.recordings[0].timelines:
                if tl.name == "step":
                    return tl
        time.sleep(0.5)
    raise RuntimeError("the viewer did not load the recording")


def chromium_screenshot(page: Path, png: Path, height: int) -> None:
    exe = next(
        (e for e in ("chromium", "chromium-browser", "google-chrome") if shutil.which(e)), None
    )
    if exe is None:
        raise SystemExit("needs Chromium (Debian: apt-get install chromium)")
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                exe,
                *("--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"),
                *("--disable-background-networking", "--disable-component-update"),
                *("--disable-sync", "--no-first-run", f"--user-data-dir={profile}"),
                f"--screenshot={png}",
                f"--window-size=1400,{height}",
                page.as_uri(),
            ],
            check=True,
            capture_output=True,
        )
    print(f"{png}: {page}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=REPO / "docs", help="where the PNGs go")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="fuzzygk-docs-") as tmp:
        work = Path(tmp)
        runs = record(work)
        rerun_screenshot(runs["env2"][1], args.out / "rerun_env2.png", None)
        rerun_screenshot(runs["env2-reactive"][1], args.out / "rerun_env2_reactive.png", 11)
        fuzzygk("report", str(runs["env2"][0]), "--out", str(work / "report"))
        chromium_screenshot(work / "report" / "report.html", args.out / "report_env2.png", 2600)
        mcaps = [str(runs[n][0]) for n in RUNS]
        fuzzygk("report", *mcaps, "--out", str(work / "compare"))
        chromium_screenshot(work / "compare" / "report.html", args.out / "report_compare.png", 1850)
    return 0


if __name__ == "__main__":
    sys.exit(main())
