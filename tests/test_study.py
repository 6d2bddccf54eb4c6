"""Studies: their runs' configs, folder states, reuse of finished runs, and the sequential and Ray executors
(finished runs skipped, partial ones resumed, across executors)."""

from __future__ import annotations

import json

import pytest
import torch
from typer.testing import CliRunner

from metaloco import MetalocoError
from metaloco.cli import app
from metaloco.config import preset
from metaloco.evaluation.study import (
    LAYOUTS_STUDY_START,
    STUDIES,
    Variant,
    adopt_runs,
    execute,
    experiment,
    plan_study,
    run_state,
    study_runs,
)
from metaloco.learning.checkpoint import default_policy_path, load_checkpoint
from metaloco.learning.runner import Trainer

ONE_ITERATION = 64 * 32  # smoke preset: 64 environments x 32 steps


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_study_configs(monkeypatch):
    runs = dict(study_runs("robots", 2, "smoke"))
    assert list(runs) == ["gru_32_seed0", "gru_32_seed1", "gru_8_seed0", "gru_8_seed1", "mlp_8_seed0", "mlp_8_seed1"]
    assert [(c.policy.arch, c.num_robots, c.seed) for c in runs.values()][::2] == [("gru", 32, 0), ("gru", 8, 0),
                                                                                  ("mlp", 8, 0)]
    ks = [c.env.meta_episode_length for _, c in study_runs("k", 1, "smoke")]
    assert ks == [1, 2, 5] and set(STUDIES) == {"arch", "robots", "k", "layouts"}
    back, mixed = (cfg for _, cfg in study_runs("layouts", 1, "laptop_layouts"))
    assert back.templates == ("go1", "aliengo") and back.layouts == ("back",)
    assert set(mixed.templates) == {"go1", "aliengo", "anymal_c"}
    assert set(mixed.layouts) == {"back", "forward", "facing", "apart"}
    assert back.total_samples == mixed.total_samples and back.num_robots == mixed.num_robots == 48
    # both start from the knees-back default they were first run from, whichever default is shipped now
    assert back.init_from == mixed.init_from == str(LAYOUTS_STUDY_START) != str(default_policy_path())
    assert LAYOUTS_STUDY_START.is_file()
    for arm in (back, mixed):  # the settings both arms are pinned to ...
        assert arm.ppo.desired_kl is None and arm.env.v_cmd_range == (-0.5, 1.0)
    layouts = preset("laptop_layouts")  # ... whatever the preset's
    assert layouts.ppo.desired_kl == 0.01 and layouts.env.v_cmd_range == (-0.8, 1.0)
    assert [name for name, _ in study_runs("k", 2, "smoke", variants=("k1",))] == ["k1_seed0", "k1_seed1"]
    with pytest.raises(MetalocoError, match="unknown study"):
        study_runs("size", 1, "smoke")
    with pytest.raises(MetalocoError, match="study 'layouts' runs on --preset laptop_layouts .*not 'laptop_joystick'"):
        study_runs("layouts", 1, "laptop_joystick")  # its pins would undo the joystick's command range
    monkeypatch.setitem(STUDIES, "typo", (Variant("v", "gru", pinned=(("ppo.desired_kll", None),)),))
    with pytest.raises(MetalocoError, match="study 'typo' pins ppo.desired_kll, which is no config field"):
        study_runs("typo", 1, "smoke")
    with pytest.raises(MetalocoError, match="unknown variant k3 of study 'k'; known: k1, k2, k5"):
        study_runs("k", 1, "smoke", variants=("k3",))


def test_experiment_ignores_execution_settings_only():
    (_, cfg), = study_runs("k", 1, "laptop", variants=("k5",))
    other = study_runs("k", 1, "laptop", variants=("k5",))[0][1]
    other.torch_threads = other.env.threads = 1
    other.checkpoint_minutes = 9.0
    other.env.randomization.push_velocity = (0.0, 0.4)  # randomization is off in this preset: no effect
    assert experiment(other.to_dict()) == experiment(cfg.to_dict())
    saved = cfg.to_dict()
    del saved["env"]["randomization"]["families"]  # a key added after the run was saved takes its default
    assert experiment({"code_version": "0.0.1", **saved}) == experiment(cfg.to_dict())
    for change in ("seed", "num_robots"):
        changed = cfg.to_dict()
        changed[change] += 1
        assert experiment(changed) != experiment(cfg.to_dict())
    randomized = study_runs("k", 1, "laptop_sim2real", variants=("k5",))[0][1]
    assert experiment(randomized.to_dict()) != experiment(cfg.to_dict())


def test_study_run_states(tmp_path):
    (name, cfg), = study_runs("arch", 1, "smoke", samples=ONE_ITERATION)[:1]
    run_dir = tmp_path / name
    assert run_state(run_dir, cfg) == "new"
    Trainer(cfg, run_dir, log_tensorboard=False).train(progress=False)
    assert run_state(run_dir, cfg) == "done"
    longer = study_runs("arch", 1, "smoke", samples=ONE_ITERATION * 2)[0][1]
    assert run_state(run_dir, longer) == "partial"
    other_seed = study_runs("arch", 2, "smoke", samples=ONE_ITERATION)[1][1]
    with pytest.raises(MetalocoError, match="another configuration"):
        run_state(run_dir, other_seed)
    # the same configuration on robots it no longer generates (as after a template's change): not the study's run
    data = load_checkpoint(run_dir / "checkpoint.pt")
    data["robots"][0]["kp"] *= 2.0
    torch.save(data, run_dir / "checkpoint.pt")
    with pytest.raises(MetalocoError, match="trained on robots its configuration no longer generates"):
        run_state(run_dir, cfg)
    with pytest.raises(MetalocoError, match="no longer generates"):
        adopt_runs([(name, cfg)], tmp_path / "study", [run_dir])


def test_reuse_copies_a_finished_run_of_the_same_configuration(tmp_path):
    cfg = study_runs("k", 1, "smoke", ONE_ITERATION, ("k5",))[0][1]
    source = tmp_path / "earlier_run"
    Trainer(cfg, source, log_tensorboard=False).train(progress=False)
    logs = []
    plan = plan_study("k", 1, "smoke", tmp_path / "k", samples=ONE_ITERATION, reuse=(source,), log=logs.append)
    assert [job.name for job in plan.jobs] == ["k1_seed0", "k2_seed0"]  # k5 adopted, not trained
    assert "k5_seed0: reused" in " ".join(logs)
    assert (tmp_path / "k" / "k5_seed0" / "metrics.jsonl").read_text() == (source / "metrics.jsonl").read_text()
    with pytest.raises(MetalocoError, match="none of this study's runs"):
        plan_study("robots", 1, "smoke", tmp_path / "robots", samples=ONE_ITERATION, reuse=(source,))
    with pytest.raises(MetalocoError, match="no checkpoint.pt"):
        plan_study("k", 1, "smoke", tmp_path / "k", samples=ONE_ITERATION, reuse=(tmp_path,))


def test_ray_study_finishes_and_resumes_nothing_repeated(tmp_path):
    """The 2 x 2 smoke study on local Ray with 2 CPUs, then again: every run skipped, no checkpoint rewritten;
    a longer budget makes them partial, which Ray resumes from the checkpoints the first call left."""
    pytest.importorskip("ray")
    out = tmp_path / "study"
    args = dict(study="robots", seeds=2, preset_name="smoke", out=out, variants=("gru_8", "mlp_8"))
    plan = plan_study(**args, samples=ONE_ITERATION)
    results = execute(plan, "ray", cpus_per_run=1, num_cpus=2, progress=False)
    assert sorted(r.name for r in results) == ["gru_8_seed0", "gru_8_seed1", "mlp_8_seed0", "mlp_8_seed1"]
    stamps = {d: (d / "checkpoint.pt").stat().st_mtime_ns for d in plan.run_dirs}
    assert all(load_checkpoint(d / "checkpoint.pt")["progress"]["iteration"] == 1 for d in plan.run_dirs)

    logs = []
    again = plan_study(**args, samples=ONE_ITERATION, log=logs.append)
    assert again.jobs == [] and sum("finished, skipped" in line for line in logs) == 4
    assert execute(again, "ray", cpus_per_run=1, num_cpus=2) == []
    assert stamps == {d: (d / "checkpoint.pt").stat().st_mtime_ns for d in plan.run_dirs}

    with pytest.raises(MetalocoError, match="pass --resume"):
        plan_study(**args, samples=2 * ONE_ITERATION)
    longer = plan_study(**args, samples=2 * ONE_ITERATION, resume=True)
    assert all(job.resume and job.train for job in longer.jobs)
    execute(longer, "ray", cpus_per_run=1, num_cpus=2)
    for d in plan.run_dirs:
        assert load_checkpoint(d / "checkpoint.pt")["progress"]["iteration"] == 2
        lines = [json.loads(line)["iteration"] for line in (d / "metrics.jsonl").read_text().splitlines()]
        assert lines == [1, 2]  # resumed: iteration 1 not trained again


def test_cli_study_sequential_then_ray_resumes(tmp_path):
    """A study started by the sequential executor is finished by Ray: the folder is the only bookkeeping."""
    pytest.importorskip("ray")
    out = tmp_path / "k"
    base = ("study", "k", "--seeds", 1, "--variants", "k1", "--preset", "smoke", "--no-evaluate", "--out", out)
    first = invoke(*base, "--samples", ONE_ITERATION, "--json")
    assert first.exit_code == 0, first.output
    assert json.loads(first.stdout)["ran"] == ["k1_seed0"]
    second = invoke(*base, "--samples", 2 * ONE_ITERATION, "--resume", "--executor", "ray", "--cpus-per-run", 1,
                    "--json")
    assert second.exit_code == 0, second.output
    assert json.loads(second.stdout)["ran"] == ["k1_seed0"]
    assert load_checkpoint(out / "k1_seed0" / "checkpoint.pt")["progress"]["iteration"] == 2


def test_cli_study_bad_input(tmp_path):
    result = invoke("study", "k", "--executor", "slurm", "--out", tmp_path / "k")
    assert result.exit_code == 2 and "--executor must be one of sequential, ray" in result.output
    result = invoke("study", "k", "--variants", "k9", "--out", tmp_path / "k", "--preset", "smoke")
    assert isinstance(result.exception, MetalocoError) and "unknown variant k9" in str(result.exception)


@pytest.mark.slow
def test_study_end_to_end(tmp_path):
    out = tmp_path / "k"
    args = ("study", "k", "--seeds", 1, "--preset", "smoke", "--samples", ONE_ITERATION, "--episodes", 8,
            "--test-robots", 2, "--out", out, "--json")
    result = invoke(*args)
    assert result.exit_code == 0, result.output
    assert (out / "report" / "report.md").exists()
    again = invoke(*args)  # finished runs are skipped, evaluations reused
    assert again.exit_code == 0 and again.stderr.count("finished, skipped") == 3
    assert json.loads(again.stdout)["runs"] == json.loads(result.stdout)["runs"]


def test_ray_executor_without_ray_says_how_to_install(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    plan = plan_study("k", 1, "smoke", tmp_path / "k", samples=ONE_ITERATION, variants=("k1",))
    with pytest.raises(MetalocoError, match=r"needs Ray: pip install 'metaloco\[ray\]'"):
        execute(plan, "ray")
