"""Tests of the Python module against the library's own behaviour and hand-computed values."""
import json
import math

import numpy as np
import pytest

import coactive


@pytest.fixture(scope="module")
def world():
    return coactive.World(coactive.builtin_scene("default"))


@pytest.fixture(scope="module")
def candidates(world):
    return world.sample(count=6, seed=3)


def test_scenes():
    names = coactive.builtin_scene_names()
    assert "default" in names and "baxter-checkout" in names
    scene = coactive.builtin_scene("default")
    assert scene.name == "kitchen-cup-past-laptop"
    assert scene.held_attributes == ["liquid"]
    assert [o["name"] for o in scene.objects][:2] == ["kitchen_table", "laptop"]
    assert scene.objects[1]["attributes"] == ["electronic"]
    # The file format round-trips through a dict.
    again = coactive.parse_scene(scene.to_json())
    assert again.to_json() == scene.to_json()
    with pytest.raises(coactive.InputError, match="moon-base: no such scene file or built-in scene"):
        coactive.builtin_scene("moon-base")
    document = scene.to_json()
    document["objects"][0]["pose"]["orientation"] = [0, 0, 0, 2]
    with pytest.raises(coactive.InputError, match=r"objects\[0\]\.pose\.orientation"):
        coactive.parse_scene(document)
    assert issubclass(coactive.InputError, ValueError)


def test_world_robot_and_task(world):
    assert world.robot_name == "pr2"
    assert world.dof == 7
    assert len(world.joint_names) == 7 and world.joint_names[0].startswith("r_")
    start = world.start()
    assert start.shape == (7,)
    assert world.is_valid(start)
    tool = world.tool_pose(start)
    assert tool.shape == (4, 4)
    np.testing.assert_allclose(tool[:3, :3] @ tool[:3, :3].T, np.eye(3), atol=1e-9)
    check = world.check_task()
    assert check["goal_reachable"]
    assert check["start_clearance"] > 0
    with pytest.raises(coactive.InputError, match="expected 7 joint values"):
        world.tool_pose(np.zeros(3))


def test_sampling_is_seeded(world, candidates):
    assert len(candidates) == 6
    again = world.sample(count=6, seed=3)
    for a, b in zip(candidates, again):
        assert a.id == b.id
        np.testing.assert_array_equal(a.positions, b.positions)
    t = candidates[0]
    assert t.positions.shape == (50, 7)
    assert t.times[0] == 0.0 and math.isclose(t.times[-1], t.duration)
    assert np.all(np.diff(t.times) >= 0)
    # Joint-space length is the polyline length of the waypoints.
    assert math.isclose(t.joint_length, np.linalg.norm(np.diff(t.positions, axis=0), axis=1).sum(), rel_tol=1e-9)
    # Timed from rest to rest within the joint-space speed (0.5 rad/s by default).
    assert t.velocities.shape == (50, 7) and t.accelerations.shape == (50, 7)
    assert np.all(t.velocities[0] == 0) and np.all(t.velocities[-1] == 0)
    assert np.linalg.norm(t.velocities, axis=1).max() <= 0.5 + 1e-9
    # A trajectory set written and read back gives the same waypoints, times and velocities.
    read = world.read_trajectories(world.trajectory_set(candidates))
    np.testing.assert_allclose(read[2].positions, candidates[2].positions, atol=1e-12)
    np.testing.assert_array_equal(read[2].times, candidates[2].times)
    np.testing.assert_array_equal(read[2].velocities, candidates[2].velocities)
    # A set without them (written before candidates carried them) keeps its times; its
    # velocities are not known.
    document = world.trajectory_set(candidates[:1])
    for w in document["trajectories"][0]["waypoints"]:
        del w["qd"], w["qdd"]
    old = world.read_trajectories(document)[0]
    assert old.velocities is None and old.accelerations is None
    np.testing.assert_array_equal(old.times, candidates[0].times)


def test_time_parameterization(world, candidates):
    timed = world.time_parameterize(candidates[0], acceleration=1.0, joint_speed=2.0, sample_period=0.02)
    t, q, qd = timed["t"], timed["positions"], timed["velocities"]
    assert t[0] == 0.0 and math.isclose(t[-1], timed["duration"])
    np.testing.assert_allclose(q[0], candidates[0].positions[0], atol=1e-9)
    assert np.all(qd[0] == 0) and np.all(qd[-1] == 0)
    # Finite differences of the positions stay within 1 rad/s^2.
    v = np.diff(q, axis=0) / np.diff(t)[:, None]
    a = np.diff(v, axis=0) / ((t[2:] - t[:-2]) / 2)[:, None]
    assert np.abs(a).max() <= 1.0 + 1e-9
    assert timed["max_tool_deviation"] <= 1e-3
    message = timed["joint_trajectory"]
    assert message["joint_names"] == world.joint_names
    assert len(message["points"]) == len(t)
    with pytest.raises(coactive.InputError, match="--velocity-scale: must be at most 1"):
        world.time_parameterize(candidates[0], velocity_scale=3.0)


def test_features(world, candidates):
    phi = world.features(candidates)
    names = world.feature_names()
    assert phi.shape == (6, 271) and len(names) == 271
    assert names[0] == "oo.heavy-heavy.dx"
    assert len(set(world.feature_groups())) == 4
    # The object's largest deviation from its final orientation (the last feature of the
    # object group) recomputed from the trajectory is in [0, pi].
    tilt = phi[:, names.index("object.max_tilt")]
    assert np.all((tilt >= 0) & (tilt <= math.pi))
    conditioned = world.features(candidates, set="task-conditioned")
    np.testing.assert_array_equal(conditioned[:, :271], phi)
    assert conditioned.shape[1] == len(world.feature_names("task-conditioned"))
    with pytest.raises(coactive.InputError, match="set"):
        world.features(candidates, set="shiny")


def test_ranking_and_ndcg():
    assert coactive.rank_by_score(np.array([0.1, 0.9, 0.5])) == [1, 2, 0]
    labels = [1.0, 5.0, 3.0]
    # DCG@k = sum of l_(i) / log2(i + 1) (docs/learning.md): putting the 3 first gives 3 / 5 at 1,
    # and (3 + 5 / log2 3 + 1 / 2) / (5 + 3 / log2 3 + 1 / 2) at 3.
    assert math.isclose(coactive.ndcg_at_k([2, 1, 0], labels, 1), 3 / 5)
    assert math.isclose(coactive.ndcg_at_k([2, 1, 0], labels, 3),
                        (3 + 5 / math.log2(3) + 1 / 2) / (5 + 3 / math.log2(3) + 1 / 2))
    assert coactive.ndcg_at_k([1, 2, 0], labels, 3) == 1.0
    assert math.isclose(coactive.expected_random_ndcg(labels, 1), (1 + 5 + 3) / 3 / 5)
    with pytest.raises(coactive.InputError, match="out of range"):
        coactive.ndcg_at_k([0, 1, 7], labels, 1)


def test_learners_update_score_save_load(world, candidates):
    phi = world.features(candidates)
    names = world.feature_names()
    scaling = coactive.FeatureScaling.fit(phi, names)
    scaled = scaling.apply(phi)
    groups = world.feature_groups()
    assert set(coactive.learner_names()) >= {"tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active", "bayes-kernel",
                                              "mmp-online", "oracle-svm", "manual", "geometric"}
    for name in ["tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active", "bayes-kernel", "mmp-online"]:
        learner = coactive.make_learner(name, groups)
        assert learner.name == name
        order = learner.presentation(scaled)
        top, better = order[0], order[-1]
        learner.update(scaled[top], scaled[better], candidates=scaled)
        scores = learner.score(scaled)
        # After one preference of `better` over `top` every learner scores it higher.
        assert scores[better] > scores[top], name
        model = coactive.save_model(learner, scaling)
        assert model["format"] == "coactive-model" and model["learner"] == name
        restored, restored_scaling = coactive.load_model(json.loads(json.dumps(model)), names)
        np.testing.assert_allclose(restored.score(scaled), scores, rtol=1e-9, atol=1e-12)
        assert restored_scaling.names == names
    # TPP's update is w = phi(y_bar) - phi(y_t): its scores are phi . w.
    tpp = coactive.make_learner("tpp", groups)
    tpp.update(scaled[0], scaled[1])
    np.testing.assert_allclose(tpp.score(scaled), scaled @ (scaled[1] - scaled[0]), atol=1e-9)
    np.testing.assert_allclose(tpp.parameters()["w"], scaled[1] - scaled[0], atol=1e-12)
    # The geometric baselines need the trajectories (and the world).
    geometric = coactive.make_learner("geometric", groups)
    np.testing.assert_allclose(geometric.score(scaled, candidates), [-t.joint_length for t in candidates])
    manual = coactive.make_learner("manual", groups)
    assert manual.score(scaled, candidates, world).shape == (6,)
    with pytest.raises(coactive.InputError, match="give the world"):
        manual.score(scaled, candidates)
    with pytest.raises(coactive.InputError, match="unknown learner 'perceptron'"):
        coactive.make_learner("perceptron", groups)
    with pytest.raises(coactive.InputError, match="expected 271 feature columns"):
        tpp.score(scaled[:, :10])
    # Oracle-svm trained on one labelled set ranks its best first.
    labels = list(world.expert_scores(candidates))
    oracle = coactive.train_oracle_svm([(scaled, labels)])
    assert int(np.argmax(oracle.score(scaled))) == int(np.argmax(labels))
    # Oracle-forest too: its scores follow the labels it was trained on, it saves and loads.
    forest = coactive.train_oracle_forest([(scaled, labels)])
    assert forest.name == "oracle-forest"
    scores = forest.score(scaled)
    assert np.corrcoef(scores, labels)[0, 1] > 0.8
    restored, _ = coactive.load_model(json.loads(json.dumps(coactive.save_model(forest, scaling))), names)
    np.testing.assert_array_equal(restored.score(scaled), scores)
    with pytest.raises(coactive.InputError, match="use coactive.train_oracle_forest"):
        coactive.make_learner("oracle-forest", groups)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory, world):
    """A two-task suite on the default scene, labelled by the simulated expert."""
    root = tmp_path_factory.mktemp("suite")
    base = coactive.builtin_scene("default").to_json()
    tasks = []
    for t in range(2):
        scenarios = []
        for s in range(2):
            document = json.loads(json.dumps(base))
            for k in (1, 2):  # the laptop and its screen move
                document["objects"][k]["pose"]["position"][1] -= 0.04 * (2 * t + s)
            scene = coactive.parse_scene(document)
            here = coactive.World(scene)
            trajectories = here.sample(count=8, seed=10 + 2 * t + s)
            utilities = here.expert_scores(trajectories)
            sid = f"t{t}s{s}"
            (root / sid).mkdir()
            (root / sid / "scene.json").write_text(json.dumps(scene.to_json()))
            (root / sid / "trajectories.json").write_text(json.dumps(here.trajectory_set(trajectories)))
            labels = {tr.id: int(min(5, max(1, round(u)))) for tr, u in zip(trajectories, utilities)}
            (root / sid / "labels.json").write_text(json.dumps({"labels": labels}))
            scenarios.append({"id": sid, "role": "train" if s == 0 else "test", "environment": "kitchen",
                              "object": "cup", "scene": f"{sid}/scene.json",
                              "trajectories": f"{sid}/trajectories.json", "labels": f"{sid}/labels.json"})
        tasks.append({"id": f"task{t}", "category": "manipulation" if t == 0 else "environment",
                      "scenarios": scenarios})
    (root / "suite.json").write_text(json.dumps({"name": "python-suite", "attributes": base.get(
        "attribute_vocabulary", ["heavy", "fragile", "sharp", "hot", "liquid", "electronic", "human"]), "tasks": tasks}))
    return coactive.read_dataset(root)


def test_dataset_and_evaluation(dataset, world):
    assert dataset.name == "python-suite"
    assert [t.id for t in dataset.tasks] == ["task0", "task1"]
    scenario = dataset.tasks[0].scenarios[0]
    assert scenario.role == "train" and len(scenario.trajectories) == 8
    assert scenario.raw_features.shape == (8, 271)
    result = coactive.evaluate(dataset, learner="tpp", iterations=3)
    assert len(result["ndcg1"]) == 3
    assert 0.0 <= result["chance_ndcg1"] <= 1.0
    assert result["rounds"] == 3 * 2  # one test scenario per task
    again = coactive.evaluate(dataset, learner="tpp", iterations=3)
    assert again["ndcg1"] == result["ndcg1"]
    held_out = coactive.evaluate(dataset, learner="bayes-blocks", protocol="held-out", iterations=2, user="rules-1")
    assert len(held_out["ndcg3"]) == 2
    with pytest.raises(coactive.InputError, match="--protocol|protocol"):
        coactive.evaluate(dataset, protocol="sideways")
    with pytest.raises(coactive.InputError, match="no built-in user|user"):
        coactive.evaluate(dataset, user="nobody")


def test_bad_learning_input_is_input_error():
    # Each of these crashed the interpreter, hung it, or was taken silently before.
    groups = ["a", "a", "b"]
    with pytest.raises(coactive.InputError, match="geometric ranks from geometry: give the trajectories"):
        coactive.make_learner("geometric", groups).presentation(np.ones((3, 3)))
    with pytest.raises(coactive.InputError, match="features: give at least one row"):
        coactive.FeatureScaling.fit(np.zeros((0, 3)), ["a", "b", "c"])
    with pytest.raises(coactive.InputError, match=r"names: expected one name per feature column \(3\), got 1"):
        coactive.FeatureScaling.fit(np.random.default_rng(1).random((4, 3)), ["a"])
    scaling = coactive.FeatureScaling.fit(np.random.default_rng(1).random((4, 3)), ["a", "b", "c"])
    with pytest.raises(coactive.InputError, match="features: expected 3 feature columns, got 2"):
        scaling.apply(np.ones((2, 2)))
    with pytest.raises(coactive.InputError, match="finite"):
        scaling.apply(np.full((2, 3), np.nan))
    with pytest.raises(coactive.InputError, match=r"training\[0\]: a candidate set needs at least two candidates"):
        coactive.train_oracle_svm([(np.zeros((0, 3)), [])])
    with pytest.raises(coactive.InputError, match=r"training\[1\]: every label must be a finite number"):
        coactive.train_oracle_forest([(np.ones((2, 3)), [1, 2]), (np.ones((2, 3)), [1, float("nan")])])
    with pytest.raises(coactive.InputError, match="c: must be a positive number"):
        coactive.train_oracle_svm([(np.ones((3, 3)), [1, 2, 3])], c=-1)
    with pytest.raises(coactive.InputError, match="mmp_c: must be a positive number"):
        coactive.make_learner("mmp-online", groups, mmp_c=float("nan"))
    tpp = coactive.make_learner("tpp", groups)
    with pytest.raises(coactive.InputError, match="phi_feedback: every feature value must be a finite number"):
        tpp.update(np.ones(3), np.array([1.0, np.inf, 0.0]))
    with pytest.raises(coactive.InputError, match="phi_feedback: expected 3 feature values"):
        tpp.update(np.ones(3), np.ones(4))
    with pytest.raises(coactive.InputError, match="scaling: the scaling has 2 features, the learner 3"):
        coactive.save_model(tpp, coactive.FeatureScaling.fit(np.ones((2, 2)), ["a", "b"]))
    assert np.all(tpp.score(np.ones((2, 3))) == 0.0)  # nothing bad was learned


def test_values_json_cannot_hold_are_input_error():
    scene = coactive.builtin_scene("default").to_json()
    scene["manipulated"]["goal"]["position"][0] = float("nan")
    with pytest.raises(coactive.InputError, match="not a JSON value: Out of range float values"):
        coactive.parse_scene(scene)
    scene = coactive.builtin_scene("default").to_json()
    scene["name"] = object()
    with pytest.raises(coactive.InputError, match="not a JSON value: Object of type object is not JSON serializable"):
        coactive.parse_scene(scene)


def test_ndcg_needs_a_ranking():
    with pytest.raises(coactive.InputError, match="order: index 1 is given twice"):
        coactive.ndcg_at_k([1, 1, 0], [1, 5, 3], 3)
    with pytest.raises(coactive.InputError, match="k: must be at least 1"):
        coactive.ndcg_at_k([0, 1, 2], [1, 5, 3], 0)
    with pytest.raises(coactive.InputError, match="k: must be at least 1"):
        coactive.expected_random_ndcg([1, 5, 3], 0)
    assert coactive.ndcg_at_k([1, 2, 0], [1, 5, 3], 1) == 1.0


def test_trajectories_of_another_world_are_refused(world, candidates):
    scene = coactive.builtin_scene("default").to_json()
    scene["robot"]["chain"] = {"base": "torso_lift_link", "tip": "r_wrist_flex_link"}  # 6 joints
    del scene["robot"]["arm"]
    short = coactive.World(coactive.parse_scene(scene))
    for call in (lambda: short.features(candidates), lambda: short.expert_scores(candidates),
                 lambda: short.trajectory_set(candidates)):
        with pytest.raises(coactive.InputError, match=r"trajectories\[0\]: has waypoints of 7 joints, the world's robot 6"):
            call()
