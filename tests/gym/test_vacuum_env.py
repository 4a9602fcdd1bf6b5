"""gpvac/Vacuum-v0: Gymnasium's checker, determinism, reward, episode ends, bad input, vectors."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gpvac.gym
from gpvac.errors import GpvacError
from gpvac.gym import MACROS, VacuumEnv, flat_env, vector_env


@pytest.mark.parametrize("mode", ["continuous", "discrete"])
def test_check_env_passes(mode):
    env = gym.make("gpvac/Vacuum-v0", rooms=["living_room", "bedroom"], action_mode=mode, minutes=0.5,
                   map_window=5, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)


def rollout(env, seed, steps=60):
    obs, info = env.reset(seed=seed)
    frames = [obs]
    rewards = []
    for k in range(steps):
        obs, r, term, trunc, info = env.step(np.array([0.3, 0.4 * np.sin(k / 7)], dtype=np.float32))
        frames.append(obs)
        rewards.append(r)
    return frames, rewards, info


def test_same_seed_same_episode_other_seed_other_episode():
    env = VacuumEnv(rooms=["living_room", "bedroom", "l_shaped"], map_window=3)
    a, ra, ia = rollout(env, 4)
    b, rb, ib = rollout(env, 4)
    assert ra == rb and ia == ib
    assert all(np.array_equal(x[k], y[k]) for x, y in zip(a, b) for k in x)
    c = [rollout(env, s)[2] for s in range(5, 9)]
    assert len({(i["room"], i["start"], i["world_seed"]) for i in c}) > 1


def test_reward_is_swept_square_metres_less_the_collision_penalty():
    env = VacuumEnv(rooms=["bedroom"], collision_penalty=0.5, minutes=2)
    _, info0 = env.reset(seed=0, options={"start": 0})
    total = 0.0
    for _ in range(1200):
        _, r, term, trunc, info = env.step(np.array([0.4, 0.0]))  # straight into a wall, again and again
        total += r
        if term or trunc:
            break
    assert trunc and not term and info["time_s"] == 120.0
    assert info["collisions"] >= 1
    assert total == pytest.approx(info["swept_m2"] - info0["swept_m2"] - 0.5 * info["collisions"], abs=1e-9)


def test_the_floor_done_terminates():
    env = VacuumEnv(rooms=["bedroom"], done_coverage=0.05, action_mode="discrete")
    env.reset(seed=1)
    for _ in range(200):
        _, _, term, trunc, info = env.step(MACROS.index("forward_until_obstacle"))
        if term:
            break
        env.step(MACROS.index("turn_left"))
    assert term and info["coverage"] >= 0.05


def test_discrete_macros_run_the_behaviors_to_their_end():
    env = VacuumEnv(rooms=["empty_rectangle"], action_mode="discrete")
    obs, _ = env.reset(seed=2, options={"start": 0})
    x0 = obs["pose"][:2].copy()
    obs, _, _, _, info = env.step(MACROS.index("forward"))
    assert info["cycles"] > 5
    assert np.hypot(*(obs["pose"][:2] - x0)) == pytest.approx(0.40, abs=0.03)
    th0 = obs["pose"][2]
    obs, _, _, _, info = env.step(MACROS.index("turn_left"))
    turned = (obs["pose"][2] - th0 + np.pi) % (2 * np.pi) - np.pi
    assert turned == pytest.approx(np.pi / 2, abs=0.06)


def test_bad_input_is_refused_clearly():
    with pytest.raises(GpvacError, match=r"rooms: 'no_such_room'"):
        VacuumEnv(rooms=["living_room", "no_such_room"])
    with pytest.raises(GpvacError, match="action_mode"):
        VacuumEnv(action_mode="joystick")
    env = VacuumEnv(rooms=["bedroom"])
    n = len(env.rooms[0].starts)
    with pytest.raises(ValueError, match=rf"start = {n}; room 'bedroom' has start poses 0..{n - 1}"):
        env.reset(seed=0, options={"start": n})
    with pytest.raises(ValueError, match="room 'kitchen' is not one of"):
        env.reset(seed=0, options={"room": "kitchen"})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="two finite numbers"):
        env.step(np.array([np.nan, 0.0]))
    # outside the box: clipped to the model's limits, as documented
    obs, *_ = env.step(np.array([9.0, -9.0]))
    for _ in range(30):
        obs, *_ = env.step(np.array([9.0, -9.0]))
    assert obs["velocity"][0] <= 0.4 + 1e-6 and obs["velocity"][1] >= -1.7454
    denv = VacuumEnv(rooms=["bedroom"], action_mode="discrete")
    denv.reset(seed=0)
    with pytest.raises(ValueError, match=r"action 7 is outside 0..3"):
        denv.step(7)


def test_render_draws_room_path_and_swept_floor():
    env = VacuumEnv(rooms=["bedroom"], render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(100):
        env.step(np.array([0.3, 0.2]))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    from gpvac.sim.render import CLEANED, ROUTE

    assert (frame == CLEANED).all(axis=2).sum() > (first == CLEANED).all(axis=2).sum()
    assert (frame == ROUTE).all(axis=2).any()


def test_vector_env_runs_several_rooms_at_once():
    v = vector_env(["living_room", "bedroom", "l_shaped"], flat=True)
    obs, info = v.reset(seed=3)
    assert obs.shape[0] == 3 and list(info["room"]) == ["living_room", "bedroom", "l_shaped"]
    for _ in range(5):
        obs, r, term, trunc, info = v.step(v.action_space.sample())
    assert r.shape == (3,)
    v.close()
    assert flat_env(rooms=["bedroom"]).observation_space.shape == (7 + 8 + 1 + 2 + 3,)


def test_a_drawn_start_where_the_robot_does_not_fit_gives_way_to_the_next_that_does():
    # gen:room:8800156's start 1 leaves the robot disc no room (a training room of the reactive
    # study: PPO's training crashed on it when a reset drew start 1)
    env = VacuumEnv(rooms=["gen:room:8800156"], minutes=0.1)
    with pytest.raises(ValueError, match="start = 1 in room 'gen:room:8800156': .*does not fit"):
        env.reset(seed=0, options={"start": 1})
    starts = {}
    for seed in range(12):
        _, info = env.reset(seed=seed)
        again = env.reset(seed=seed)[1]
        assert (again["start"], again["world_seed"]) == (info["start"], info["world_seed"])
        starts[seed] = info["start"]
    assert set(starts.values()) == {0, 2}  # 1 gives way to 2; both others are drawn
