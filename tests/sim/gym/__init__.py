"""The gymnasium environment and policies as navigators; the small worlds its tests drive."""

#: The goal 1 m straight ahead of the robot, nothing in the way.
AHEAD = {
    "name": "ahead",
    "robot": {"start": [0.0, 0.0], "heading": 0.0},
    "goal": {"position": [1.0, 0.0]},
    "sim": {"max_time": 10.0},
}
#: A cylinder 1 m ahead, between the robot and its goal 2 m ahead.
WALL = {**AHEAD, "name": "wall", "goal": {"position": [2.0, 0.0]},
        "obstacles": [{"center": [1.0, 0.0], "radius": 0.2}]}  # fmt: skip
