"""Optimisers, g2o files and marginals: GTSAM's Pose2SLAMExample_g2o flow, parity with GTSAM's wheel
on M3500 and sphere2500, the report, the interpreter released while Rust solves."""

import threading
import time

import gtsam
import numpy as np
import pytest

import dgpmp2.factorgraph as fg

from conftest import DATA


def anchored(lib, name):
    """GTSAM's Pose2SLAMExample_g2o: the file's graph, a prior of variance 1e-6 on vertex 0."""
    is3D = name in ("sphere2500", "parking-garage")
    graph, initial = lib.readG2o(str(DATA / f"{name}.g2o"), is3D)
    if is3D:
        graph.add(lib.PriorFactorPose3(0, initial.atPose3(0), lib.noiseModel.Isotropic.Variance(6, 1e-6)))
    else:
        graph.add(lib.PriorFactorPose2(0, initial.atPose2(0), lib.noiseModel.Isotropic.Variance(3, 1e-6)))
    return graph, initial


OPTIMIZERS = {
    "lm": ("LevenbergMarquardtOptimizer", "LevenbergMarquardtParams"),
    "gn": ("GaussNewtonOptimizer", "GaussNewtonParams"),
    "dogleg": ("DoglegOptimizer", "DoglegParams"),
}


def run(lib, name, method):
    graph, initial = anchored(lib, name)
    optimizer, params = OPTIMIZERS[method]
    o = getattr(lib, optimizer)(graph, initial, getattr(lib, params)())
    result = o.optimize()
    return graph, result, o


@pytest.mark.parametrize("name,method", [("M3500", "lm"), ("M3500", "gn"), ("M3500", "dogleg"), ("sphere2500", "lm"), ("sphere2500", "gn")])
def test_parity_with_gtsam(name, method):
    graph, ours, o = run(fg, name, method)
    ggraph, theirs, _ = run(gtsam, name, method)
    ours_error, their_error = graph.error(ours), ggraph.error(theirs)
    assert ours_error == pytest.approx(their_error, rel=1e-6)
    # the estimates agree pose by pose (GTSAM's at the same keys, read through our classes)
    worst = 0.0
    for k in ours.keys():
        if name == "M3500":
            q = theirs.atPose2(k)
            worst = max(worst, float(np.abs(ours.atPose2(k).localCoordinates(fg.Pose2(q.x(), q.y(), q.theta()))).max()))
        else:
            worst = max(worst, float(np.abs(ours.atPose3(k).localCoordinates(fg.Pose3(theirs.atPose3(k).matrix()))).max()))
    assert worst < 1e-4
    r = o.report()
    assert r["final_error"] == pytest.approx(ours_error, rel=1e-12) and r["converged"]
    assert r["iterations"] == o.iterations() > 0 and set(r["times"]) == {"symbolic", "linearize", "solve", "error", "total"}


def test_reference_errors():
    assert run(fg, "M3500", "lm")[0].error(run(fg, "M3500", "lm")[1]) == pytest.approx(68.957, abs=1e-3)
    graph, result, _ = run(fg, "sphere2500", "lm")
    assert graph.error(result) == pytest.approx(675.701, abs=1e-3)


def test_write_and_read_back(tmp_path):
    graph, result, _ = run(fg, "M3500", "lm")
    out = tmp_path / "M3500_out.g2o"
    fg.writeG2o(graph, result, str(out))
    g2, v2 = fg.readG2o(str(out), False)
    assert len(g2) == len(graph) - 1 and v2.size() == result.size()  # the prior is not a g2o edge
    g2.add(graph[len(graph) - 1])
    assert g2.error(v2) == pytest.approx(graph.error(result), rel=1e-6)
    poses = fg.utilities.extractPose2(v2)
    assert poses.shape == (3500, 3)
    # GTSAM reads what we wrote
    gg, gv = gtsam.readG2o(str(out), False)
    assert gg.size() == len(g2) - 1 and gv.size() == v2.size()


def test_g2o_errors(tmp_path):
    with pytest.raises(OSError, match="nothing.g2o"):
        fg.readG2o(str(tmp_path / "nothing.g2o"))
    bad = tmp_path / "bad.g2o"
    bad.write_text("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0\n")
    with pytest.raises(ValueError, match="g2o line 2"):
        fg.readG2o(str(bad))
    bad.write_text("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n")
    with pytest.raises(ValueError, match="refers to vertex 1, which has no VERTEX_SE2"):
        fg.readG2o(str(bad))
    with pytest.raises(ValueError, match="is3D"):
        fg.readG2o(str(DATA / "M3500.g2o"), True)


def pose2_slam(lib):
    """GTSAM's Pose2SLAMExample: five poses, a loop closure."""
    g = lib.NonlinearFactorGraph()
    g.add(lib.PriorFactorPose2(1, lib.Pose2(0.0, 0.0, 0.0), lib.noiseModel.Diagonal.Sigmas(np.array([0.3, 0.3, 0.1]))))
    odo = lib.noiseModel.Diagonal.Sigmas(np.array([0.2, 0.2, 0.1]))
    for a, b, m in [(1, 2, (2, 0, 0)), (2, 3, (2, 0, np.pi / 2)), (3, 4, (2, 0, np.pi / 2)), (4, 5, (2, 0, np.pi / 2)), (5, 2, (2, 0, np.pi / 2))]:
        g.add(lib.BetweenFactorPose2(a, b, lib.Pose2(*m), odo))
    v = lib.Values()
    for k, p in enumerate([(0.5, 0.0, 0.2), (2.3, 0.1, -0.2), (4.1, 0.1, np.pi / 2), (4.0, 2.0, np.pi), (2.1, 2.1, -np.pi / 2)], start=1):
        v.insert(k, lib.Pose2(*p))
    return g, v


def test_marginals_match_gtsam():
    g, v = pose2_slam(fg)
    result = fg.LevenbergMarquardtOptimizer(g, v).optimize()
    gg, gv = pose2_slam(gtsam)
    gresult = gtsam.LevenbergMarquardtOptimizer(gg, gv).optimize()
    ours, theirs = fg.Marginals(g, result), gtsam.Marginals(gg, gresult)
    for k in range(1, 6):
        np.testing.assert_allclose(ours.marginalCovariance(k), theirs.marginalCovariance(k), atol=1e-9)
    joint = ours.jointMarginalCovariance([2, 5])
    np.testing.assert_allclose(joint[:3, :3], theirs.marginalCovariance(2), atol=1e-9)
    np.testing.assert_allclose(joint[:3, 3:], theirs.jointMarginalCovariance([2, 5]).at(2, 5), atol=1e-9)
    np.testing.assert_allclose(ours.marginalInformation(3) @ ours.marginalCovariance(3), np.eye(3), atol=1e-9)


def test_an_unconstrained_variable_is_named():
    g, v = pose2_slam(fg)
    v.insert(fg.X(9), fg.Pose2())
    g.add(fg.PriorFactorPoint2(fg.L(1), [1.0, 2.0], fg.noiseModel.Isotropic.Sigma(2, 0.1)))
    v.insert(fg.L(1), [1.0, 2.0])
    g2 = fg.NonlinearFactorGraph([f for f in g][1:])  # the prior on pose 1 removed: the chain floats
    with pytest.raises(fg.IndeterminantLinearSystemError, match="at variable [1-5]"):
        fg.GaussNewtonOptimizer(g2, v).optimize()


def test_params_setters_and_verbosity(capfd):
    p = fg.LevenbergMarquardtParams()
    p.setMaxIterations(2)
    p.setlambdaInitial(1e-3)
    p.setRelativeErrorTol(1e-12)
    p.setAbsoluteErrorTol(1e-12)
    p.setVerbosity("TERMINATION")
    assert p.max_iterations == 2 and p.getMaxIterations() == 2 and p.lambda_initial == 1e-3
    g, v = pose2_slam(fg)
    o = fg.LevenbergMarquardtOptimizer(g, v, p)
    assert o.error() == pytest.approx(g.error(v)) and o.iterations() == 0 and o.report() is None
    o.optimize()
    assert o.iterations() == 2 and o.report()["stop_reason"] == "MaxIterations"
    assert "MaxIterations after 2 iterations" in capfd.readouterr().out
    p.time_budget_s = -1.0
    with pytest.raises(ValueError, match="time_budget_s = -1"):
        fg.LevenbergMarquardtOptimizer(g, v, p).optimize()
    d = fg.DoglegParams()
    d.setDeltaInitial(-2.0)
    with pytest.raises(ValueError, match="delta"):
        fg.DoglegOptimizer(g, v, d).optimize()


def test_the_interpreter_runs_while_rust_solves():
    graph, initial = anchored(fg, "sphere2500")
    params = fg.GaussNewtonParams()
    params.setMaxIterations(40)
    params.setRelativeErrorTol(0.0)
    params.setAbsoluteErrorTol(0.0)
    done = []
    t = threading.Thread(target=lambda: done.append(fg.GaussNewtonOptimizer(graph, initial, params).optimize()))
    ticks = 0
    start = time.perf_counter()
    t.start()
    while t.is_alive():
        ticks += 1
        time.sleep(0.001)
    elapsed = time.perf_counter() - start
    assert done and elapsed > 0.05
    # holding the interpreter for the whole solve would leave this thread one or two ticks
    assert ticks > 10, (ticks, elapsed)
