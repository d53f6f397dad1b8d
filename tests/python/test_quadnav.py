"""The Python module: every function, bad input, and the same flight as the program."""
import csv
import json
import os
import pathlib
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import quadnav

SRC = pathlib.Path(os.environ["SRC"])
COURSE = str(SRC / "courses/default.json")


def test_load_course_and_its_json():
    c = quadnav.load_course(COURSE)
    assert c.name == "default"
    assert c.obstacles == 4
    assert c.steps == 100
    again = quadnav.course_from_json(c.to_json())
    assert json.loads(again.to_json()) == json.loads(c.to_json())


def test_a_bad_course_raises_value_error_listing_every_problem():
    doc = json.loads(pathlib.Path(COURSE).read_text())
    doc["target"]["tolerence"] = doc["target"].pop("tolerance")
    doc["obstacles"][0]["semi_axes"] = [0.5, -0.2]
    with pytest.raises(ValueError) as e:
        quadnav.course_from_json(json.dumps(doc))
    assert "target.tolerence: unknown key" in str(e.value)
    assert "obstacles[0].semi_axes[1]: must be > 0, got -0.2" in str(e.value)
    with pytest.raises(ValueError, match="JSON syntax error"):
        quadnav.course_from_json("{")
    with pytest.raises(ValueError):
        quadnav.load_course(str(SRC / "no-such-course.json"))


def test_plan_returns_waypoints_from_start_to_target():
    c = quadnav.load_course(COURSE)
    p = quadnav.plan(c, resolution=0.1)
    doc = json.loads(c.to_json())
    assert p.ndim == 2 and p.shape[1] == 3 and p.shape[0] >= 2
    np.testing.assert_allclose(p[0], doc["start"]["position"], atol=1e-9)
    np.testing.assert_allclose(p[-1], doc["target"]["position"], atol=1e-9)
    with pytest.raises(ValueError):
        quadnav.plan(c, resolution=0.0)
    doc["obstacles"] = [{"type": "elliptic_cylinder", "center": [5.0, 3.0],
                         "semi_axes": [0.03, 2.0], "top_z": -10.0}]
    thin = quadnav.course_from_json(json.dumps(doc))
    with pytest.raises(RuntimeError, match=r"crosses obstacles\[0\]"):
        quadnav.plan(thin, resolution=0.5)
    assert quadnav.plan(thin, resolution=0.1).shape[1] == 3


def test_solve_gives_states_inputs_and_the_summary_of_quadnav_solve():
    c = quadnav.load_course(str(SRC / "courses/rotated.json"))
    r = quadnav.solve(c, solver="riccati")
    assert r.success
    assert r.states.shape == (101, 12) and r.inputs.shape == (100, 4)
    assert r.summary["solver"] == "riccati" and r.summary["status"] == "success"
    assert r.summary["riccati_threads"] == 1
    assert r.summary["collision_free"] and r.summary["iterations"] > 0
    with pytest.raises(ValueError, match="solver must be"):
        quadnav.solve(c, solver="sqpx")


def test_fly_matches_the_program_bit_for_bit(tmp_path):
    c = quadnav.load_course(COURSE)
    r = quadnav.fly(c, perturb=0.2, seed=3, noise="default", solver="riccati")
    assert r.success and r.summary["success"]
    assert r.plant_columns[:4] == ["t", "px", "py", "pz"]
    assert r.plant.shape == (1001, 17)
    assert len(r.steps["t"]) == 100 and r.steps["status"][0] in ("success", "acceptable")
    subprocess.run([os.environ["QUADNAV"], "fly", COURSE, "--perturb", "0.2", "--seed", "3",
                    "--no-report", "--out", str(tmp_path)], check=True, capture_output=True)
    with open(tmp_path / "plant.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == r.plant_columns
    program = np.array([[float(v) for v in row] for row in rows[1:]])
    assert np.array_equal(program, r.plant)  # bit for bit
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("success", "failures", "reached_at_s", "min_clearance_m", "effort",
                "params_true", "params_estimated", "identifiable", "control", "seed"):
        assert summary[key] == r.summary[key], key
    # The module's Riccati solver takes one thread (its callers run flights side by side), the
    # program's the cores it may run on: the same flight, bit for bit, either way.
    assert r.summary["compute"]["riccati_threads"] == 1
    assert summary["compute"]["riccati_threads"] >= 1


def test_solver_options_as_the_program_takes_them(tmp_path):
    c = quadnav.load_course(COURSE)
    tight = {k: 1e-8 for k in ("tol", "constr_viol_tol", "dual_inf_tol", "compl_inf_tol")}
    loose, fine = quadnav.solve(c), quadnav.solve(c, riccati=tight, max_iter=1000)
    assert fine.success and fine.summary["iterations"] > loose.summary["iterations"]
    args = [f"--riccati={k}={v}" for k, v in tight.items()]
    subprocess.run([os.environ["QUADNAV"], "solve", COURSE, *args, "--max-iter", "1000", "--out",
                    str(tmp_path)], check=True, capture_output=True)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["objective"] == fine.summary["objective"]
    assert summary["iterations"] == fine.summary["iterations"]
    f = quadnav.fly(c, solver="rti", sqp={"rti_damping": 5}, riccati={"threads": 2})
    assert f.success and f.summary["compute"]["riccati_threads"] == 2
    for bad, word in ((dict(riccati={"toll": 1}), "unknown option 'toll'"),
                      (dict(solver="ipopt", riccati={"tol": 1}), "apply to solver 'riccati'"),
                      (dict(solver="sqp", sqp={"qp_tol": -1}), "qp_tol"),
                      (dict(solver="ipopt", ipopt={"tol": "nan"}), "IPOPT option 'tol'")):
        with pytest.raises(ValueError, match=word):
            quadnav.solve(c, **bad)


def test_faults_and_estimated_conditions_as_the_program_flies_them(tmp_path):
    c = quadnav.load_course(COURSE)
    args = dict(perturb=0.1, seed=2, rotor_fault="2:0.7@3.0", wind=2.0, outliers=0.05,
                dropout=0.1, estimate="rotors,wind")
    r = quadnav.fly(c, **args)
    assert r.success
    assert r.summary["control"]["estimate"] == "rotors,wind"
    assert r.summary["control"]["faults"] == {"rotor_fault": "2:0.7@3.0", "wind_mps": 2.0,
                                              "outliers": 0.05, "dropout": 0.1}
    subprocess.run([os.environ["QUADNAV"], "fly", COURSE, "--perturb", "0.1", "--seed", "2",
                    "--rotor-fault", "2:0.7@3.0", "--wind", "2", "--outliers", "0.05",
                    "--dropout", "0.1", "--estimate", "rotors,wind", "--no-report", "--out",
                    str(tmp_path)], check=True, capture_output=True)
    with open(tmp_path / "plant.csv") as f:
        program = np.array([[float(v) for v in row] for row in list(csv.reader(f))[1:]])
    assert np.array_equal(program, r.plant)  # bit for bit
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("success", "params_true", "params_estimated", "control", "estimator"):
        assert summary[key] == r.summary[key], key
    for bad, word in ((dict(rotor_fault="5:0.5@1"), "rotor_fault"), (dict(wind=-1.0), "wind"),
                      (dict(outliers=float("nan")), "outliers"), (dict(dropout=2.0), "dropout"),
                      (dict(estimate="rotor"), "estimate")):
        with pytest.raises(ValueError, match=word):
            quadnav.fly(c, **bad)


def test_the_real_time_iteration_reports_its_phases():
    c = quadnav.load_course(COURSE)
    r = quadnav.fly(c, perturb=0.2, seed=3, solver="rti", hessian="gauss-newton")
    assert r.success and r.summary["control"]["solver"] == "rti"
    assert r.steps["solver_status"][1] == "rti_step"
    assert (r.steps["qp_iterations"][1:] > 0).all()
    assert (r.steps["feedback_s"] <= r.steps["solve_time_s"]).all()
    assert r.summary["compute"]["feedback_p99_s"] <= r.summary["compute"]["step_max_s"]


def test_fly_rejects_bad_options():
    c = quadnav.load_course(COURSE)
    with pytest.raises(ValueError, match="noise"):
        quadnav.fly(c, noise="loud")
    with pytest.raises(ValueError, match="delay"):
        quadnav.fly(c, delay="0")
    with pytest.raises(ValueError, match="perturb"):
        quadnav.fly(c, perturb=2.0)
    with pytest.raises(ValueError, match="perturb"):
        quadnav.fly(c, perturb=float("nan"))
    with pytest.raises(ValueError, match="input_noise"):
        quadnav.fly(c, input_noise=float("nan"))
    with pytest.raises(ValueError, match="resolution"):
        quadnav.plan(c, resolution=float("inf"))
    with pytest.raises(ValueError, match="max_iter"):
        quadnav.solve(c, max_iter=0)
    with pytest.raises(ValueError, match="presolve"):
        quadnav.fly(c, presolve=-1)
    with pytest.raises(ValueError, match="ekf_input_noise"):
        quadnav.fly(c, input_noise=0.01, ekf_input_noise=-1.0)


def test_the_filter_assumes_the_input_noise_unless_told():
    c = quadnav.load_course(COURSE)
    r = quadnav.fly(c, perturb=0.2, seed=1, input_noise=0.01)
    assert r.success and r.summary["estimator"]["input_noise"] == 0.01
    r = quadnav.fly(c, perturb=0.2, seed=1, input_noise=0.01, ekf_input_noise=0.0)
    assert not r.success and r.summary["estimator"]["input_noise"] == 0.0


def test_a_presolved_flight_matches_the_program(tmp_path):
    c = quadnav.load_course(COURSE)
    r = quadnav.fly(c, perturb=0.2, seed=3, presolve=80)
    assert r.summary["compute"]["presolve_iterations"] > 0
    assert r.steps["iterations"][0] < 10  # step 0 warm from the presolve
    subprocess.run([os.environ["QUADNAV"], "fly", COURSE, "--perturb", "0.2", "--seed", "3",
                    "--presolve", "80", "--no-report", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    with open(tmp_path / "plant.csv") as f:
        program = np.array([[float(v) for v in row] for row in list(csv.reader(f))[1:]])
    assert np.array_equal(program, r.plant)  # bit for bit
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["control"] == r.summary["control"] and summary["control"]["presolve"] == 80


def test_flights_run_in_parallel_threads():
    c = quadnav.load_course(str(SRC / "courses/flyover.json"))
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda s: quadnav.fly(c, seed=s), [1, 2]))
    assert all(r.success for r in results)
    alone = quadnav.fly(c, seed=2)
    assert np.array_equal(alone.plant, results[1].plant)


def test_functions_have_docstrings():
    for f in (quadnav.load_course, quadnav.course_from_json, quadnav.plan, quadnav.solve,
              quadnav.fly):
        assert f.__doc__ and len(f.__doc__) > 40
