"""Headless training with the thesis's protocol (THESIS.md §1): every putt from the start, an
episode ends at a hole-in-one, at most `episodes` episodes of at most `max_putts` putts.

`putter train --out DIR` keeps a checkpoint of the agent after every episode, so that re-running
the same command after a crash or a Ctrl-C resumes after the last finished episode, with the same
putts as a run that was never stopped."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from controllers import persistence
from controllers.presets import Preset
from controllers.putting_agent import PuttingAgent
from putter.lab.run_dirs import (RunDirectoryError, check_output_file, check_run_directory, file_sha256, green_inputs,
                                 run_config, run_directory_lock, write_run_config)
from putter.task.env import PuttingEnv
from putter.task.perception import SURVEY_STREAM, survey as survey_green
from putter.world.sim import PuttSimulator

CHECKPOINT_FILE = "checkpoint.npz"
CHECKPOINT_KIND = "TrainingCheckpoint"
PUTT_LOG_FILE = "putts.jsonl"
# May differ on a resume: more episodes go on further; --save names where the result goes; the same
# preset read from another path is compared by its content (inputs.preset).
TRAIN_FREE_SETTINGS = ("episodes", "save", "preset.source")


@dataclasses.dataclass
class TrainingResult:
    """Putts per episode and where the first hole-in-one came."""

    putts_per_episode: list[int]
    holed_per_episode: list[bool]

    @property
    def first_episode_putts(self) -> int:
        return self.putts_per_episode[0]

    @property
    def total_putts(self) -> int:
        return sum(self.putts_per_episode)

    @property
    def holed_in_episode(self) -> int | None:
        """1-based episode of the first hole-in-one, or None."""
        return next((i + 1 for i, holed in enumerate(self.holed_per_episode) if holed), None)

    @property
    def putts_before_first_hole(self) -> int | None:
        episode = self.holed_in_episode
        return None if episode is None else sum(self.putts_per_episode[:episode])

    def summary(self) -> dict:
        return {"putts_per_episode": self.putts_per_episode, "holed_per_episode": self.holed_per_episode,
                "first_episode_putts": self.first_episode_putts, "total_putts": self.total_putts,
                "holed_in_episode": self.holed_in_episode, "putts_before_first_hole": self.putts_before_first_hole}


def make_agent(preset: Preset, simulator: PuttSimulator, seed: int) -> PuttingAgent:
    return PuttingAgent(preset, np.random.default_rng(seed),
                        command_limits={"strength": simulator.swing_limits_radps,
                                        "direction": simulator.direction_limits_deg})


def make_env(green, preset: Preset, *, max_putts: int, simulator: PuttSimulator | None = None,
             survey_seed: Sequence[int] | None = None) -> PuttingEnv:
    """The env of `green` for `preset`'s agent. A preset with a [perception] gets the green's survey,
    its noise drawn from default_rng([*survey_seed, SURVEY_STREAM]) (a ValueError without a seed)."""
    survey = None
    if preset.perception is not None:
        if survey_seed is None:
            raise ValueError(f"preset {preset.name!r} has a [perception]: its survey needs a survey_seed")
        p = preset.perception
        survey = survey_green(green, cell_m=p.cell_m, noise_m=p.noise_m,
                              rng=np.random.default_rng([*survey_seed, SURVEY_STREAM]))
    return PuttingEnv(green, reward_shape=preset.reward, max_putts=max_putts, simulator=simulator, survey=survey)


def start_episode(env: PuttingEnv, agent: PuttingAgent):
    """Reset `env` for a new episode and hand `agent` the green's survey, if it has one; the states s1..s5."""
    states = env.reset().observation["states"]
    if env.survey is not None:
        agent.perceive(env.survey)
    return states


def putt_record(episode: int, putt: int, putt_in_episode: int, result, rewards, decisions, desired) -> dict:
    """One line of the per-putt log."""
    return {"episode": episode, "putt": putt, "putt_in_episode": putt_in_episode,
            "command": {"swing_radps": result.swing_radps, "direction_deg": result.direction_deg},
            "outcome": result.summary(), "rewards": rewards,
            "decisions": {name: {"decision": d.decision, "global_q": d.global_q, "command": d.command,
                                 "desired_command": desired[name]} for name, d in decisions.items()}}


def run_training(env: PuttingEnv, agent: PuttingAgent, *, episodes: int, putt_log=None, recorder=None,
                 progress: bool = False, done: TrainingResult | None = None, on_episode_end=None) -> TrainingResult:
    """Train `agent` on `env` up to episode `episodes`, one `env.putt` and one `agent.learn` of its
    feedback per putt; `putt_log(record, result)` gets every putt.
    `done`: the episodes already played (the agent holding what it learned in them), continued from;
    `on_episode_end(result so far)` is called after each episode."""
    training = training_putts(env, agent, episodes=episodes, putt_log=putt_log, recorder=recorder, progress=progress,
                              done=done, on_episode_end=on_episode_end)
    return play_training(training, env.simulator.putt)


def play_training(training, play) -> TrainingResult:
    """Drive `training` (a `training_putts` generator) to its end, each putt it asks for played by
    `play(swing_radps, direction_deg)`; its TrainingResult."""
    try:
        command = next(training)
        while True:
            command = training.send(play(*command))
    except StopIteration as stop:
        return stop.value


def training_putts(env: PuttingEnv, agent: PuttingAgent, *, episodes: int, putt_log=None, recorder=None,
                   progress: bool = False, done: TrainingResult | None = None, on_episode_end=None):
    """`run_training` a putt at a time, for whoever plays the putts (putter.lab.lockstep plays many
    runs' putts at once): a generator that yields each putt's command (swing_radps, direction_deg),
    is sent the simulator's PuttResult of it, learns from it, and returns the TrainingResult."""
    putts_per_episode = list(done.putts_per_episode) if done else []
    holed_per_episode = list(done.holed_per_episode) if done else []
    putt_index = sum(putts_per_episode)
    bar = _progress_bar((episodes - len(putts_per_episode)) * env.max_putts, enabled=progress)
    for episode in range(len(putts_per_episode) + 1, episodes + 1):
        states = start_episode(env, agent)
        putts = 0
        while True:
            decisions = agent.act(states)
            command = env.command([decisions["strength"].command, decisions["direction"].command])
            putt = env.after_putt((yield command))
            result = putt.result
            putts += 1
            desired = agent.learn(putt.feedback)
            states = putt.feedback.states
            if putt_log is not None:
                putt_log(putt_record(episode, putt_index, putts, result, putt.rewards, decisions, desired), result)
            if recorder is not None:
                recorder.log_putt(putt_index, result, rewards=putt.rewards, episode=episode,
                                  holed_in_one=result.holed)
                recorder.log_learning(
                    putt_index, episode=episode, putts_in_episode=putts if result.holed else None,
                    rewards=putt.rewards, decisions={k: d.decision for k, d in decisions.items()},
                    global_q={k: d.global_q for k, d in decisions.items()},
                    commands={k: d.command for k, d in decisions.items()}, desired_commands=desired,
                    truth_values={k: d.truth_values for k, d in decisions.items()})
            putt_index += 1
            bar.update(1)
            if putt.last:
                break
        putts_per_episode.append(putts)
        holed_per_episode.append(bool(putt.result.holed))
        if recorder is not None:
            recorder.log_episode_end(putt_index - 1, episode=episode, putts=putts)  # on the episode's last putt
        agent.end_episode()
        if on_episode_end is not None:
            on_episode_end(TrainingResult(list(putts_per_episode), list(holed_per_episode)))
        bar.total -= env.max_putts - putts
    bar.close()
    return TrainingResult(putts_per_episode, holed_per_episode)


def train_to_directory(green, preset: Preset, *, seed: int, episodes: int, max_putts: int, out: Path,
                       load: Path | None = None, save: Path | None = None, load_any_preset: bool = False,
                       open_recorder=None, progress: bool | None = None) -> TrainingResult:
    """`putter train`: resolved config, per-putt JSON lines and a summary, written into `out` as it goes.

    A directory that holds a checkpoint of the same run (green, seed, putt budget, preset, --load
    and the content of their files) is resumed after its last finished episode: the putt log is cut
    back to that episode and training goes on up to `episodes`. Another run, or a directory in use
    by another command, is refused (RunDirectoryError) before anything is written, and so is a
    `save` path that cannot be written. `open_recorder()` is called once the directory is accepted."""
    if save is not None:
        check_output_file("--save", save)
    with run_directory_lock(out):  # first: a second command is refused before it builds a simulator
        simulator = PuttSimulator(green)
        env = make_env(green, preset, max_putts=max_putts, simulator=simulator,
                       survey_seed=(seed, 0))  # the survey an experiment's run of this seed takes
        agent = make_agent(preset, simulator, seed)
        inputs = {**green_inputs(green), "preset": file_sha256(preset.source)}
        if load is not None:
            inputs["load"] = file_sha256(load)
        config = run_config("train", {
            "green": str(Path(green.source).resolve()) if green.source else green.name, "seed": seed,
            "episodes": episodes, "max_putts": max_putts, "load": str(load.resolve()) if load else None,
            "save": str(save) if save else None, "preset": preset.to_dict(),
            "states": env.reset().observation["states"].tolist()}, inputs)  # observed at every reset alike
        check_run_directory(out, config, free=TRAIN_FREE_SETTINGS)
        checkpoint = out / CHECKPOINT_FILE
        done = _load_checkpoint(checkpoint, agent) if checkpoint.exists() else None
        if done is None and load is not None:
            _load_learned(agent, load, any_preset=load_any_preset)
        if done is not None and len(done.putts_per_episode) > episodes:
            raise RunDirectoryError(f"--episodes: {out} already holds {len(done.putts_per_episode)} episodes "
                                    "of this run")
        recorder = open_recorder() if open_recorder is not None else None
        with recorder if recorder is not None else contextlib.nullcontext():
            write_run_config(out, config)  # only once everything above has been accepted
            if recorder is not None:
                recorder.log_green(green, simulator.scene, survey=env.survey)
            result = _train_into(out, env, agent, done, recorder=recorder, episodes=episodes,
                                 progress=sys.stderr.isatty() if progress is None else progress)
        if save is not None:
            try:
                save.parent.mkdir(parents=True, exist_ok=True)
                agent.save(save)
            except OSError as error:
                raise RunDirectoryError(f"--save: {save}: cannot write ({error.strerror or error}); the run is "
                                        f"kept in {out}: the same command with a writable --save writes it") from None
    return result


def _load_learned(agent: PuttingAgent, path: Path, *, any_preset: bool) -> None:
    try:
        agent.load(path, any_preset=any_preset)
    except persistence.PresetMismatchError as error:
        raise persistence.LearnedFileError(f"--load: {error}; --load-any-preset loads it anyway") from None


def _train_into(out: Path, env, agent, done, *, recorder, episodes: int, progress: bool):
    checkpoint = out / CHECKPOINT_FILE
    with _open_putt_log(out / PUTT_LOG_FILE, 0 if done is None else done.total_putts) as log:
        def write(record, _result):
            log.write(json.dumps(record) + "\n")
            log.flush()
        result = run_training(env, agent, episodes=episodes, putt_log=write, recorder=recorder, progress=progress,
                              done=done, on_episode_end=lambda so_far: _save_checkpoint(checkpoint, agent, so_far))
    (out / "summary.json").write_text(json.dumps(result.summary(), indent=2) + "\n")
    return result


def _save_checkpoint(path: Path, agent: PuttingAgent, so_far: TrainingResult) -> None:
    """The agent and the episodes played, in one file replaced at once (a kill leaves the old one)."""
    state = {f"agent.{key}": value for key, value in agent.state_dict().items()}
    state["episodes"] = {"putts_per_episode": so_far.putts_per_episode, "holed_per_episode": so_far.holed_per_episode}
    partial = path.with_name(path.stem + ".partial.npz")
    persistence.save_state(partial, state, kind=CHECKPOINT_KIND)
    os.replace(partial, path)


def _load_checkpoint(path: Path, agent: PuttingAgent) -> TrainingResult:
    state = persistence.load_state(path, kind=CHECKPOINT_KIND)

    def restore(state):
        agent.load_state_dict({key[len("agent."):]: value for key, value in state.items() if key.startswith("agent.")})
        episodes = state["episodes"]
        return TrainingResult([int(n) for n in episodes["putts_per_episode"]],
                              [bool(h) for h in episodes["holed_per_episode"]])

    return persistence.restore_from(path, restore, state)


def _open_putt_log(path: Path, keep_lines: int):
    """The per-putt log, opened for appending after its first `keep_lines` lines (the finished
    episodes' putts); what a killed episode wrote after them is cut off."""
    if keep_lines == 0:
        return open(path, "w")
    lines = path.read_bytes().splitlines(keepends=True) if path.exists() else []
    if len(lines) < keep_lines or not lines[keep_lines - 1].endswith(b"\n"):
        raise RunDirectoryError(f"{path}: holds {len(lines)} putts, but the checkpoint beside it has played {keep_lines}")
    log = open(path, "r+")
    log.truncate(sum(map(len, lines[:keep_lines])))
    log.seek(0, os.SEEK_END)
    return log


class _NoBar:
    total = 0

    def update(self, n):
        pass

    def close(self):
        pass


def _progress_bar(total: int, *, enabled: bool):
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, unit="putt", leave=False)
