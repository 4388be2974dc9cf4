"""putter: the world of the putting robot (greens, MuJoCo scene, putt simulation, env, CLI)."""
