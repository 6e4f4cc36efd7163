#!/usr/bin/env python3
"""The pavedem command line and the files of its run folder (docs/config.md).

Run by CTest with Debian's /usr/bin/python3 (numpy, python3-vtk9). Environment: PAVEDEM = the built binary,
PAVEDEM_SOURCE_DIR = the repository root. Every function named test_* below is one check; the script prints one
line per check and ends with "N passed, M failed", exiting non-zero when any failed.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

from harness import run_tests, scene_text  # tests/py/harness.py: the shared runner

PAVEDEM = os.environ.get("PAVEDEM", "")
SOURCE_DIR = os.environ.get("PAVEDEM_SOURCE_DIR", "")
TMP = tempfile.mkdtemp(prefix="pavedem_cli_")

G = 9.81

# ---- scenes ---------------------------------------------------------------------------------------------------------

# Three spheres with given velocities and spins, a fill of ten more, a floor, a mould and a lid. What the checks
# expect of the run (positions, velocities, counts, the walls) is read from the scene with Python's own TOML reader.
MAIN = "glass_spheres_under_a_lid"
_main = tomllib.loads(scene_text(MAIN))
SPHERES = [(tuple(s["position"]), tuple(s["velocity"]), tuple(s["angular_velocity"]), s["radius"])
           for s in _main["sphere"]]  # position, velocity, angular velocity, radius
GLASS_DENSITY = _main["material"][0]["density"]
FILL_COUNT, FILL_RADIUS = _main["fill"][0]["count"], _main["fill"][0]["radius"]
FILL_VELOCITY = tuple(_main["fill"][0]["velocity"])
_walls = {w["name"]: w for w in _main["wall"]}
LID_Z, LID_R, MOULD_R = _walls["lid"]["point"][2], _walls["lid"]["radius"], _walls["mould"]["radius"]


def main_scene(duration=0.02, extra=""):
    """The main scene for `duration` s, with `extra` lines in its [output] table."""
    return scene_text(MAIN, ("duration = 0.02", f"duration = {duration}"),
                      ("vtk_every = 0.002\n", f"vtk_every = 0.002\n{extra}"))


# One sphere resting on a plane, damped so that it is still long before the end.
REST = scene_text("glass_sphere_resting_on_a_plane")
_rest = tomllib.loads(REST)
REST_RADIUS, REST_DENSITY = _rest["sphere"][0]["radius"], _rest["material"][0]["density"]

# The same with a sphere of negative radius.
BAD = scene_text("glass_sphere_resting_on_a_plane", ("radius = 0.005", "radius = -0.004"))

# ---- helpers --------------------------------------------------------------------------------------------------------


def write(name, text):
    path = os.path.join(TMP, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)
    return path


def pavedem(*args, cwd=None, timeout=120):
    return subprocess.run([PAVEDEM, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def expect(cond, what):
    if not cond:
        raise AssertionError(what)


def expect_rc(res, rc):
    expect(res.returncode == rc, f"exit code {res.returncode}, expected {rc}\nstdout:\n{res.stdout}\nstderr:\n{res.stderr}")


def close(a, b, rel=1e-8, abs_=1e-12):
    return abs(a - b) <= abs_ + rel * max(abs(a), abs(b))


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def line_of(text, needle):
    for k, line in enumerate(text.splitlines(), 1):
        if needle in line:
            return k
    raise ValueError(needle)


def read_vtp(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


_runs = {}


def run_once(key, scene_text, *extra):
    """Runs a scene once per key (several checks share a run); returns the run folder."""
    if key not in _runs:
        scene = write(f"{key}/scene.toml", scene_text)
        out = os.path.join(TMP, key, "out")
        res = pavedem("run", scene, "--out", out, "--threads", "1", *extra)
        expect_rc(res, 0)
        _runs[key] = out
    return _runs[key]


def sample_times(out, every, duration):
    """The sample times of a run, checked: one step near each multiple of `every` (within dt/2), then the final
    state at the end of the last step when that is not already a sample."""
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    dt, end = s["dt"], s["simulated_seconds"]
    _, rows = read_csv(os.path.join(out, "energy.csv"))
    times = [float(r[0]) for r in rows]
    k_max = int(math.floor(duration / every + 1e-9))
    for k in range(k_max + 1):
        expect(abs(times[k] - k * every) <= 0.5 * dt + 1e-12, f"sample {k} at {times[k]}, not near {k * every}")
    expect(close(times[-1], end), f"last sample at {times[-1]}, the run ended at {end}")
    expect(len(times) in (k_max + 1, k_max + 2), f"{len(times)} samples: {times}")
    return times


def main_run():
    return run_once("main", main_scene(duration=0.5), "--set", "simulation.duration=0.02")


# ---- pavedem check ----------------------------------------------------------------------------------------------------


def test_check_prints_what_would_run():
    scene = write("check/scene.toml", main_scene())
    res = pavedem("check", scene)
    expect_rc(res, 0)
    out = res.stdout
    expect(f"particles   {len(SPHERES) + FILL_COUNT} " in out, out)
    expect("time step" in out and "critical" in out, out)
    expect("duration    0.02 s" in out, out)
    expect("wall        floor: plane" in out and "mould: cylinder" in out and "lid: disc" in out, out)
    expect(out.strip().splitlines()[-1] == "ok", out)
    expect(not os.path.exists(os.path.join(TMP, "check", "runs")), "check wrote a run folder")


def test_check_applies_set_overrides():
    scene = write("check_set/scene.toml", main_scene())
    res = pavedem("check", scene, "--set", "simulation.duration=0.5", "sphere[0].radius=0.003")
    expect_rc(res, 0)
    expect("duration    0.5 s" in res.stdout, res.stdout)
    expect("radius 0.002 - 0.0035 m" in res.stdout, res.stdout)


def test_bad_scene_exits_2_naming_file_line_and_key():
    scene = write("bad/scene.toml", BAD)
    line = line_of(BAD, "radius = -0.004")
    for cmd in (["check", scene], ["run", scene, "--out", os.path.join(TMP, "bad", "out")]):
        res = pavedem(*cmd)
        expect_rc(res, 2)
        expect(f"{scene}:{line}: key 'sphere[0].radius'" in res.stderr, res.stderr)
        expect("expected a number > 0, got -0.004" in res.stderr, res.stderr)
    expect(not os.path.exists(os.path.join(TMP, "bad", "out", "summary.json")), "a bad scene was run")


def test_bad_set_and_missing_file_exit_2():
    scene = write("badset/scene.toml", main_scene())
    res = pavedem("check", scene, "--set", "sphere[7].radius=0.003")
    expect_rc(res, 2)
    expect("sphere[7]" in res.stderr, res.stderr)
    res = pavedem("check", scene, "--set", "simulation.duration")
    expect_rc(res, 2)
    expect("key=value" in res.stderr, res.stderr)
    res = pavedem("check", os.path.join(TMP, "badset", "nope.toml"))
    expect_rc(res, 2)
    expect("cannot open" in res.stderr, res.stderr)


def test_command_line_errors_exit_2():
    expect_rc(pavedem(), 2)  # no subcommand
    # No scene runs the built-in default (tests/py/test_gyratory.py); a bad --set on it is refused before it runs.
    expect_rc(pavedem("run", "--set", "gyratory.gyrations=0", cwd=TMP), 2)
    expect_rc(pavedem("run", "--bogus"), 2)
    expect_rc(pavedem("frobnicate", "x.toml"), 2)
    scene = write("cli/scene.toml", main_scene())
    expect_rc(pavedem("run", scene, "--threads", "0"), 2)
    expect_rc(pavedem("--help"), 0)
    res = pavedem("--version")
    expect_rc(res, 0)
    expect(res.stdout.strip() != "", "no version printed")


def test_unwritable_output_folder_exits_2():
    scene = write("unwritable/scene.toml", main_scene())
    blocker = write("unwritable/file", "not a folder\n")
    res = pavedem("run", scene, "--out", os.path.join(blocker, "out"), "--threads", "1")
    expect_rc(res, 2)
    expect("output folder" in res.stderr, res.stderr)


def test_docs_example_scene_is_valid():
    doc = os.path.join(SOURCE_DIR, "docs", "config.md")
    with open(doc) as f:
        text = f.read()
    example = text.split("## Complete example", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    scene = write("docs/compaction.toml", example)
    res = pavedem("check", scene)
    expect_rc(res, 0)
    expect("particles   400 " in res.stdout and "platen: disc" in res.stdout, res.stdout)


def test_every_example_scene_is_valid():
    # The papers' specimens (Wang et al. 2025, the SmartRock study 2021, Chen, Huang and Shu's five gradations) are
    # reproducible from example files; every scene under
    # examples/ (not its sensors/ folder of lab records and calibrations) must pass `pavedem check`, specimen built.
    folder = os.path.join(SOURCE_DIR, "examples")
    scenes = sorted(f for f in os.listdir(folder) if f.endswith(".toml"))
    for name in ["default.toml", "wang2025_ac.toml", "smartrock2021_ac20c.toml"] + [
            f"chen_huang_shu_{g}.toml" for g in ("upper", "mid", "lower", "sma", "superpave")]:
        expect(name in scenes, f"examples/{name} missing: {scenes}")
    for name in scenes:
        res = pavedem("check", os.path.join(folder, name))
        expect(res.returncode == 0, f"examples/{name}: rc {res.returncode}\n{res.stderr}")
        expect("particles " in res.stdout, f"examples/{name}: no particle count\n{res.stdout}")


# ---- pavedem run: the run folder ---------------------------------------------------------------------------------


def test_run_writes_particles_csv():
    out = main_run()
    header, rows = read_csv(os.path.join(out, "particles.csv"))
    expect(",".join(header) == "time,id,x,y,z,vx,vy,vz,wx,wy,wz", header)
    n = len(SPHERES) + FILL_COUNT
    times = sorted({float(r[0]) for r in rows})
    expect(len(rows) == n * len(times), f"{len(rows)} rows for {len(times)} samples of {n} particles")
    # --set simulation.duration=0.02 took effect (the file says 0.5).
    expect(np.allclose(times, sample_times(out, 0.002, 0.02), rtol=1e-8), times)
    first = [r for r in rows if float(r[0]) == 0.0]
    expect([int(r[1]) for r in first] == list(range(n)), "ids of the first sample")
    for (x, v, w, _), r in zip(SPHERES, first):
        got = [float(c) for c in r[2:]]
        expect(all(close(a, b) for a, b in zip(got, [*x, *v, *w])), f"t = 0 row {r} vs {x} {v} {w}")
    for r in first[len(SPHERES):]:
        expect(all(close(float(a), b) for a, b in zip(r[5:8], FILL_VELOCITY)), r)


def test_run_writes_energy_csv():
    out = main_run()
    header, rows = read_csv(os.path.join(out, "energy.csv"))
    expect(header[:3] == ["time", "kinetic", "rotational"], header)
    expect(header == ["time", "kinetic", "rotational", "potential", "elastic"], header)
    expect(len(rows) == len(sample_times(out, 0.002, 0.02)), len(rows))
    # At t = 0, the energies of the velocities and spins the scene gave.
    ke = rot = 0.0
    for _, v, w, r in SPHERES + [(None, FILL_VELOCITY, (0, 0, 0), FILL_RADIUS)] * FILL_COUNT:
        m = GLASS_DENSITY * 4.0 / 3.0 * math.pi * r**3
        ke += 0.5 * m * sum(c * c for c in v)
        rot += 0.5 * 0.4 * m * r * r * sum(c * c for c in w)
    expect(float(rows[0][0]) == 0.0, rows[0])
    expect(close(float(rows[0][1]), ke, 1e-7), f"kinetic {rows[0][1]} vs {ke}")
    expect(close(float(rows[0][2]), rot, 1e-7), f"rotational {rows[0][2]} vs {rot}")


def test_run_writes_walls_csv():
    out = main_run()
    header, rows = read_csv(os.path.join(out, "walls.csv"))
    expect(header[:8] == ["time", "wall", "fx", "fy", "fz", "x", "y", "z"], header)
    expect(header == ["time", "wall", "fx", "fy", "fz", "x", "y", "z", "tx", "ty", "tz", "contacts"], header)
    expect(len(rows) == 3 * len(sample_times(out, 0.002, 0.02)), len(rows))
    expect([r[1] for r in rows[:3]] == ["floor", "mould", "lid"], rows[:3])
    lid = [r for r in rows if r[1] == "lid"]
    expect(all(close(float(r[7]), LID_Z) for r in lid), "the lid does not move")


def test_run_writes_summary_json():
    out = main_run()
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    for key in ("particles", "steps", "simulated_seconds", "wall_seconds", "particle_steps_per_second"):
        expect(key in s, f"summary.json has no {key}: {sorted(s)}")
    expect(s["particles"] == len(SPHERES) + FILL_COUNT, s["particles"])
    dt = s["dt"]
    expect(s["steps"] == math.ceil(0.02 / dt - 1e-9), (s["steps"], dt))
    expect(close(s["simulated_seconds"], s["steps"] * dt, 1e-9), s["simulated_seconds"])
    expect(s["simulated_seconds"] >= 0.02 - 1e-12, s["simulated_seconds"])
    expect(s["wall_seconds"] > 0.0, s["wall_seconds"])
    expect(close(s["particle_steps_per_second"], s["particles"] * s["steps"] / s["wall_seconds"], 1e-9),
           s["particle_steps_per_second"])
    expect(s["threads"] == 1, s["threads"])
    expect(s["dt_auto"] is True and close(dt, 0.2 * s["dt_critical"]), (dt, s["dt_critical"]))


def test_run_keeps_its_scene_and_ends_with_the_analysis():
    out = main_run()
    with open(os.path.join(out, "scene_used.toml")) as f:
        text = f.read()
    expect(text.startswith("# The scene of this run: "), text[:200])
    expect("[simulation]" in text, text[:400])
    for name in ("analysis.json", "report.html"):
        expect(os.path.getsize(os.path.join(out, name)) > 100, name)
    with open(os.path.join(out, "report.html")) as f:
        page = f.read()
    expect("Inputs used" in page and "scene_used.toml" in page, "report.html does not show the scene")


def test_run_writes_vtk_matching_the_csv():
    out = main_run()
    pvd = ET.parse(os.path.join(out, "particles.pvd")).getroot()
    expect(pvd.get("type") == "Collection", pvd.attrib)
    sets = pvd.findall("./Collection/DataSet")
    for d in sets:
        expect(os.path.isfile(os.path.join(out, d.get("file"))), f"{d.get('file')} listed but missing")
    times = [float(d.get("timestep")) for d in sets]
    # vtk_every = every: a snapshot at every sample.
    expect(np.allclose(times, sample_times(out, 0.002, 0.02), rtol=1e-8), times)

    header, rows = read_csv(os.path.join(out, "particles.csv"))
    t_last = max(float(r[0]) for r in rows)
    expect(close(times[-1], t_last), f"last VTK at {times[-1]}, last CSV rows at {t_last}")
    last = sorted((r for r in rows if close(float(r[0]), times[-1])), key=lambda r: int(r[1]))
    csv_vals = np.array([[float(c) for c in r[2:]] for r in last])

    poly = read_vtp(os.path.join(out, sets[-1].get("file")))
    n = len(SPHERES) + FILL_COUNT
    expect(poly.GetNumberOfPoints() == n, poly.GetNumberOfPoints())
    expect(poly.GetNumberOfVerts() == n, poly.GetNumberOfVerts())
    pd = poly.GetPointData()
    for name in ("radius", "velocity", "angular_velocity", "id", "material"):
        expect(pd.GetArray(name) is not None, f"no point-data array {name}")
    ids = vtk_to_numpy(pd.GetArray("id"))
    expect(list(ids) == [int(r[1]) for r in last], ids)
    pts = vtk_to_numpy(poly.GetPoints().GetData())
    vel = vtk_to_numpy(pd.GetArray("velocity"))
    omg = vtk_to_numpy(pd.GetArray("angular_velocity"))
    rad = vtk_to_numpy(pd.GetArray("radius"))
    expect(pts.shape == (n, 3) and vel.shape == (n, 3) and omg.shape == (n, 3) and rad.shape == (n,),
           (pts.shape, vel.shape, omg.shape, rad.shape))
    # The CSV keeps 9 significant digits.
    for got, want, what in ((pts, csv_vals[:, 0:3], "position"), (vel, csv_vals[:, 3:6], "velocity"),
                            (omg, csv_vals[:, 6:9], "angular_velocity")):
        expect(np.allclose(got, want, rtol=1e-8, atol=1e-12), f"{what}: VTK\n{got}\nCSV\n{want}")
    expect(np.allclose(rad, [r for *_, r in SPHERES] + [FILL_RADIUS] * FILL_COUNT, rtol=0, atol=0), rad)
    expect(set(vtk_to_numpy(pd.GetArray("material"))) == {0}, "material index")
    # The first snapshot is the scene as given.
    first = read_vtp(os.path.join(out, sets[0].get("file")))
    p0 = vtk_to_numpy(first.GetPoints().GetData())
    expect(np.allclose(p0[: len(SPHERES)], [x for x, *_ in SPHERES], rtol=0, atol=1e-15), p0[:3])


def test_run_writes_walls_vtk():
    out = main_run()
    pvd = ET.parse(os.path.join(out, "walls.pvd")).getroot()
    sets = pvd.findall("./Collection/DataSet")
    expect(len(sets) == len(sample_times(out, 0.002, 0.02)), f"{len(sets)} wall snapshots")
    for d in sets:
        expect(os.path.isfile(os.path.join(out, d.get("file"))), f"{d.get('file')} listed but missing")
    poly = read_vtp(os.path.join(out, sets[-1].get("file")))
    expect(poly.GetNumberOfPolys() > 0, "no triangles")
    pts = vtk_to_numpy(poly.GetPoints().GetData())
    wall = vtk_to_numpy(poly.GetPointData().GetArray("wall"))
    expect(len(wall) == len(pts), (len(wall), len(pts)))
    expect(set(wall) == {0, 1, 2}, set(wall))
    floor, mould, lid = pts[wall == 0], pts[wall == 1], pts[wall == 2]
    expect(np.allclose(floor[:, 2], 0.0, atol=1e-15), floor)  # on the plane z = 0
    rho = np.hypot(mould[:, 0], mould[:, 1])
    expect(np.allclose(rho, MOULD_R, rtol=1e-12), rho)  # on the cylinder
    expect(np.allclose(sorted(set(np.round(mould[:, 2], 12))), [0.0, 0.08]), "mould ends at z = 0 and 0.08")
    expect(np.allclose(lid[:, 2], LID_Z, atol=1e-15) and np.hypot(lid[:, 0], lid[:, 1]).max() <= LID_R * (1 + 1e-12),
           lid)
    conn = vtk_to_numpy(poly.GetPolys().GetConnectivityArray())
    expect(conn.min() >= 0 and conn.max() < len(pts), "triangle corners out of range")


def test_particle_ids_limit_the_rows():
    out = run_once("ids", main_scene(extra="particle_ids = [2, 0, 7]"))
    _, rows = read_csv(os.path.join(out, "particles.csv"))
    by_time = {}
    for r in rows:
        by_time.setdefault(r[0], []).append(int(r[1]))
    expect(len(by_time) == len(sample_times(out, 0.002, 0.02)), len(by_time))
    for t, ids in by_time.items():
        expect(sorted(ids) == [0, 2, 7], f"t = {t}: ids {ids}")
    # The VTK snapshots keep every particle.
    pvd = ET.parse(os.path.join(out, "particles.pvd")).getroot()
    poly = read_vtp(os.path.join(out, pvd.findall("./Collection/DataSet")[-1].get("file")))
    expect(poly.GetNumberOfPoints() == len(SPHERES) + FILL_COUNT, poly.GetNumberOfPoints())


def test_particles_false_writes_no_particles_csv():
    out = run_once("noparticles", main_scene(extra="particles = false\nvtk_every = 0").replace("vtk_every = 0.002\n", ""))
    expect(not os.path.exists(os.path.join(out, "particles.csv")), "particles.csv written")
    expect(not os.path.exists(os.path.join(out, "particles.pvd")), "VTK written with vtk_every = 0")
    for f in ("energy.csv", "walls.csv", "summary.json"):
        expect(os.path.isfile(os.path.join(out, f)), f"{f} missing")


def test_default_output_folder_is_runs_scene_name():
    folder = os.path.join(TMP, "default")
    write("default/myscene.toml", main_scene(duration=0.002))
    res = pavedem("run", "myscene.toml", "--threads", "1", cwd=folder)
    expect_rc(res, 0)
    expect(os.path.isfile(os.path.join(folder, "runs", "myscene", "summary.json")), os.listdir(folder))


def test_threads_do_not_change_the_results():
    scene = write("threads/scene.toml", main_scene())
    outs = []
    for n in ("1", "3"):
        out = os.path.join(TMP, "threads", "out" + n)
        expect_rc(pavedem("run", scene, "--out", out, "--threads", n), 0)
        outs.append(out)
    for f in ("particles.csv", "walls.csv", "energy.csv"):
        with open(os.path.join(outs[0], f)) as a, open(os.path.join(outs[1], f)) as b:
            expect(a.read() == b.read(), f"{f} differs between 1 and 3 threads")


def test_sphere_at_rest_on_a_plane_carries_its_weight():
    out = run_once("rest", REST)
    header, rows = read_csv(os.path.join(out, "walls.csv"))
    fz = header.index("fz")
    m = REST_DENSITY * 4.0 / 3.0 * math.pi * REST_RADIUS**3
    last = rows[-1]
    expect(last[1] == "floor", last)
    # The particles push the floor down: fz = -m g (the force on the wall, world frame).
    expect(abs(float(last[fz]) + m * G) <= 1e-6 * m * G, f"fz = {last[fz]}, m g = {m * G}")
    expect(abs(float(last[header.index("fx")])) < 1e-12 and abs(float(last[header.index("fy")])) < 1e-12, last)
    expect(int(last[header.index("contacts")]) == 1, last)
    _, prow = read_csv(os.path.join(out, "particles.csv"))
    expect(abs(float(prow[-1][7])) < 1e-9, f"still moving: vz = {prow[-1][7]}")


def test_unstable_scene_exits_3():
    # Explicit viscous damping is unstable when its rate times dt is well above 2: 1e7 1/s at dt ~ 1e-4 s.
    scene = write("unstable/scene.toml", scene_text("glass_sphere_resting_on_a_plane",
                                                    ("viscous_damping = 40.0", "viscous_damping = 1.0e7")))
    out = os.path.join(TMP, "unstable", "out")
    res = pavedem("run", scene, "--out", out, "--threads", "1")
    expect_rc(res, 3)
    expect("simulation failed" in res.stderr and "non-finite" in res.stderr, res.stderr)
    # What was written before the failure stays readable.
    header, rows = read_csv(os.path.join(out, "particles.csv"))
    expect(",".join(header) == "time,id,x,y,z,vx,vy,vz,wx,wy,wz" and rows and float(rows[0][0]) == 0.0, rows[:1])


# ---- runner -----------------------------------------------------------------------------------------------------------


if __name__ == "__main__":
    sys.exit(run_tests(globals(), TMP, PAVEDEM))
